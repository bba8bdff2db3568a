/// @file
/// Physically consistent identification (see physical.hpp).
#include "hosmo/ident/physical.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "hosmo/core/error.hpp"

namespace hosmo {

Eigen::Matrix4d pseudo_inertia(const double* pi) {
  Eigen::Matrix3d I;
  I << pi[0], pi[1], pi[2], pi[1], pi[3], pi[4], pi[2], pi[4], pi[5];
  Eigen::Matrix4d J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
  J.topRightCorner<3, 1>() << pi[6], pi[7], pi[8];
  J.bottomLeftCorner<1, 3>() = J.topRightCorner<3, 1>().transpose();
  J(3, 3) = pi[9];
  return J;
}

namespace {

/// The ten standard parameters of a pseudo-inertia (pseudo_inertia's
/// inverse): I = tr(Σ)·1 − Σ, h = J(0:3, 3), m = J44.
Eigen::Matrix<double, 10, 1> standard_from_pseudo_inertia(const Eigen::Matrix4d& J) {
  const Eigen::Matrix3d S = J.topLeftCorner<3, 3>();
  const Eigen::Matrix3d I = S.trace() * Eigen::Matrix3d::Identity() - S;
  Eigen::Matrix<double, 10, 1> pi;
  pi << I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2), J(0, 3), J(1, 3), J(2, 3), J(3, 3);
  return pi;
}

}  // namespace

bool log_cholesky_from_standard(const double* pi, double* x) {
  const Eigen::Matrix4d J = pseudo_inertia(pi);
  // J = U Uᵀ with U upper triangular: the Cholesky factor of J with its
  // rows and columns reversed.
  const Eigen::Matrix4d R = J.reverse();
  const Eigen::LLT<Eigen::Matrix4d> llt(R);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix4d L = llt.matrixL();
  const Eigen::Matrix4d U = L.reverse();
  if (!(U.diagonal().array() > 0).all() || !U.allFinite()) return false;
  const double e = U(3, 3);
  const Eigen::Matrix4d V = U / e;
  x[0] = std::log(e);
  x[1] = std::log(V(0, 0));
  x[2] = std::log(V(1, 1));
  x[3] = std::log(V(2, 2));
  x[4] = V(0, 1);
  x[5] = V(1, 2);
  x[6] = V(0, 2);
  x[7] = V(0, 3);
  x[8] = V(1, 3);
  x[9] = V(2, 3);
  return true;
}

Eigen::VectorXd link_feasibility(const Eigen::VectorXd& standard, int links) {
  Eigen::VectorXd e(links);
  for (int i = 0; i < links; ++i) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(
        pseudo_inertia(standard.data() + 10 * i), Eigen::EigenvaluesOnly);
    e(i) = es.eigenvalues()(0);
  }
  return e;
}

namespace {

/// Whitened data cost as ‖M π − c‖² (+ a constant), M = R P with RᵀR = ΦᵀWΦ.
struct DataRows {
  const Eigen::MatrixXd* M;
  const Eigen::VectorXd* c;
  int links = 0;
  int tail = 0;  ///< friction and drive parameters after the links'

  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    const long cols = M->cols();
    std::vector<T> pi(static_cast<std::size_t>(cols));
    for (int l = 0; l < links; ++l) standard_from_log_cholesky(p[l], pi.data() + 10 * l);
    for (int j = 0; j < tail; ++j) pi[static_cast<std::size_t>(10 * links + j)] = p[links][j];
    for (long i = 0; i < M->rows(); ++i) {
      T s(-(*c)(i));
      for (long j = 0; j < cols; ++j) s += (*M)(i, j) * pi[static_cast<std::size_t>(j)];
      r[i] = s;
    }
    return true;
  }
};

/// The prior's residuals (π_j(x) − μ_j)/σ_j of one link.
struct LinkPrior {
  Eigen::Matrix<double, 10, 1> mean, inv_sd;  // inv_sd 0: no prior
  template <typename T>
  bool operator()(const T* x, T* r) const {
    T pi[10];
    standard_from_log_cholesky(x, pi);
    for (int j = 0; j < 10; ++j) r[j] = (pi[j] - mean(j)) * inv_sd(j);
    return true;
  }
};

/// A weak prior on a link's log-Cholesky numbers, (x − x₀)/σ: the
/// directions neither the data nor the robot file's prior hold would
/// otherwise drift to the cone's edge (a degenerate body, x → −∞).
struct LogCholeskyPrior {
  Eigen::Matrix<double, 10, 1> x0;
  double inv_sd = 1.0 / 3.0;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int j = 0; j < 10; ++j) r[j] = (x[j] - x0(j)) * inv_sd;
    return true;
  }
};

