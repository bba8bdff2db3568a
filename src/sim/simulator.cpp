/// @file
/// Closed-loop simulator (see simulator.hpp and docs/simulator.md).
#include "hosmo/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>

#include "hosmo/core/error.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/core/number.hpp"
#include "hosmo/core/random.hpp"
#include "hosmo/core/spatial_model.hpp"

namespace hosmo {

namespace {

double quantize(double v, double step) { return step > 0 ? std::round(v / step) * step : v; }

}  // namespace

Eigen::VectorXd evaluate_faults(const std::vector<FaultSpec>& faults, double t,
                                const Eigen::VectorXd& tau, std::vector<double>& stuck) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(tau.size());
  stuck.resize(faults.size(), std::nan(""));
  for (std::size_t f = 0; f < faults.size(); ++f) {
    const FaultSpec& s = faults[f];
    if (t < s.start || t >= s.end) continue;
    const int j = s.joint;
    const double dt = t - s.start;
    using K = FaultSpec::Kind;
    switch (s.kind) {
      case K::abrupt:
        d(j) += s.magnitude;
        break;
      case K::sinusoidal:
        d(j) += s.magnitude * std::sin(2 * M_PI * s.frequency * dt + s.phase);
        break;
      case K::ramp:
        d(j) += s.magnitude * std::min(1.0, dt / s.ramp_time);
        break;
      case K::intermittent:
        if (std::fmod(dt, s.period) < s.duty * s.period) d(j) += s.magnitude;
        break;
      case K::loss_of_effectiveness:
        d(j) -= s.magnitude * tau(j);
        break;
      case K::stuck:
        if (std::isnan(stuck[f])) stuck[f] = tau(j);
        d(j) += stuck[f] - tau(j);
        break;
    }
  }
  return d;
}

