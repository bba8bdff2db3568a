/// @file
/// OLS, WLS and Maximum Likelihood (Ceres) estimators of the regressor
/// parameters, with covariance and identifiability (see estimate.hpp).
#include "hosmo/ident/estimate.hpp"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "hosmo/core/error.hpp"
#include "hosmo/core/metrics.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/core/random.hpp"

namespace hosmo {

const char* method_name(Method m) {
  switch (m) {
    case Method::ols:
      return "ols";
    case Method::wls:
      return "wls";
    case Method::ml:
      return "ml";
    case Method::eiv:
      return "ml-eiv";
  }
  return "?";
}

Regression build_regression(const RobotDescription& robot, const RegressorExtras& extras,
                            const std::vector<PreprocessedLog>& logs) {
  Regression reg;
  reg.joints = robot.joints;
  long total = 0;
  for (const auto& l : logs) {
    if (l.q.rows() != robot.joints)
      throw InputError::at(l.source, 0, "",
                           "log has " + std::to_string(l.q.rows()) + " joints, the robot " +
                               std::to_string(robot.joints));
    reg.log_start.push_back(total);
    total += l.samples();
  }
  with_model(robot, Eigen::VectorXd(), extras, [&](const auto& arm) {
    using Arm = std::decay_t<decltype(arm)>;
    constexpr int N = Arm::kJoints;
    reg.A.resize(total * N, arm.parameter_count());
    reg.y.resize(total * N);
    typename Arm::Regressor Phi;
    long row = 0;
    for (const auto& l : logs)
      for (long k = 0; k < l.samples(); ++k, row += N) {
        arm.regressor(l.q.col(k), l.dq.col(k), l.ddq.col(k), Phi);
        reg.A.middleRows(row, N) = Phi;
        reg.y.segment(row, N) = l.tau.col(k);
      }
  });
  return reg;
}

namespace {

std::string advice_for(const std::string& name, int n) {
  auto num = [&](std::size_t prefix) { return std::stoi(name.substr(prefix)); };
  if (name.rfind("gamma", 0) == 0) {
    const int g = num(5);
    if (g <= n) {
      const int link = n + 1 - g;
      return name + " (inertia sum from link " + std::to_string(link) + "): accelerate joint " +
             std::to_string(link) + " harder and with varied sign";
    }
    if (g <= 2 * n)
      return name + " (first moment of link " + std::to_string(g - n) + "): move joints up to " +
             std::to_string(g - n) + " across a wide range of angles (gravity) and at speed";
    return name + " (viscous friction of joint " + std::to_string(g - 2 * n) + "): move joint " +
           std::to_string(g - 2 * n) + " at varied speeds";
  }
  if (name.rfind("fc", 0) == 0)
    return name + " (Coulomb friction): reverse joint " + name.substr(2) +
           " often, at varied speeds";
  if (name.rfind("ia", 0) == 0)
    return name + " (armature): accelerate joint " + name.substr(2) + " with varied sign";
  if (name.rfind("off", 0) == 0)
    return name + " (torque offset): collinear with Coulomb friction when joint " + name.substr(3) +
           " never reverses; reverse it, or drop the offset extra";
  return name;
}

/// Residual block over rows [begin, end) of the weighted linear model
/// r = w ∘ (Φθ − τ); its Jacobian is w ∘ Φ (row-major, as Ceres wants).
class LinearRows final : public ceres::CostFunction {
 public:
  LinearRows(const Regression& reg, const Eigen::VectorXd& w, long begin, long end)
      : reg_(reg), w_(w), begin_(begin), end_(end) {
    set_num_residuals(static_cast<int>(end - begin));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(reg.A.cols()));
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const long p = reg_.A.cols(), rows = end_ - begin_;
    const Eigen::Map<const Eigen::VectorXd> th(params[0], p);
    Eigen::Map<Eigen::VectorXd> r(residuals, rows);
    const auto A = reg_.A.middleRows(begin_, rows);
    const auto w = w_.segment(begin_, rows);
    r = w.cwiseProduct(A * th - reg_.y.segment(begin_, rows));
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
          jacobians[0], rows, p);
      J = w.asDiagonal() * A;
    }
    return true;
  }

 private:
  const Regression& reg_;
  const Eigen::VectorXd& w_;
  long begin_, end_;
};