/// The prior's residuals of the friction and drive parameters (linear).
class TailPrior final : public ceres::CostFunction {
 public:
  TailPrior(Eigen::VectorXd mean, Eigen::VectorXd inv_sd)
      : mean_(std::move(mean)), inv_sd_(std::move(inv_sd)) {
    set_num_residuals(static_cast<int>(mean_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(mean_.size()));
  }
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const long k = mean_.size();
    for (long j = 0; j < k; ++j) r[j] = (p[0][j] - mean_(j)) * inv_sd_(j);
    if (J && J[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> m(J[0], k,
                                                                                           k);
      m = inv_sd_.asDiagonal();
    }
    return true;
  }

 private:
  Eigen::VectorXd mean_, inv_sd_;
};

}  // namespace

PhysicalFit physical_fit(const Regression& reg, const BaseParameters& base,
                         const Eigen::VectorXd& noise_variance,
                         const Eigen::VectorXd& beta_unconstrained, const RegressorExtras& extras,
                         int links, const PhysicalOptions& o) {
  const int n = reg.joints;
  const long r = base.rank;
  const long p = base.combination.cols();
  const int tail = static_cast<int>(p) - 10 * links;
  if (reg.A.cols() != r || beta_unconstrained.size() != r || tail < links ||
      noise_variance.size() != n || o.prior_mean.size() != p || o.prior_variance.size() != p)
    throw std::invalid_argument("physical_fit: sizes do not match");
  if (!(noise_variance.array() > 0).all())
    throw InputError("--physical: the noise variance of every joint must be positive");

  // H = ΦᵀWΦ and g = ΦᵀWy with W = diag(1/σ_i²), from the rows.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(r, r);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(r);
  double yy = 0;
  {
    const long rows = reg.y.size();
    Eigen::MatrixXd Aw(rows, r);
    Eigen::VectorXd yw(rows);
    for (long k = 0; k < rows; ++k) {
      const double s = 1.0 / std::sqrt(noise_variance(k % n));
      Aw.row(k) = s * reg.A.row(k);
      yw(k) = s * reg.y(k);
    }
    H.selfadjointView<Eigen::Lower>().rankUpdate(Aw.transpose());
    H = H.selfadjointView<Eigen::Lower>();
    g = Aw.transpose() * yw;
    yy = yw.squaredNorm();
  }
  // ‖W^½(Φβ − y)‖² = ‖Rβ − c‖² + (yy − ‖c‖²) with H = V D Vᵀ, R = D^½ Vᵀ,
  // c = D^-½ Vᵀ g (directions with D = 0 carry no data).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
  const Eigen::VectorXd d = es.eigenvalues();
  const double dmax = std::max(d.maxCoeff(), 0.0);
  Eigen::MatrixXd R(r, r);
  Eigen::VectorXd c(r);
  for (long i = 0; i < r; ++i) {
    const double di = d(i) > 1e-14 * dmax ? d(i) : 0.0;
    R.row(i) = std::sqrt(di) * es.eigenvectors().col(i).transpose();
    c(i) = di > 0 ? es.eigenvectors().col(i).dot(g) / std::sqrt(di) : 0.0;
  }
  const double constant = yy - c.squaredNorm();
  const Eigen::MatrixXd M = R * base.combination;
  auto data_cost = [&](const Eigen::VectorXd& beta) {
    return (R * beta - c).squaredNorm() + constant;
  };

  PhysicalFit f;
  f.unconstrained_data_cost = data_cost(beta_unconstrained);

  // The standard set nearest the prior that reduces to β̂:
  // π = μ + Σ Pᵀ (P Σ Pᵀ)⁻¹ (β̂ − P μ); parameters without a prior variance
  // get a small one so that P Σ Pᵀ is invertible.
  {
    Eigen::VectorXd var = o.prior_variance;
    const double vmax = std::max(var.maxCoeff(), 1e-12);
    for (long j = 0; j < p; ++j) var(j) = std::max(var(j), 1e-6 * vmax);
    const Eigen::MatrixXd SP = var.asDiagonal() * base.combination.transpose();
    const Eigen::MatrixXd G = base.combination * SP;
    f.unconstrained_standard =
        o.prior_mean + SP * G.completeOrthogonalDecomposition().solve(
                                beta_unconstrained - base.combination * o.prior_mean);
    f.unconstrained_link_min_eigenvalue = link_feasibility(f.unconstrained_standard, links);
    for (int l = 0; l < links; ++l)
      if (!(f.unconstrained_link_min_eigenvalue(l) > 0)) f.infeasible_links.push_back(l + 1);
  }

  // Two starts, the better end kept: the nominal links, and the nearest
  // standard set of β̂ above (close to the data's optimum).  Each link is
  // first made a rigid body if it is not: the pseudo-inertia's eigenvalues
  // are lifted to at least 1e-4 of its largest.  The tail is clamped to its
  // bounds.  (The cost is convex in π, but where the optimum lies near the
  // cone's edge a start far from it can stall on the parametrisation's
  // flat exponential tails.)
  const int bounded = n * (1 + (extras.coulomb ? 1 : 0) + (extras.armature ? 1 : 0));
  auto start_from = [&](const Eigen::VectorXd& standard,
                        std::vector<Eigen::Matrix<double, 10, 1>>& x, Eigen::VectorXd& t) {
    x.resize(static_cast<std::size_t>(links));
    for (int l = 0; l < links; ++l) {
      const Eigen::Matrix4d J = pseudo_inertia(standard.data() + 10 * l);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> je(J);
      const double top = std::max(je.eigenvalues()(3), 1e-9);
      const Eigen::Vector4d lam = je.eigenvalues().cwiseMax(1e-4 * top);
      const Eigen::Matrix4d J2 =
          je.eigenvectors() * lam.asDiagonal() * je.eigenvectors().transpose();
      const Eigen::Matrix<double, 10, 1> pi = standard_from_pseudo_inertia(J2);
      if (!log_cholesky_from_standard(pi.data(), x[static_cast<std::size_t>(l)].data()))
        throw InputError("--physical: link " + std::to_string(l + 1) +
                         "'s parameters cannot be made a rigid body to start from");
    }
    t = standard.tail(tail);
    for (int j = 0; j < bounded; ++j) t(j) = std::max(t(j), 0.0);
  };

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;

  std::vector<Eigen::Matrix<double, 10, 1>> x0;  // the nominal links' numbers
  auto solve = [&](std::vector<Eigen::Matrix<double, 10, 1>>& x, Eigen::VectorXd& t) {
    ceres::Problem problem;
    auto* dc =
        new ceres::DynamicAutoDiffCostFunction<DataRows, 10>(new DataRows{&M, &c, links, tail});
    std::vector<double*> blocks;
    for (int l = 0; l < links; ++l) {
      dc->AddParameterBlock(10);
      blocks.push_back(x[static_cast<std::size_t>(l)].data());
    }
    dc->AddParameterBlock(tail);
    blocks.push_back(t.data());
    dc->SetNumResiduals(static_cast<int>(r));
    problem.AddResidualBlock(dc, nullptr, blocks);
    for (int l = 0; l < links; ++l) {
      LinkPrior lp;
      lp.mean = o.prior_mean.segment<10>(10 * l);
      for (int j = 0; j < 10; ++j) {
        const double v = o.prior_variance(10 * l + j);
        lp.inv_sd(j) = v > 0 ? 1.0 / std::sqrt(v) : 0.0;
      }
      if ((lp.inv_sd.array() > 0).any())
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<LinkPrior, 10, 10>(new LinkPrior(lp)), nullptr,
            x[static_cast<std::size_t>(l)].data());
    }
    for (int l = 0; l < links; ++l)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LogCholeskyPrior, 10, 10>(
                                   new LogCholeskyPrior{x0[static_cast<std::size_t>(l)]}),
                               nullptr, x[static_cast<std::size_t>(l)].data());
    Eigen::VectorXd inv(tail);
    for (int j = 0; j < tail; ++j) {
      const double v = o.prior_variance(10 * links + j);
      inv(j) = v > 0 ? 1.0 / std::sqrt(v) : 0.0;
    }
    if ((inv.array() > 0).any())
      problem.AddResidualBlock(new TailPrior(o.prior_mean.tail(tail), inv), nullptr, t.data());
    for (int j = 0; j < bounded; ++j) problem.SetParameterLowerBound(t.data(), j, 0.0);
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (!summary.IsSolutionUsable())
      throw std::runtime_error("Ceres failed (--physical): " + summary.BriefReport());
    return summary;
  };

  std::vector<Eigen::Matrix<double, 10, 1>> x, x2;
  Eigen::VectorXd t, t2;
  start_from(o.prior_mean, x, t);
  x0 = x;
  ceres::Solver::Summary best = solve(x, t);
  start_from(f.unconstrained_standard, x2, t2);
  const ceres::Solver::Summary second = solve(x2, t2);
  int iterations = static_cast<int>(best.iterations.size() + second.iterations.size());
  if (second.final_cost < best.final_cost) {
    x = x2, t = t2;
    best = second;
  }
  f.iterations = iterations;
  f.report = best.BriefReport();
  f.converged = best.termination_type == ceres::CONVERGENCE;

  f.standard.resize(p);
  for (int l = 0; l < links; ++l)
    standard_from_log_cholesky(x[static_cast<std::size_t>(l)].data(), f.standard.data() + 10 * l);
  f.standard.tail(tail) = t;
  f.beta = base.combination * f.standard;
  f.link_min_eigenvalue.resize(links);
  for (int l = 0; l < links; ++l) {  // link_feasibility, with the largest eigenvalue too
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> je(
        pseudo_inertia(f.standard.data() + 10 * l), Eigen::EigenvaluesOnly);
    f.link_min_eigenvalue(l) = je.eigenvalues()(0);
    if (je.eigenvalues()(0) <= 1e-9 * je.eigenvalues()(3)) f.edge_links.push_back(l + 1);
  }
  f.data_cost = data_cost(f.beta);
  return f;
}

}  // namespace hosmo