namespace {

/// The truth plant of a planar arm: θ, plus the scenario's unmodelled
/// Coulomb friction and a tip payload (a point mass m at the end of link n:
/// μ_k += m l_k and I_k += m l_k² for all k).  `coulomb` gets the plant's
/// Coulomb levels.  A model family brings its own overload.
template <int N>
PlanarArm<double, N> make_plant(const PlanarArm<double, N>& /*nominal*/,
                                const RobotDescription& robot, const Eigen::VectorXd& theta,
                                const PlantSpec& plant, Eigen::VectorXd& coulomb) {
  const ArmGeometry<N> geo = robot.geometry<N>();
  ArmParameters<double, N> pp = ArmParameters<double, N>::from_theta(theta, robot.extras);
  if (plant.coulomb.size() == N) pp.coulomb += plant.coulomb;
  if (plant.payload > 0) {
    double acc = 0.0;
    for (int k = N - 1; k >= 0; --k) {
      pp.first_moment(k) += plant.payload * geo.length(k);
      acc += plant.payload * geo.length(k) * geo.length(k);
      pp.inertia_sum(k) += acc;
    }
  }
  coulomb = pp.coulomb;
  return PlanarArm<double, N>(geo, pp);
}

/// The truth plant of a spatial arm: θ = β embedded into standard
/// parameters, plus the unmodelled Coulomb friction and a payload: a point
/// mass m at the flange, added to link n (mass, first moment m p and
/// inertia m(|p|² 1 − p pᵀ) about frame n's origin, p the flange origin).
template <int N>
SpatialModel<double, N> make_plant(const SpatialModel<double, N>& nominal,
                                   const RobotDescription& robot, const Eigen::VectorXd& theta,
                                   const PlantSpec& plant, Eigen::VectorXd& coulomb) {
  const RegressorExtras& extras = nominal.full().extras();
  auto pp = ChainParameters<double, N>::from_theta(nominal.base().embed(theta), extras);
  if (plant.coulomb.size() == N) pp.coulomb += plant.coulomb;
  if (plant.payload > 0) {
    const Eigen::Vector3d p = robot.spatial->tip_p;
    auto& l = pp.links[N - 1];
    l.mass += plant.payload;
    l.first_moment += plant.payload * p;
    l.inertia +=
        plant.payload * (p.squaredNorm() * Eigen::Matrix3d::Identity() - p * p.transpose());
  }
  coulomb = pp.coulomb;
  return SpatialModel<double, N>(SpatialChain<double, N>(nominal.full().geometry(), pp, extras),
                                 std::make_shared<BaseParameters>(nominal.base()));
}

/// The closed loop on any runtime model: the controller uses `nominal`,
/// the truth plant is drawn around it; only the model interface is called.
template <RuntimeModel Arm>
SimulationResult run(const Scenario& sc, const Arm& nominal,
                     const std::function<void(long, long)>& progress) {
  constexpr int N = Arm::kJoints;
  using Vec = typename Arm::Vec;
  using Mat = typename Arm::Mat;
  const RobotDescription& robot = sc.robot;
  const double h = robot.sample_time;
  const long samples = static_cast<long>(std::floor(sc.duration / h + 1e-9)) + 1;

  Rng rng(sc.seed);
  Rng plant_rng = rng.split(), noise_rng = rng.split();
  // A plant seed of its own lets several scenarios share one "physical robot".
  if (sc.plant.seed != 0) plant_rng = Rng(sc.plant.seed);
  Rng position_rng = rng.split();  // drawn from only when position noise is on

  // Truth plant: nominal θ with mismatch, kept physically valid (B positive definite).
  Eigen::VectorXd theta = robot.parameters;
  const bool full_covariance = sc.plant.covariance.size() > 0;
  Eigen::MatrixXd cov_root;  // S with S Sᵀ = Cov (symmetric square root: PSD is enough)
  if (full_covariance) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sc.plant.covariance);
    cov_root = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
               es.eigenvectors().transpose();
  }
  if (sc.plant.relative_std > 0 || sc.plant.sample_variance || full_covariance) {
    for (int attempt = 0;; ++attempt) {
      Eigen::VectorXd cand = robot.parameters;
      for (long i = 0; i < cand.size(); ++i) {
        if (sc.plant.relative_std > 0) cand(i) *= 1.0 + sc.plant.relative_std * plant_rng.normal();
        if (sc.plant.sample_variance) cand(i) += std::sqrt(robot.variances(i)) * plant_rng.normal();
      }
      if (full_covariance) {
        Eigen::VectorXd xi(cand.size());
        for (long i = 0; i < xi.size(); ++i) xi(i) = plant_rng.normal();
        cand += cov_root * xi;
      }
      if (min_inertia_eigenvalue(robot, cand) > 0) {
        theta = cand;
        break;
      }
      if (attempt > 100) throw std::runtime_error("could not draw a physically valid plant");
    }
  }
  Eigen::VectorXd plant_coulomb;
  const Arm plant = make_plant(nominal, robot, theta, sc.plant, plant_coulomb);

  SimulationResult out;
  out.joints = N;
  out.sample_time = h;
  out.t.resize(samples);
  for (auto* m : {&out.q, &out.q_true, &out.dq, &out.ddq, &out.tau, &out.fault, &out.tau_applied})
    m->resize(N, samples);
  out.plant_theta = theta;
  out.plant_coulomb = plant_coulomb;

  Vec qstep = Vec::Zero(), tstep = Vec::Zero(), limit;
  for (int i = 0; i < N; ++i) {
    limit(i) = robot.torque_limits(i);
    if (sc.sensors.quantize_position && robot.resolver_bits > 0)
      qstep(i) = 2 * M_PI / (std::ldexp(1.0, robot.resolver_bits) * robot.reducer_ratios(i));
    if (sc.sensors.quantize_torque && robot.dac_bits > 0 && std::isfinite(limit(i)))
      tstep(i) = 2 * limit(i) / std::ldexp(1.0, robot.dac_bits);
  }
  const double noise_std = std::sqrt(std::max(0.0, sc.sensors.torque_noise_variance));
  const Vec kp = sc.controller.kp, kd = sc.controller.kd;

  Eigen::VectorXd qr, dqr, ddqr;
  evaluate_reference(sc.trajectory, N, 0.0, qr, dqr, ddqr);
  Vec q = qr, dq = dqr;
  if (sc.plant.initial_offset.size() == N) q += sc.plant.initial_offset;
  Vec q_meas_prev = q;
  bool first = true;
  std::vector<double> stuck;

  // Sub-optimal SOSM state per joint (Bartolini et al.): w integrates ±α V_M.
  Vec w = Vec::Zero(), sig_prev = Vec::Zero(), dsig_prev = Vec::Zero(), sig_max = Vec::Zero();

  const int sub = std::max(1, sc.substeps);
  // The smooth Coulomb friction F_c tanh(q̇/v_c) is stiff near q̇ = 0: its
  // slope D_i = |F_c,i|/v_c · (1 − tanh²(q̇_i/v_c)) over the joint's inertia is
  // a rate λ = λ_max(D½ B⁻¹ D½) that RK4 integrates stably only for
  // λ h_s ≤ 2.78.  A period where λ h/substeps > 2 takes ⌈λ h/2⌉ sub-steps
  // instead, with D at the least |q̇_i| the period can reach (|q̇_i| − |q̈_i| h).
  // (A light wrist without armature: 0.3 N·m of friction on 0.001 kg·m² is
  // λ = 3·10⁴/s at rest, where 4 sub-steps of 0.25 ms ring and bias a fit.)
  const Vec peak_slope = plant_coulomb.cwiseAbs() / robot.coulomb_velocity;
  const bool stiff_friction = peak_slope.maxCoeff() > 0;
  constexpr double kStableRate = 2.0;  // λ h_s, within RK4's 2.78
  constexpr int kMaxSubsteps = 100000;
  auto substeps_at = [&](const Vec& qk, const Vec& dqk, const Vec& ddqk) {
    if (!stiff_friction) return sub;
    Vec slope;
    for (int i = 0; i < N; ++i) {
      const double v = std::max(0.0, std::abs(dqk(i)) - std::abs(ddqk(i)) * h);
      const double th = std::tanh(v / robot.coulomb_velocity);
      slope(i) = peak_slope(i) * (1 - th * th);
    }
    // Beyond about 19 v_c from a reversal tanh rounds to ±1: no slope at all.
    if (slope.maxCoeff() == 0) return sub;
    const Mat Binv = plant.inertia(qk).ldlt().solve(Mat::Identity());
    // λ_max ≤ trace(D½ B⁻¹ D½) = Σ D_i (B⁻¹)_ii: the eigenvalues only when it matters.
    if (slope.dot(Binv.diagonal()) * h / sub <= kStableRate) return sub;
    const Vec root = slope.cwiseSqrt();
    const Mat M = root.asDiagonal() * Binv * root.asDiagonal();
    const double rate =
        Eigen::SelfAdjointEigenSolver<Mat>(M, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    const double need = std::ceil(rate * h / kStableRate);
    if (!(need <= kMaxSubsteps))
      throw InputError::at(sc.source, 0, "plant.coulomb",
                           "the plant's Coulomb friction is too stiff for its inertia near a "
                           "velocity reversal (a rate of " +
                               format_significant(rate, 3) + " /s would need over " +
                               std::to_string(kMaxSubsteps) +
                               " RK4 sub-steps per period): lower it, or raise the robot "
                               "file's coulomb_velocity (" +
                               format_number(robot.coulomb_velocity) + " rad/s)");
    return std::max(sub, static_cast<int>(need));
  };
  out.max_substeps = sub;
  for (long k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) * h;
    evaluate_reference(sc.trajectory, N, t, qr, dqr, ddqr);
    Vec qm;
    for (int i = 0; i < N; ++i) {
      const double noisy = sc.sensors.position_noise_std > 0
                               ? q(i) + sc.sensors.position_noise_std * position_rng.normal()
                               : q(i);
      qm(i) = quantize(noisy, qstep(i));
    }
    const Vec dq_est = first ? Vec(dqr) : Vec((qm - q_meas_prev) / h);
    const Vec e = Vec(qr) - qm, de = Vec(dqr) - dq_est;
    Vec acc = Vec(ddqr) + kd.cwiseProduct(de) + kp.cwiseProduct(e);
    if (sc.controller.sliding_mode) {
      for (int i = 0; i < N; ++i) {
        const double s = de(i) + sc.controller.sm_surface(i) * e(i);
        if (!first) {
          const double ds = s - sig_prev(i);
          if (ds * dsig_prev(i) < 0) sig_max(i) = sig_prev(i);  // extremum at k−1
          if (ds != 0) dsig_prev(i) = ds;
        } else {
          sig_max(i) = s;
        }
        const double arg = s - 0.5 * sig_max(i);
        const double alpha = (arg * (sig_max(i) - s) > 0) ? sc.controller.sm_alpha_star : 1.0;
        w(i) += h * alpha * sc.controller.sm_gain(i) * ((arg > 0) - (arg < 0));
        sig_prev(i) = s;
      }
      acc += w;
    }
    Vec tau = nominal.inertia(qm) * acc + nominal.bias(qm, dq_est);
    for (int i = 0; i < N; ++i) {
      if (sc.sensors.saturate && std::isfinite(limit(i)))
        tau(i) = std::clamp(tau(i), -limit(i), limit(i));
      tau(i) = quantize(tau(i), tstep(i));
      if (sc.sensors.saturate && std::isfinite(limit(i)))
        tau(i) = std::clamp(tau(i), -limit(i), limit(i));
    }
    const Eigen::VectorXd tau_x = tau;
    const Vec fault = evaluate_faults(sc.faults, t, tau_x, stuck);
    Vec applied = tau + fault, logged = tau;
    const bool on_input = sc.sensors.torque_noise_site == SensorSpec::NoiseSite::input;
    if (noise_std > 0)
      for (int i = 0; i < N; ++i)
        (on_input ? applied : logged)(i) += noise_std * noise_rng.normal();

    out.t(k) = t;
    out.q.col(k) = qm;
    out.q_true.col(k) = q;
    out.dq.col(k) = dq;
    out.tau.col(k) = logged;
    out.fault.col(k) = fault;
    out.tau_applied.col(k) = applied;
    out.ddq.col(k) = plant.forward_dynamics(q, dq, applied);

    // RK4 over the control period, torque held (zero-order hold).
    const int steps = substeps_at(q, dq, out.ddq.col(k));
    out.max_substeps = std::max(out.max_substeps, steps);
    const double hs = h / steps;
    for (int s = 0; s < steps; ++s) {
      const Vec k1q = dq, k1v = plant.forward_dynamics(q, dq, applied);
      const Vec q2 = q + 0.5 * hs * k1q, v2 = dq + 0.5 * hs * k1v;
      const Vec k2q = v2, k2v = plant.forward_dynamics(q2, v2, applied);
      const Vec q3 = q + 0.5 * hs * k2q, v3 = dq + 0.5 * hs * k2v;
      const Vec k3q = v3, k3v = plant.forward_dynamics(q3, v3, applied);
      const Vec q4 = q + hs * k3q, v4 = dq + hs * k3v;
      const Vec k4q = v4, k4v = plant.forward_dynamics(q4, v4, applied);
      q += hs / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
      dq += hs / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    q_meas_prev = qm;
    first = false;
    if (progress && (k % 1000 == 0 || k + 1 == samples)) progress(k + 1, samples);
  }
  return out;
}

}  // namespace