/// The prior's residuals (θ_j − μ_j)/σ_j for every parameter with σ_j² > 0.
class PriorRows : public ceres::CostFunction {
 public:
  PriorRows(const Eigen::VectorXd& mean, const Eigen::VectorXd& var) : mean_(mean) {
    for (long j = 0; j < var.size(); ++j)
      if (var(j) > 0) held_.push_back(j), inv_sd_.push_back(1.0 / std::sqrt(var(j)));
    set_num_residuals(static_cast<int>(held_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(mean.size()));
  }
  bool Evaluate(double const* const* x, double* r, double** J) const override {
    const long p = mean_.size();
    for (std::size_t k = 0; k < held_.size(); ++k) {
      const long j = held_[k];
      r[k] = (x[0][j] - mean_(j)) * inv_sd_[k];
      if (J && J[0]) {
        for (long c = 0; c < p; ++c) J[0][static_cast<long>(k) * p + c] = 0.0;
        J[0][static_cast<long>(k) * p + j] = inv_sd_[k];
      }
    }
    return true;
  }

 private:
  Eigen::VectorXd mean_;
  std::vector<long> held_;
  std::vector<double> inv_sd_;
};

/// Per-row weights 1/σ_i from per-joint variances.
Eigen::VectorXd row_weights(const Regression& reg, const Eigen::VectorXd& var) {
  Eigen::VectorXd w(reg.y.size());
  for (long r = 0; r < w.size(); ++r) w(r) = 1.0 / std::sqrt(var(r % reg.joints));
  return w;
}

Eigen::VectorXd joint_variance(const Regression& reg, const Eigen::VectorXd& res, double dof) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(reg.joints);
  for (long r = 0; r < res.size(); ++r) v(r % reg.joints) += res(r) * res(r);
  const double m = static_cast<double>(reg.samples());
  v /= std::max(1.0, m - dof);
  for (long i = 0; i < v.size(); ++i) v(i) = std::max(v(i), 1e-300);
  return v;
}

/// Weighted least squares by Householder QR; returns θ and (ΦᵀWΦ)⁻¹.
void weighted_qr(const Regression& reg, const Eigen::VectorXd& w, Eigen::VectorXd& theta,
                 Eigen::MatrixXd& bread) {
  const Eigen::MatrixXd Aw = w.asDiagonal() * reg.A;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Aw);
  theta = qr.solve(Eigen::VectorXd(w.cwiseProduct(reg.y)));
  const long p = reg.A.cols();
  const Eigen::MatrixXd R = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd Rinv =
      R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  bread = Rinv * Rinv.transpose();
}

/// (AᵀWA + Λ)⁻¹, Λ the prior's inverse variances (none when `prior` is
/// null): a Householder QR of the whitened rows, 3000 at a time, each block
/// stacked under the R so far, then the prior's rows.  Eigen only, so the
/// same bits on every machine.  False when R is numerically singular
/// (σ_min ≤ 20 (m + p) ε σ_max, SuiteSparseQR's default rank tolerance).
bool whitened_bread(const Regression& reg, const Eigen::VectorXd& w, const Eigen::VectorXd* prior,
                    Eigen::MatrixXd& bread) {
  const long p = reg.A.cols(), rows = reg.y.size();
  const long chunk = std::max<long>(3000, 2 * p);
  Eigen::MatrixXd R(0, p), M;
  auto fold = [&] {  // M holds R's rows on top, the new rows below them
    M.topRows(R.rows()) = R;
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(M);
    const long k = std::min<long>(p, M.rows());
    R = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  };
  for (long b = 0; b < rows; b += chunk) {
    const long len = std::min(rows, b + chunk) - b;
    M.resize(R.rows() + len, p);
    M.bottomRows(len) = w.segment(b, len).asDiagonal() * reg.A.middleRows(b, len);
    fold();
  }
  if (prior != nullptr) {
    std::vector<long> held;
    for (long j = 0; j < p; ++j)
      if ((*prior)(j) > 0) held.push_back(j);
    const long h = static_cast<long>(held.size());
    M.resize(R.rows() + h, p);
    M.bottomRows(h).setZero();
    for (long k = 0; k < h; ++k) {
      const long j = held[static_cast<std::size_t>(k)];
      M(R.rows() + k, j) = 1.0 / std::sqrt((*prior)(j));
    }
    fold();
  }
  if (R.rows() < p || !R.allFinite()) return false;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R);
  const Eigen::VectorXd sv = svd.singularValues();
  const double eps = std::numeric_limits<double>::epsilon();
  if (!(sv(p - 1) > 20.0 * static_cast<double>(rows + p) * eps * sv(0))) return false;
  const Eigen::MatrixXd Rinv =
      R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  bread = Rinv * Rinv.transpose();
  return true;
}

