/// @file
/// Excitation design with NLopt (see excitation.hpp).
#include "hosmo/ident/excitation.hpp"

#include <nlopt.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "hosmo/core/error.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/core/number.hpp"
#include "hosmo/core/trajectory.hpp"

namespace hosmo {

namespace {

struct Context {
  const RobotDescription* robot;
  const ExcitationOptions* o;
  int n, H;
  int evaluations = 0;
  std::vector<double> best_feasible;  ///< best point seen that meets every limit (with margin)
  double best_value = INFINITY;
};

/// Free coefficients → (a, b): a_i1 = −Σ_{l≥2} a_il makes q̇(0) = 0 and
/// b_i1 = −Σ_{l≥2} l b_il makes q̈(0) = 0 (and so at every period's end).
TrajectorySpec unpack(const Context& c, const double* x) {
  TrajectorySpec t;
  t.kind = TrajectorySpec::Kind::fourier;
  t.base_frequency = c.o->base_frequency;
  t.q0 = c.o->q0;
  t.a = Eigen::MatrixXd::Zero(c.n, c.H);
  t.b = Eigen::MatrixXd::Zero(c.n, c.H);
  int at = 0;
  for (int i = 0; i < c.n; ++i)
    for (int l = 1; l < c.H; ++l) {
      t.a(i, l) = x[at++];
      t.b(i, l) = x[at++];
      t.a(i, 0) -= t.a(i, l);
      t.b(i, 0) -= (l + 1) * t.b(i, l);
    }
  return t;
}

/// Φ over one period and the worst relative violation of each limit kind per joint.
void assess(const Context& c, const TrajectorySpec& t, ExcitationResult& r, double* violations) {
  const RobotDescription& rb = *c.robot;
  const int S = c.o->samples;
  with_model(rb, [&](const auto& arm) {
    using Arm = std::decay_t<decltype(arm)>;
    constexpr int N = Arm::kJoints;
    // Φ's columns are those of the design's extras, not the robot file's.
    const Arm columns = ModelFactory<Arm>::make(rb, Eigen::VectorXd(), c.o->extras);
    const int p = columns.parameter_count();
    Eigen::MatrixXd A(S * N, p);
    typename Arm::Regressor Phi;
    Eigen::VectorXd q, dq, ddq;
    Eigen::Matrix<double, N, 4> worst = Eigen::Matrix<double, N, 4>::Constant(-1.0);
    const double T = 1.0 / t.base_frequency;
    for (int k = 0; k < S; ++k) {
      evaluate_reference(t, N, T * k / S, q, dq, ddq);
      columns.regressor(q, dq, ddq, Phi);
      A.middleRows(k * N, N) = Phi;
      const auto tau = arm.inverse_dynamics(q, dq, ddq);
      for (int i = 0; i < N; ++i) {
        worst(i, 0) = std::max(worst(i, 0), std::abs(q(i) - t.q0(i)) / c.o->position_range(i) - 1);
        worst(i, 1) = std::max(worst(i, 1), std::abs(dq(i)) / c.o->velocity_limit(i) - 1);
        worst(i, 2) = std::max(worst(i, 2), std::abs(ddq(i)) / c.o->acceleration_limit(i) - 1);
        if (c.o->torque_limits && std::isfinite(rb.torque_limits(i)))
          worst(i, 3) = std::max(worst(i, 3), std::abs(tau(i)) / (0.9 * rb.torque_limits(i)) - 1);
      }
    }
    const Eigen::VectorXd norms = A.colwise().norm().transpose().cwiseMax(1e-300);
    const Eigen::MatrixXd As = A * norms.cwiseInverse().asDiagonal();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(As);
    const Eigen::VectorXd sv = svd.singularValues();
    r.condition_number = sv(sv.size() - 1) > 0 ? sv(0) / sv(sv.size() - 1) : 1e300;
    r.log_det = 2.0 * sv.array().max(1e-300).log().sum();
    Eigen::Index wi = 0, wj = 0;
    r.max_violation = worst.maxCoeff(&wi, &wj);
    r.range_used = worst.col(0).array() + 1.0;
    r.worst_joint = static_cast<int>(wi);
    r.worst_limit = static_cast<int>(wj);
    if (violations)
      for (int i = 0; i < N; ++i)
        for (int j = 0; j < 4; ++j) violations[4 * i + j] = worst(i, j);
  });
}

/// The largest of |q − q0|/range, |q̇|/limit and |q̈|/limit over the grid
/// of one period: each is linear in the coefficients.
double kinematic_ratio(const Context& c, const TrajectorySpec& t) {
  const int S = c.o->samples;
  const double T = 1.0 / t.base_frequency;
  Eigen::VectorXd q, dq, ddq;
  double worst = 0;
  for (int k = 0; k < S; ++k) {
    evaluate_reference(t, c.n, T * k / S, q, dq, ddq);
    for (int i = 0; i < c.n; ++i)
      worst = std::max({worst, std::abs(q(i) - t.q0(i)) / c.o->position_range(i),
                        std::abs(dq(i)) / c.o->velocity_limit(i),
                        std::abs(ddq(i)) / c.o->acceleration_limit(i)});
  }
  return worst;
}

/// Aim half a percent inside every limit, so that the grid between samples
/// does not push the result over.
constexpr double kMargin = 0.005;

/// x scaled down (never up) until its motion is within the kinematic limits.
std::vector<double> scaled_into_limits(const Context& c, const std::vector<double>& x) {
  const double rho = kinematic_ratio(c, unpack(c, x.data()));
  const double scale = rho > 1.0 - kMargin ? (1.0 - kMargin) / rho : 1.0;
  std::vector<double> y(x);
  for (double& v : y) v *= scale;
  return y;
}

/// The search's objective: the candidate is first scaled into the
/// position, velocity and acceleration limits (they scale with it), so that
/// every point the optimiser proposes is a motion within them and it
/// searches over the motion's shape; the torque limit, which does not
/// scale so, is a penalty.  The best scaled point that meets every limit is
/// kept.
double objective(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  (void)grad;  // derivative-free algorithms only
  auto* c = static_cast<Context*>(data);
  ++c->evaluations;
  const std::vector<double> y = scaled_into_limits(*c, x);
  ExcitationResult r;
  std::vector<double> violations(static_cast<std::size_t>(4 * c->n));
  assess(*c, unpack(*c, y.data()), r, violations.data());
  const double v = c->o->criterion == ExcitationOptions::Criterion::condition
                       ? std::log(r.condition_number)
                       : -r.log_det;
  double torque = -1.0;
  for (int i = 0; i < c->n; ++i)
    torque = std::max(torque, violations[static_cast<std::size_t>(4 * i + 3)]);
  if (r.max_violation <= -0.8 * kMargin && v < c->best_value)
    c->best_value = v, c->best_feasible = y;
  return v + 100.0 * std::max(0.0, torque + kMargin);
}

/// Defaults: q0 = 0, range 1 rad, 1.5 rad/s, 5 rad/s².  A robot file with
/// joint limits (spatial arms) moves them inside: q0 = the middle of each
/// joint's range, at most 90 % of its half-width, 80 % of its velocity
/// limit; and a motion the user asks for beyond a joint's limits is an error.
ExcitationOptions with_defaults(const RobotDescription& robot, ExcitationOptions o) {
  const long n = robot.joints;
  const SpatialDescription* s = robot.spatial.get();
  const bool limited = s && s->position_min.size() == n;
  const bool user_q0 = o.q0.size() == n, user_range = o.position_range.size() == n;
  if (!user_q0) {
    o.q0 = Eigen::VectorXd::Zero(n);
    if (limited)
      for (long i = 0; i < n; ++i)
        if (std::isfinite(s->position_min(i)) && std::isfinite(s->position_max(i)))
          o.q0(i) = 0.5 * (s->position_min(i) + s->position_max(i));
  }
  const auto limits = [&](long i) {
    return "its limits [" + format_number(s->position_min(i)) + ", " +
           format_number(s->position_max(i)) + "] rad (" + robot.source + ")";
  };
  // A centre on or outside a limit leaves no room to move (the default
  // range below would come out negative, and the interval reversed).
  if (limited)
    for (long i = 0; i < n; ++i)
      if (!(o.q0(i) > s->position_min(i) && o.q0(i) < s->position_max(i)))
        throw InputError("excite: --q0 of joint " + std::to_string(i + 1) + ", " +
                         format_number(o.q0(i)) + " rad, is not inside " + limits(i) +
                         ": give a centre between them");
  if (!user_range) {
    o.position_range = Eigen::VectorXd::Constant(n, 1.0);
    if (limited)
      for (long i = 0; i < n; ++i) {
        const double room = std::min(s->position_max(i) - o.q0(i), o.q0(i) - s->position_min(i));
        if (std::isfinite(room)) o.position_range(i) = std::min(1.0, 0.9 * room);
      }
  }
  if (o.velocity_limit.size() != n) {
    o.velocity_limit = Eigen::VectorXd::Constant(n, 1.5);
    if (s && s->velocity_limits.size() == n)
      for (long i = 0; i < n; ++i)
        if (std::isfinite(s->velocity_limits(i)))
          o.velocity_limit(i) = std::min(1.5, 0.8 * s->velocity_limits(i));
  }
  if (o.acceleration_limit.size() != n) o.acceleration_limit = Eigen::VectorXd::Constant(n, 5.0);
  // Within [1e-4 Hz, the Nyquist frequency / harmonics]: a period of at most
  // 10⁴ s (far slower, the positions a/(l·ω) overflow), and a top harmonic
  // the robot's sample rate can carry.
  const double nyquist = 0.5 / robot.sample_time;
  if (!(o.base_frequency >= 1e-4) || !(o.base_frequency * o.harmonics <= nyquist))
    throw InputError("excite: --base-frequency " + format_number(o.base_frequency) +
                     " Hz must be at least 1e-4 Hz (a period of at most 10^4 s) and its " +
                     std::to_string(o.harmonics) + " harmonics at most the Nyquist frequency " +
                     format_number(nyquist) + " Hz of the robot's sample_time " +
                     format_number(robot.sample_time) + " s (" + robot.source + ")");
  if (limited)
    for (long i = 0; i < n; ++i) {
      const double lo = o.q0(i) - o.position_range(i), hi = o.q0(i) + o.position_range(i);
      if (!(o.position_range(i) > 0) || lo < s->position_min(i) || hi > s->position_max(i))
        throw InputError("excite: joint " + std::to_string(i + 1) + " would move over [" +
                         format_number(lo) + ", " + format_number(hi) + "] rad, outside " +
                         limits(i) + ": change --q0 or --range");
      if (s->velocity_limits.size() == n && o.velocity_limit(i) > s->velocity_limits(i))
        throw InputError("excite: --velocity-limit of joint " + std::to_string(i + 1) +
                         " is above the robot's " + std::to_string(s->velocity_limits(i)) +
                         " rad/s (" + robot.source + ")");
    }
  return o;
}

}  // namespace

ExcitationResult evaluate_excitation(const RobotDescription& robot, const TrajectorySpec& traj,
                                     const ExcitationOptions& options) {
  const ExcitationOptions o = with_defaults(robot, options);
  Context c{&robot, &o, robot.joints, static_cast<int>(traj.a.cols()), 0, {}, INFINITY};
  ExcitationResult r;
  r.trajectory = traj;
  assess(c, traj, r, nullptr);
  return r;
}

ExcitationResult design_excitation(const RobotDescription& robot,
                                   const ExcitationOptions& options) {
  const ExcitationOptions o = with_defaults(robot, options);
  if (o.harmonics < 2) throw std::invalid_argument("excitation needs at least 2 harmonics");
  Context c{&robot, &o, robot.joints, o.harmonics, 0, {}, INFINITY};
  const unsigned dim = static_cast<unsigned>(2 * c.n * (c.H - 1));
  std::vector<double> lb(dim), ub(dim), x(dim);
  for (int i = 0, at = 0; i < c.n; ++i)
    for (int l = 1; l < c.H; ++l)
      for (int ab = 0; ab < 2; ++ab, ++at) {
        // |a_il| and |b_il| bounded by the velocity limit over the harmonic count.
        ub[static_cast<std::size_t>(at)] = o.velocity_limit(i) / (l + 1);
        lb[static_cast<std::size_t>(at)] = -ub[static_cast<std::size_t>(at)];
      }
  nlopt::srand(o.seed);
  // A small start: every harmonic at a tenth of its bound, alternating signs.
  for (unsigned j = 0; j < dim; ++j) x[j] = 0.1 * ub[j] * ((j % 3 == 0) ? 1.0 : -1.0);
  // A third of the evaluations for a global search (controlled random
  // search, seeded), the rest for Subplex from the best motion it found
  // (docs/identification.md, "Excitation design").
  auto phase = [&](nlopt::algorithm a, int evals) {
    if (evals <= 0) return;
    nlopt::opt opt(a, dim);
    opt.set_lower_bounds(lb);
    opt.set_upper_bounds(ub);
    opt.set_min_objective(objective, &c);
    opt.set_maxeval(evals);
    opt.set_xtol_rel(1e-6);
    double best = 0;
    try {
      opt.optimize(x, best);
    } catch (const nlopt::roundoff_limited&) {
    }
    if (!c.best_feasible.empty()) x = c.best_feasible;
  };
  phase(nlopt::GN_CRS2_LM, std::max(1, o.max_evaluations / 3));
  phase(nlopt::LN_SBPLX, o.max_evaluations - c.evaluations);
  // The best point seen that meets every limit, if there is one; else the
  // last, within the kinematic limits, which the caller reports as over
  // the torque limit.
  x = c.best_feasible.empty() ? scaled_into_limits(c, x) : c.best_feasible;
  ExcitationResult r;
  r.trajectory = unpack(c, x.data());
  assess(c, r.trajectory, r, nullptr);
  r.evaluations = c.evaluations;
  return r;
}

}  // namespace hosmo