SimulationResult simulate(const Scenario& scenario,
                          const std::function<void(long, long)>& progress) {
  return with_model(scenario.robot,
                    [&](const auto& nominal) { return run(scenario, nominal, progress); });
}

LoggedSamples logged_samples(const SimulationResult& result, const LogSpec& spec,
                             std::uint64_t seed) {
  LoggedSamples out;
  Rng rng(seed ^ 0x5eedf00dULL);
  for (long k = 0; k < result.t.size(); ++k) {
    const bool drop = spec.drop_probability > 0 && k > 0 && rng.uniform() < spec.drop_probability;
    const double jitter =
        spec.stamp_jitter > 0 && k > 0 ? spec.stamp_jitter * (2 * rng.uniform() - 1) : 0.0;
    if (drop) continue;
    out.rows.push_back(k);
    out.stamps.push_back(result.t(k) + jitter);
  }
  return out;
}

std::vector<std::string> limit_excursions(const Scenario& scenario,
                                          const SimulationResult& result) {
  const SpatialDescription* d = scenario.robot.spatial.get();
  const long n = result.q_true.rows(), m = result.q_true.cols();
  if (d == nullptr || m == 0 || result.dq.cols() != m) return {};
  std::vector<std::string> out;
  for (long i = 0; i < n; ++i) {
    std::string line;
    // "<what> <value> <unit> at t = <t_k> s, <relation> <limit> <unit>"
    auto report = [&](const char* what, double value, long k, const char* relation, double limit,
                      const char* unit) {
      line += std::string(line.empty() ? "" : "; ") + what + " " + format_significant(value, 4) +
              " " + unit + " at t = " + format_significant(result.t(k), 6) + " s, " + relation +
              " " + format_significant(limit, 4) + " " + unit;
    };
    long k = 0;
    if (i < d->velocity_limits.size()) {
      const double worst = result.dq.row(i).cwiseAbs().maxCoeff(&k);
      if (worst > d->velocity_limits(i))
        report("speed", worst, k, "above its limit", d->velocity_limits(i), "rad/s");
    }
    if (i < d->position_min.size() && i < d->position_max.size()) {
      const double qmin = result.q_true.row(i).minCoeff(&k);
      if (qmin < d->position_min(i))
        report("position", qmin, k, "below its range's", d->position_min(i), "rad");
      const double qmax = result.q_true.row(i).maxCoeff(&k);
      if (qmax > d->position_max(i))
        report("position", qmax, k, "above its range's", d->position_max(i), "rad");
    }
    if (!line.empty()) out.push_back("joint " + std::to_string(i + 1) + ": " + line);
  }
  return out;
}

}  // namespace hosmo