/// Smallest lag beyond which every joint's residual autocorrelation stays
/// below 0.05, doubled (Bartlett window), within [0, m/20].
int automatic_lag(const Regression& reg, const Eigen::VectorXd& res) {
  const int n = reg.joints;
  const long m = reg.samples();
  const long cap = std::max<long>(0, std::min<long>(400, m / 20));
  Eigen::VectorXd c0 = Eigen::VectorXd::Zero(n);
  for (long k = 0; k < m; ++k)
    for (int i = 0; i < n; ++i) c0(i) += res(k * n + i) * res(k * n + i);
  for (long L = 1; L <= cap; ++L) {
    double worst = 0;
    for (int i = 0; i < n; ++i) {
      double c = 0;
      for (long k = L; k < m; ++k) c += res(k * n + i) * res((k - L) * n + i);
      worst = std::max(worst, std::abs(c / c0(i)));
    }
    if (worst < 0.05) return static_cast<int>(std::min<long>(cap, 2 * L));
  }
  return static_cast<int>(cap);
}

/// Sandwich covariance C Ω C with Bartlett-weighted score autocovariances
/// (Newey–West); lags do not cross log boundaries.
Eigen::MatrixXd sandwich(const Regression& reg, const Eigen::VectorXd& w,
                         const Eigen::VectorXd& res, const Eigen::MatrixXd& bread, int lag) {
  const int n = reg.joints;
  const long m = reg.samples(), p = reg.A.cols();
  Eigen::MatrixXd S(p, m);  // scores s_k = Σ_i w_i² Φ_kiᵀ r_ki
  for (long k = 0; k < m; ++k) {
    Eigen::VectorXd s = Eigen::VectorXd::Zero(p);
    for (int i = 0; i < n; ++i) {
      const long r = k * n + i;
      s += reg.A.row(r).transpose() * (w(r) * w(r) * res(r));
    }
    S.col(k) = s;
  }
  std::vector<long> log_of(static_cast<std::size_t>(m));
  for (std::size_t b = 0; b < reg.log_start.size(); ++b)
    for (long k = reg.log_start[b]; k < (b + 1 < reg.log_start.size() ? reg.log_start[b + 1] : m);
         ++k)
      log_of[static_cast<std::size_t>(k)] = static_cast<long>(b);
  Eigen::MatrixXd Om = S * S.transpose();
  for (int L = 1; L <= lag; ++L) {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(p, p);
    for (long k = L; k < m; ++k)
      if (log_of[static_cast<std::size_t>(k)] == log_of[static_cast<std::size_t>(k - L)])
        G.noalias() += S.col(k) * S.col(k - L).transpose();
    Om += (1.0 - L / (lag + 1.0)) * (G + G.transpose());
  }
  return bread * Om * bread;
}

}  // namespace

Identifiability analyse_identifiability(const Regression& reg,
                                        const std::vector<std::string>& names, double tol) {
  Identifiability id;
  const long p = reg.A.cols();
  Eigen::VectorXd norms = reg.A.colwise().norm().transpose();
  std::set<std::string> bad;
  // A column that is zero up to the round-off of the preprocessing (the
  // inertial columns of a log with no motion, say) is not excited: scaling
  // it to unit norm would hide that.
  const double biggest = norms.size() > 0 ? norms.maxCoeff() : 0.0;
  for (long j = 0; j < p; ++j)
    if (!(norms(j) > 1e-8 * biggest))
      bad.insert(names[static_cast<std::size_t>(j)]), norms(j) = 1.0;
  const Eigen::MatrixXd As = reg.A * norms.cwiseInverse().asDiagonal();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(As);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  id.rank = 0;
  for (long j = 0; j < p; ++j) id.rank += sv(j) > tol * sv(0);
  id.condition_number = sv(p - 1) > 0 ? sv(0) / sv(p - 1) : std::numeric_limits<double>::infinity();
  for (long j = id.rank; j < p; ++j) {
    const Eigen::VectorXd v = svd.matrixV().col(j);
    for (long i = 0; i < p; ++i)
      if (std::abs(v(i)) > 0.3) bad.insert(names[static_cast<std::size_t>(i)]);
  }
  for (const auto& b : bad) {
    id.unidentified.push_back(b);
    id.advice += (id.advice.empty() ? "" : "; ") + advice_for(b, reg.joints);
  }
  return id;
}

namespace {
// Ceres logs through glog: in library use, nothing but fatal errors may reach
// the user's stderr ("Logging before InitGoogleLogging", covariance warnings).
void quiet_glog() {
  static const bool done = [] {
    FLAGS_minloglevel = google::GLOG_FATAL;
    FLAGS_stderrthreshold = google::GLOG_FATAL;
    FLAGS_logtostderr = false;
    if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("hosmo");
    return true;
  }();
  (void)done;
}
}  // namespace

Estimate estimate(const Regression& reg, const std::vector<std::string>& names,
                  const EstimateOptions& o) {
  quiet_glog();
  const long p = reg.A.cols();
  if (reg.y.size() < 2 * p)
    throw InputError("too few samples: " + std::to_string(reg.samples()) + " samples give " +
                     std::to_string(reg.y.size()) + " equations for " + std::to_string(p) +
                     " parameters (need at least " + std::to_string(2 * p) + ")");
  Estimate est;
  est.method = o.method;
  est.identifiability = analyse_identifiability(reg, names, o.rank_tolerance);
  const bool map = o.prior_variance.size() == p && (o.prior_variance.array() > 0).any();
  if (map) {
    if (o.method != Method::ml)
      throw InputError("a prior (MAP) needs --method ml, not " +
                       std::string(method_name(o.method)));
    if (o.prior_mean.size() != p || !o.prior_mean.allFinite() ||
        !(o.prior_variance.array() >= 0).all() || !o.prior_variance.allFinite())
      throw InputError("the prior needs a finite mean and a non-negative variance per parameter");
  }
  // With a prior, a parameter the logs leave unexcited is held by it.
  std::vector<std::string> not_held;
  for (const auto& u : est.identifiability.unidentified) {
    const auto it = std::find(names.begin(), names.end(), u);
    const long j = it - names.begin();
    if (map && it != names.end() && o.prior_variance(j) > 0)
      est.identifiability.held_by_prior.push_back(u);
    else
      not_held.push_back(u);
  }
  if ((!map && est.identifiability.rank < p) || !not_held.empty()) {
    std::string list;
    for (const auto& u : not_held) list += (list.empty() ? "" : ", ") + u;
    throw InputError("regressor is rank deficient (rank " +
                     std::to_string(est.identifiability.rank) + " of " + std::to_string(p) +
                     "): not identifiable from these logs: " + list +
                     ". To excite them: " + est.identifiability.advice);
  }
  const int n = reg.joints;
  Eigen::VectorXd w = Eigen::VectorXd::Ones(reg.y.size());
  Eigen::MatrixXd bread;
  if (map) {
    // Start from the prior-regularised least squares (noise variance 1).
    Regression aug = reg;
    std::vector<long> held;
    for (long j = 0; j < p; ++j)
      if (o.prior_variance(j) > 0) held.push_back(j);
    const long m0 = reg.y.size(), h = static_cast<long>(held.size());
    aug.A.conservativeResize(m0 + h, p);
    aug.y.conservativeResize(m0 + h);
    aug.A.bottomRows(h).setZero();
    for (long k = 0; k < h; ++k) {
      const double s = 1.0 / std::sqrt(o.prior_variance(held[static_cast<std::size_t>(k)]));
      aug.A(m0 + k, held[static_cast<std::size_t>(k)]) = s;
      aug.y(m0 + k) = s * o.prior_mean(held[static_cast<std::size_t>(k)]);
    }
    Eigen::VectorXd ones = Eigen::VectorXd::Ones(m0 + h);
    weighted_qr(aug, ones, est.theta, bread);
  } else {
    weighted_qr(reg, w, est.theta, bread);  // OLS start for every method
  }
  Eigen::VectorXd res = reg.y - reg.A * est.theta;
  est.noise_variance = joint_variance(reg, res, static_cast<double>(p) / n);
  est.iterations = 1;
  const bool known = o.known_noise_variance.size() == n;
  if (known && (o.known_noise_variance.array() <= 0).any())
    throw InputError("known noise variances must be positive");
  if (o.method == Method::wls) {
    // Gautier: weights from the OLS residual variance per joint (or the known
    // variances), then refit.
    w = row_weights(reg, known ? o.known_noise_variance : est.noise_variance);
    weighted_qr(reg, w, est.theta, bread);
    res = reg.y - reg.A * est.theta;
    est.noise_variance = joint_variance(reg, res, static_cast<double>(p) / n);
    est.iterations = 2;
  } else if (o.method == Method::ml) {
    // Gaussian likelihood with unknown per-joint variances: alternate the
    // θ step (a Ceres least-squares solve with weights 1/σ_i) and the
    // closed-form variance step σ_i² = RSS_i/m until σ settles.  Each step
    // increases the likelihood; the fixed point is the joint ML estimate.
    Eigen::VectorXd var = known ? o.known_noise_variance : joint_variance(reg, res, 0.0);
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    const long rows = reg.y.size();
    const long chunk = 3000 - 3000 % n;
    for (long b = 0; b < rows; b += chunk)
      problem.AddResidualBlock(new LinearRows(reg, w, b, std::min(rows, b + chunk)), nullptr,
                               est.theta.data());
    if (map)
      problem.AddResidualBlock(new PriorRows(o.prior_mean, o.prior_variance), nullptr,
                               est.theta.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.max_num_iterations = 10;
    so.function_tolerance = 1e-15;
    so.gradient_tolerance = 1e-15;
    so.parameter_tolerance = 1e-15;
    so.num_threads = 1;
    for (est.iterations = 1; est.iterations <= o.max_iterations; ++est.iterations) {
      w = row_weights(reg, var);  // LinearRows reads w by reference
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      if (!summary.IsSolutionUsable())
        throw std::runtime_error("Ceres failed: " + summary.BriefReport());
      res = reg.y - reg.A * est.theta;
      if (known) break;  // fixed weights: one θ step is the ML estimate
      const Eigen::VectorXd nv = joint_variance(reg, res, 0.0);
      const double change = ((nv - var).array() / var.array()).abs().maxCoeff();
      var = nv;
      if (change < o.tolerance) break;
    }
    est.iterations = std::min(est.iterations, o.max_iterations);
    w = row_weights(reg, var);
    est.noise_variance = known ? joint_variance(reg, res, 0.0) : var;
    // (AᵀWA + Λ)⁻¹ by Eigen alone: ceres::Covariance's SPARSE_QR runs
    // SuiteSparse on the system's BLAS and LAPACK, whose last bits differed
    // between machines of the same kind (model files not byte for byte).
    if (!whitened_bread(reg, w, map ? &o.prior_variance : nullptr, bread))
      throw InputError(
          "the covariance of the parameters cannot be computed: the regressor of these logs is "
          "numerically rank deficient. To excite every parameter: " +
          (est.identifiability.advice.empty()
               ? std::string("record a richer motion (hosmo excite designs one)")
               : est.identifiability.advice));
  }
  // White-noise covariance: (ΦᵀWΦ)⁻¹ (times the pooled variance for OLS).
  est.covariance_white = bread;
  if (o.method == Method::ols) est.covariance_white *= est.noise_variance.mean();
  est.correlation_lag = o.correlation_lag >= 0 ? o.correlation_lag : automatic_lag(reg, res);
  est.covariance = sandwich(reg, w, res, bread, est.correlation_lag);
  if (map) {
    // The prior's share of the posterior: with white noise, sandwich +
    // bread Λ bread is the posterior covariance (AᵀWA + Λ)⁻¹ = bread.
    Eigen::VectorXd lambda = Eigen::VectorXd::Zero(p);
    for (long j = 0; j < p; ++j)
      if (o.prior_variance(j) > 0) lambda(j) = 1.0 / o.prior_variance(j);
    est.covariance += bread * lambda.asDiagonal() * bread;
  }
  return est;
}

namespace {
/// Scalar of the EIV Jacobians: ∂τ/∂(q, q̇, q̈), 3N derivatives.
template <int N>
struct JetFor {
  using type = ceres::Jet<double, 3 * N>;
};
}  // namespace

Estimate estimate_errors_in_variables(const RobotDescription& robot, const RegressorExtras& extras,
                                      const std::vector<PreprocessedLog>& logs,
                                      const std::vector<std::string>& names,
                                      const EstimateOptions& options, const Eigen::VectorXd& sq) {
  const int n = robot.joints;
  if (sq.size() != n || (sq.array() < 0).any())
    throw InputError(
        "errors-in-variables needs one non-negative position noise variance per joint");
  const Regression reg = build_regression(robot, extras, logs);
  EstimateOptions mo = options;
  mo.method = Method::ml;
  Estimate est = estimate(reg, names, mo);  // start, and identifiability checks
  const bool known = options.known_noise_variance.size() == n;
  Eigen::VectorXd ctau = known ? options.known_noise_variance : est.noise_variance;
  Regression white = reg;
  with_model_scalar<JetFor>(robot, Eigen::VectorXd(), extras, [&](const auto& arm0) {
    using Arm = std::decay_t<decltype(arm0)>;
    constexpr int N = Arm::kJoints;
    using J = typename Arm::scalar_type;
    using VJ = Eigen::Matrix<J, N, 1>;
    for (int it = 0; it < 20; ++it) {
      const Arm arm = ModelFactory<Arm>::make(robot, est.theta, extras);
      Eigen::VectorXd extra_var = Eigen::VectorXd::Zero(N);  // mean of diag(J C_x Jᵀ)
      long row = 0;
      for (const auto& l : logs) {
        const Eigen::Matrix3d& G = l.derivative_noise_gain;
        for (long k = 0; k < l.samples(); ++k, row += N) {
          VJ q, dq, ddq;
          for (int i = 0; i < N; ++i) {
            q(i) = J(l.q(i, k), i);
            dq(i) = J(l.dq(i, k), N + i);
            ddq(i) = J(l.ddq(i, k), 2 * N + i);
          }
          const VJ tau = arm.inverse_dynamics(q, dq, ddq);
          Eigen::Matrix<double, N, N> C = Eigen::Matrix<double, N, N>::Zero();
          for (int j = 0; j < N; ++j) {
            Eigen::Matrix<double, N, 3> Jj;  // ∂τ/∂(q_j, q̇_j, q̈_j)
            for (int i = 0; i < N; ++i)
              Jj.row(i) << tau(i).v(j), tau(i).v(N + j), tau(i).v(2 * N + j);
            C += sq(j) * Jj * G * Jj.transpose();
          }
          extra_var += C.diagonal();
          C.diagonal() += ctau;
          const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(C);
          white.A.middleRows(row, N) = llt.matrixL().solve(reg.A.middleRows(row, N));
          white.y.segment(row, N) = llt.matrixL().solve(reg.y.segment(row, N));
        }
      }
      extra_var /= static_cast<double>(reg.samples());
      const Eigen::HouseholderQR<Eigen::MatrixXd> qr(white.A);
      const Eigen::VectorXd next = qr.solve(white.y);
      const double change =
          ((next - est.theta).array().abs() / (est.theta.array().abs() + 1e-12)).maxCoeff();
      est.theta = next;
      est.iterations = it + 1;
      if (!known) {
        // C_τ from what the residual holds beyond the propagated position noise.
        const Eigen::VectorXd resid = joint_variance(reg, reg.y - reg.A * est.theta, 0.0);
        ctau = (resid - extra_var).cwiseMax(1e-3 * resid);
      }
      if (change < 1e-10) break;
    }
  });
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(white.y.size());
  Eigen::MatrixXd bread;
  Eigen::VectorXd theta;
  weighted_qr(white, ones, theta, bread);
  const Eigen::VectorXd res = white.y - white.A * theta;
  est.method = Method::eiv;
  est.noise_variance = ctau;
  est.covariance_white = bread;
  est.correlation_lag =
      options.correlation_lag >= 0 ? options.correlation_lag : automatic_lag(white, res);
  est.covariance = sandwich(white, ones, res, bread, est.correlation_lag);
  return est;
}

Eigen::MatrixXd bootstrap(const Regression& reg, const std::vector<std::string>& names,
                          const EstimateOptions& options, int runs, long block, std::uint64_t seed,
                          const ParallelFor& parallel_for) {
  const int n = reg.joints;
  const long m = reg.samples();
  block = std::clamp<long>(block, 1, std::max<long>(1, m / 4));
  // Every block start of every run first, in order, from the one stream.
  Rng rng(seed);
  std::vector<std::vector<long>> starts(static_cast<std::size_t>(runs));
  for (auto& s : starts)
    for (long k = 0; k < m; k += block)
      s.push_back(static_cast<long>(rng.uniform() * static_cast<double>(m - block + 1)));
  Eigen::MatrixXd out(reg.A.cols(), runs);
  auto run = [&](long r) {
    Regression b;
    b.joints = n;
    b.A.resize(m * n, reg.A.cols());
    b.y.resize(m * n);
    b.log_start = {0};
    const std::vector<long>& s = starts[static_cast<std::size_t>(r)];
    for (long k = 0, i = 0; k < m; k += block, ++i) {
      const long start = s[static_cast<std::size_t>(i)];
      const long len = std::min(block, m - k);
      b.A.middleRows(k * n, len * n) = reg.A.middleRows(start * n, len * n);
      b.y.segment(k * n, len * n) = reg.y.segment(start * n, len * n);
    }
    out.col(r) = estimate(b, names, options).theta;  // each run its own column
  };
  if (parallel_for)
    parallel_for(runs, run);
  else
    for (long r = 0; r < runs; ++r) run(r);
  return out;
}

Validation validate(const Regression& reg, const Eigen::VectorXd& theta) {
  const int n = reg.joints;
  Validation v;
  const Eigen::VectorXd pred = reg.A * theta;
  Eigen::VectorXd den = Eigen::VectorXd::Zero(n);
  std::vector<Nrmse> err(static_cast<std::size_t>(n));
  for (long r = 0; r < reg.y.size(); ++r) {
    const int i = static_cast<int>(r % n);
    den(i) += reg.y(r) * reg.y(r);
    err[static_cast<std::size_t>(i)].add(pred(r), reg.y(r));
  }
  Eigen::VectorXd num(n);  // Σ (τ_i − Φ_iθ)², the same sums the NRMSE uses
  v.nrmse.resize(n);
  for (int i = 0; i < n; ++i) {
    num(i) = err[static_cast<std::size_t>(i)].sum_squared_error;
    v.nrmse(i) = err[static_cast<std::size_t>(i)].value();
  }
  v.relative_error = (num.array() / den.array()).sqrt();
  v.relative_error_total = std::sqrt(num.sum() / den.sum());
  return v;
}

}  // namespace hosmo
