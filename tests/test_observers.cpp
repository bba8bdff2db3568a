/// @file
/// Runtime observers: filters of eqs. (16) and (18), the Super-Twisting UIO
/// (finite-time convergence, equivalent injection, explicit vs implicit),
/// fault estimation and alarms on the paper's §VII scenario, and an
/// allocation-free step.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdlib>
#include <limits>

#include "eigen_matchers.hpp"
#include "hosmo/core/diagnoser.hpp"
#include "hosmo/core/dispatch.hpp"
#include "hosmo/core/filters.hpp"
#include "hosmo/core/linalg.hpp"
#include "hosmo/core/model_interface.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/core/residual.hpp"
#include "hosmo/core/super_twisting.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"

namespace {

using namespace hosmo;
using Vec3 = Eigen::Vector3d;

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

template <int N>
void check_cholesky_solve() {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  std::srand(7 + N);
  for (int trial = 0; trial < 200; ++trial) {
    const Mat R = Mat::Random();
    // SPD with condition numbers up to about 10⁴, like inertia matrices.
    const Mat A = R * R.transpose() + Mat::Identity() * std::pow(10.0, -2.0 + 0.02 * trial);
    const Vec b = Vec::Random();
    const Vec x = hosmo::cholesky_solve<N>(A, b), ref = A.llt().solve(b);
    ASSERT_LE((x - ref).norm(), 1e-10 * std::max(1.0, ref.norm())) << "N = " << N;
    ASSERT_LE((A * x - b).norm(), 1e-9 * (A.norm() * x.norm() + b.norm()));
  }
  Mat bad = Mat::Identity();
  bad(0, 0) = -1.0;  // not positive definite: non-finite, not garbage
  EXPECT_FALSE(hosmo::cholesky_solve<N>(bad, Vec::Ones()).allFinite());
}

TEST(CholeskySolve, MatchesEigenLltForSpdMatricesAndFlagsTheRest) {
  check_cholesky_solve<2>();
  check_cholesky_solve<3>();
  check_cholesky_solve<4>();
  check_cholesky_solve<6>();
}

// all_finite (the observers' input and divergence checks) against Eigen's
// allFinite and std::isfinite, with every kind of special value in every
// position: ±∞, NaN, the largest and smallest doubles, subnormals, −0.
TEST(AllFinite, AgreesWithEigenOnEverySpecialValueInEveryPosition) {
  using V7 = Eigen::Matrix<double, 7, 1>;
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> special = {inf,
                                       -inf,
                                       std::numeric_limits<double>::quiet_NaN(),
                                       -std::numeric_limits<double>::quiet_NaN(),
                                       std::numeric_limits<double>::max(),
                                       -std::numeric_limits<double>::max(),
                                       std::numeric_limits<double>::denorm_min(),
                                       -0.0,
                                       1e308,
                                       -1e-320};
  for (int pos = 0; pos < 7; ++pos)
    for (const double x : special)
      for (const double base : {0.0, 1.0, 1e300, -1e300}) {
        V7 v = V7::Constant(base);
        v(pos) = x;
        const bool expect = std::isfinite(x);
        ASSERT_EQ(hosmo::all_finite(v), expect) << "x = " << x << " at " << pos;
        ASSERT_EQ(hosmo::all_finite(v), v.allFinite());
      }
  EXPECT_TRUE(hosmo::all_finite(V7::Constant(std::numeric_limits<double>::max())));  // no overflow
  EXPECT_TRUE(hosmo::all_finite(Eigen::Matrix<double, 3, 3>::Random()));
}

TEST(FirstOrderLowPass, UnitDcGainAndTimeConstant) {
  const double h = 1e-3, p = 0.05;
  FirstOrderLowPass<3> f(Vec3(p, p, 0.0), h);
  Vec3 y;
  for (int k = 0; k < 50; ++k) y = f.step(Vec3::Ones());  // t = p
  EXPECT_NEAR(y(0), 1.0 - std::exp(-1.0), 1e-12);         // exact ZOH discretisation
  EXPECT_EQ(y(2), 1.0);                                   // p = 0 passes through
  for (int k = 0; k < 2000; ++k) y = f.step(Vec3::Ones());
  EXPECT_NEAR(y(0), 1.0, 1e-12);
}

// Eq. (16) with two stages in cascade, each z̄ ← c z̄ + (1 − c) u
// (c = e^(−h/p)), on a unit step from rest: the second stage's output after
// k samples is 1 − c^k − k(1 − c)c^k (the discrete counterpart of
// 1 − e^(−t/p)(1 + t/p)); one stage gives 1 − c^k. Seen through the fault
// estimator with B = I and eq. (18) off.
TEST(FaultEstimator, TwoStageFilterIsTheClosedFormCascade) {
  const double h = 1e-3, p = 0.01, c = std::exp(-h / p);
  for (int stages : {1, 2}) {
    ResidualSettings<3> rs;
    rs.p = Vec3(p, p, 0.0);
    rs.stages = stages;
    rs.a.setZero();
    rs.threshold = Vec3::Constant(10.0);
    FaultEstimator<3> fe(rs, h);
    fe.reset();
    for (int k = 1; k <= 300; ++k) {
      fe.step(Eigen::Matrix3d::Identity(), Vec3::Ones());
      const double ck = std::pow(c, k);
      const double expect = stages == 1 ? 1.0 - ck : 1.0 - ck - k * (1.0 - c) * ck;
      ASSERT_NEAR(fe.fault_estimate()(0), expect, 1e-13) << "stages " << stages << ", k " << k;
      ASSERT_EQ(fe.fault_estimate()(2), 1.0);  // p = 0 passes through, in both stages
    }
  }
}

TEST(FifthOrderLowPass, UnitDcGainStableAndMonotoneStep) {
  for (double a : {0.0, 0.05, 0.15, 0.19}) {
    FifthOrderLowPass<3> f(Vec3::Constant(a));
    double prev = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const double y = f.step(Vec3::Ones())(0);
      EXPECT_GE(y, prev - 1e-15) << "a = " << a
                                 << ", k = " << k;  // positive coefficients: monotone
      EXPECT_LE(y, 1.0 + 1e-12);
      prev = y;
    }
    EXPECT_NEAR(prev, 1.0, 1e-9) << "a = " << a;
  }
  // Settling slows as a → 0.2 (the dominant pole → 1): 1 − 5a is the input gain.
  FifthOrderLowPass<3> f(Vec3::Constant(0.15));
  EXPECT_NEAR(f.step(Vec3::Ones())(0), 0.25, 1e-15);
}

/// Levant's rule λ = 1.5 √L, α = 1.1 L for a bound L on the unknown acceleration.
SuperTwistingObserver<3> observer_for(const RobotDescription& robot, const Vec3& L,
                                      Discretization d) {
  const PlanarArm<double, 3> model(robot.geometry<3>(), robot.arm_parameters<3>());
  return SuperTwistingObserver<3>(model, 1.5 * L.cwiseSqrt(), 1.1 * L, robot.sample_time, d);
}

struct Trace {
  Eigen::MatrixXd est, e1, dq_err, z2;
  Eigen::Matrix<bool, 3, Eigen::Dynamic> alarm;
};

Trace run(SuperTwistingObserver<3> obs, const SimulationResult& r, const ResidualSettings<3>& rs,
          const Vec3& dq0_offset = Vec3::Zero()) {
  FaultEstimator<3> fe(rs, r.sample_time);
  obs.reset(r.q.col(0), Vec3(r.dq.col(0)) + dq0_offset);
  fe.reset();
  const long m = r.t.size();
  Trace t{Eigen::MatrixXd(3, m), Eigen::MatrixXd(3, m), Eigen::MatrixXd(3, m),
          Eigen::MatrixXd(3, m), Eigen::Matrix<bool, 3, Eigen::Dynamic>(3, m)};
  for (long k = 0; k < m; ++k) {
    const Vec3 q = r.q.col(k), tau = r.tau.col(k);
    EXPECT_EQ(obs.step(q, tau), ObserverStatus::ok) << "k = " << k;
    fe.step(obs.inertia(), obs.injection());
    t.est.col(k) = fe.fault_estimate();
    t.e1.col(k) = obs.position_error();
    t.dq_err.col(k) = Vec3(r.dq.col(k)) - obs.velocity_estimate();
    t.z2.col(k) = obs.injection();
    t.alarm.col(k) = fe.alarms();
  }
  return t;
}

Scenario quiet_paper_exp() {
  Scenario sc = load_scenario(config("configs/scenarios/paper_exp.yaml"));
  sc.sensors.torque_noise_variance = 0.0;
  sc.plant = PlantSpec{};  // exact model: only the fault is unknown
  sc.plant.coulomb = Vec3::Zero();
  sc.plant.initial_offset = Vec3::Zero();
  sc.log.velocities = true;
  return sc;
}

TEST(SuperTwistingObserver, ConvergesInFiniteTimeFromAVelocityError) {
  Scenario sc = quiet_paper_exp();
  sc.duration = 2.0;
  sc.faults.clear();
  const SimulationResult r = simulate(sc);
  for (Discretization d : {Discretization::explicit_euler, Discretization::implicit}) {
    const Trace t = run(observer_for(sc.robot, Vec3(5, 10, 60), d), r, {}, Vec3(0.3, -0.3, 0.5));
    // Within 0.5 s the velocity error collapses to the discretisation floor:
    // explicit Euler chatters by about α·h, the implicit step by far less.
    double late = 0;
    for (long k = 500; k < r.t.size(); ++k)
      late = std::max(late, t.dq_err.col(k).cwiseAbs().maxCoeff());
    EXPECT_LT(late, d == Discretization::implicit ? 0.01 : 2 * 1.1 * 60 * 1e-3)
        << (d == Discretization::implicit ? "implicit" : "explicit");
    EXPECT_GT(t.dq_err.col(0).cwiseAbs().maxCoeff(), 0.29);
  }
}

TEST(SuperTwistingObserver, EquivalentInjectionRecoversAbruptFaults) {
  const Scenario sc = quiet_paper_exp();
  const SimulationResult r = simulate(sc);
  ResidualSettings<3> rs;
  rs.p = Vec3::Constant(0.02);  // eq. (16): the injection is a second difference of quantised q
  rs.threshold = Vec3(5, 2, 1);
  const Trace t = run(observer_for(sc.robot, Vec3(5, 10, 60), Discretization::implicit), r, rs);
  // In each fault window after 0.2 s of settling the estimate tracks the fault.
  for (const auto& f : sc.faults) {
    double se = 0, n = 0;
    for (long k = 0; k < r.t.size(); ++k)
      if (r.t(k) >= f.start + 0.2 && r.t(k) < f.end) {
        se += std::pow(t.est(f.joint, k) - r.fault(f.joint, k), 2);
        n += 1;
      }
    const double nrmse = std::sqrt(se / n) / std::abs(f.magnitude);
    EXPECT_LT(nrmse, 0.05) << "joint " << f.joint + 1;
    // Detected on its own joint within 40 ms.
    long first = -1;
    for (long k = 0; k < r.t.size(); ++k)
      if (r.t(k) >= f.start && t.alarm(f.joint, k)) {
        first = k;
        break;
      }
    ASSERT_GE(first, 0) << "joint " << f.joint + 1 << " never alarmed";
    EXPECT_LT(r.t(first) - f.start, 0.040) << "joint " << f.joint + 1;
  }
}

TEST(SuperTwistingObserver, ImplicitDiscretisationRemovesChattering) {
  Scenario sc = quiet_paper_exp();
  sc.duration = 2.0;
  sc.faults.clear();
  sc.sensors.quantize_position = false;  // discretisation alone, no sensor noise
  const SimulationResult r = simulate(sc);
  auto spread = [&](Discretization d) {
    const Trace t = run(observer_for(sc.robot, Vec3(5, 10, 60), d), r, {});
    return (t.z2.rightCols(1000).array().colwise() - t.z2.rightCols(1000).rowwise().mean().array())
        .abs()
        .maxCoeff();
  };
  const double expl = spread(Discretization::explicit_euler),
               impl = spread(Discretization::implicit);
  EXPECT_GT(expl, 1.0);          // the explicit sign term toggles at ±α
  EXPECT_LT(impl, 0.05 * expl);  // the implicit one sits at the equivalent control
}

TEST(SuperTwistingObserver, StepIsAllocationFreeAndRejectsNonFiniteInput) {
  const RobotDescription robot = load_scenario(config("configs/scenarios/paper_exp.yaml")).robot;
  for (Discretization d : {Discretization::explicit_euler, Discretization::implicit}) {
    SuperTwistingObserver<3> obs = observer_for(robot, Vec3(5, 10, 60), d);
    FaultEstimator<3> fe(ResidualSettings<3>{}, 1e-3);
    obs.reset(Vec3(0.1, 0.2, 0.3));
    const Vec3 q(0.1, 0.2, 0.3), tau(600, 50, 3);
    Eigen::internal::set_is_malloc_allowed(false);
    for (int k = 0; k < 1000; ++k) {
      const auto st = obs.step(q, tau);
      fe.step(obs.inertia(), obs.injection());
      ASSERT_NE(st, ObserverStatus::non_finite_input);
    }
    Eigen::internal::set_is_malloc_allowed(true);
    const Vec3 before = obs.position_estimate();
    EXPECT_EQ(obs.step(Vec3(0.1, NAN, 0.3), tau), ObserverStatus::non_finite_input);
    EXPECT_MAT_NEAR(obs.position_estimate(), before, 0.0);  // state untouched
  }
  static_assert(noexcept(std::declval<SuperTwistingObserver<3>&>().step(
      std::declval<const Vec3&>(), std::declval<const Vec3&>())));
  static_assert(noexcept(std::declval<FaultEstimator<3>&>().step(
      std::declval<const Eigen::Matrix3d&>(), std::declval<const Vec3&>())));
}

/// The §VII robot with rule-sized gains for every observer kind (kind set by the caller).
ObserverConfig paper_exp_config() {
  ObserverConfig c;
  c.robot = load_scenario(config("configs/scenarios/paper_exp.yaml")).robot;
  const Vec3 L(5, 17, 80);
  c.lambda = 1.5 * L.cwiseSqrt();
  c.alpha = 1.1 * L;
  c.gain = 100 * L;
  c.alpha_star = Vec3::Constant(0.6);
  c.beta = Vec3::Constant(30);
  c.differentiator_bound = 5 * L;
  c.momentum_gain = Vec3::Constant(50);
  c.p = Vec3::Constant(0.02);
  c.a = Vec3::Constant(0.15);
  c.threshold = Vec3(16, 6, 1.8);
  return c;
}

/// `c` with decision `kind` at plain values (a covariance of 1e-4 I).
ObserverConfig with_decision(ObserverConfig c, DecisionKind kind) {
  const long n = c.robot.joints, P = c.robot.parameters.size();
  DecisionConfig& d = c.decision;
  d.kind = kind;
  d.t0 = Eigen::VectorXd::Ones(n);
  d.c = Eigen::VectorXd::Constant(n, 2.0);
  d.noise_variance = Eigen::VectorXd::Constant(n, 0.1);
  d.covariance = 1e-4 * Eigen::MatrixXd::Identity(P, P);
  d.kv = Eigen::VectorXd::Constant(n, 0.5);
  d.ka = Eigen::VectorXd::Constant(n, 0.02);
  d.drift = Eigen::VectorXd::Constant(n, 0.5);
  d.limit = Eigen::VectorXd::Constant(n, 3.0);
  return c;
}

TEST(Diagnoser, EveryObserverStepsWithoutAllocating) {
  for (DecisionKind dk :
       {DecisionKind::threshold, DecisionKind::adaptive, DecisionKind::motion, DecisionKind::cusum})
    for (ObserverKind k :
         {ObserverKind::super_twisting, ObserverKind::sub_optimal, ObserverKind::momentum}) {
      ObserverConfig c = with_decision(paper_exp_config(), dk);
      c.kind = k;
      std::string err;
      ASSERT_TRUE(c.is_valid(&err)) << err;
      Diagnoser<3> dg(c);
      const Vec3 q(0.1, 0.2, 0.3), tau(600, 50, 3);
      dg.reset(q);
      Eigen::internal::set_is_malloc_allowed(false);
      for (int i = 0; i < 1000; ++i) (void)dg.step(q, tau);
      Eigen::internal::set_is_malloc_allowed(true);
      EXPECT_TRUE(dg.fault_estimate().allFinite());
      EXPECT_TRUE(dg.threshold().allFinite() && (dg.threshold().array() > 0).all())
          << decision_kind_name(dk);
    }
  static_assert(noexcept(std::declval<Diagnoser<3>&>().step(std::declval<const Vec3&>(),
                                                            std::declval<const Vec3&>())));
}

/// A second model of the interface, written apart from PlanarArm: B, n and
/// the dynamics of the same arm computed through its Christoffel form
/// (coriolis_matrix) and its separate gravity and friction terms, not the
/// fused fast paths.  The observers take it without any change.
struct ChristoffelArm {
  using Base = PlanarArm<double, 3>;
  using scalar_type = double;
  using Vec = Base::Vec;
  using Mat = Base::Mat;
  using Regressor = Base::Regressor;
  static constexpr int kJoints = 3;
  Base arm;
  Mat inertia(const Vec& q) const noexcept { return arm.inertia(q); }
  Vec bias(const Vec& q, const Vec& dq) const noexcept {
    return arm.coriolis_matrix(q, dq) * dq + arm.gravity(q) + arm.friction(dq);
  }
  Vec inverse_dynamics(const Vec& q, const Vec& dq, const Vec& ddq) const noexcept {
    return inertia(q) * ddq + bias(q, dq);
  }
  Vec forward_dynamics(const Vec& q, const Vec& dq, const Vec& tau) const noexcept {
    return inertia(q).llt().solve(tau - bias(q, dq));
  }
  void regressor(const Vec& q, const Vec& dq, const Vec& ddq, Regressor& phi) const noexcept {
    arm.regressor(q, dq, ddq, phi);
  }
  int parameter_count() const noexcept { return arm.parameter_count(); }
  std::vector<std::string> parameter_names() const { return arm.parameter_names(); }
  void inertia_and_bias(const Vec& q, const Vec& dq, Mat& B, Vec& n) const noexcept {
    B = inertia(q);
    n = bias(q, dq);
  }
  void inertia_bias_and_rate(const Vec& q, const Vec& dq, Mat& B, Vec& n,
                             Mat& Bdot) const noexcept {
    inertia_and_bias(q, dq, B, n);
    Bdot = arm.inertia_rate(q, dq);
  }
};
static_assert(RuntimeModel<ChristoffelArm>);
static_assert(!ArmModel<Eigen::Vector3d>);

// with_model is the one run-time → compile-time step: it builds the model
// with the θ and extras it is given (a regressor-only model from an empty θ)
// and refuses a θ that does not fit the extras.
TEST(ModelInterface, WithModelBuildsTheRobotsModelAndRefusesAMismatchedTheta) {
  const RobotDescription robot = paper_exp_config().robot;
  const Eigen::VectorXd q = Eigen::Vector3d(0.1, -0.7, 1.2), dq = Eigen::Vector3d(0.3, -0.2, 0.5),
                        ddq = Eigen::Vector3d(-1.0, 2.0, 0.4);
  const Eigen::VectorXd tau = with_model(robot, [&](const auto& arm) -> Eigen::VectorXd {
    using Vec = typename std::decay_t<decltype(arm)>::Vec;
    EXPECT_EQ(std::decay_t<decltype(arm)>::kJoints, 3);
    return arm.inverse_dynamics(Vec(q), Vec(dq), Vec(ddq));
  });
  RegressorExtras coulomb;
  coulomb.coulomb = true;
  const Eigen::VectorXd phi_theta =
      with_model(robot, Eigen::VectorXd(), coulomb, [&](const auto& arm) -> Eigen::VectorXd {
        using Arm = std::decay_t<decltype(arm)>;
        EXPECT_EQ(arm.parameter_count(), 12);
        typename Arm::Regressor Phi;
        arm.regressor(typename Arm::Vec(q), typename Arm::Vec(dq), typename Arm::Vec(ddq), Phi);
        Eigen::VectorXd theta = Eigen::VectorXd::Zero(12);
        theta.head(9) = robot.parameters;  // no Coulomb friction: the same torque
        return Phi * theta;
      });
  EXPECT_LT((phi_theta - tau).norm(), 1e-9 * tau.norm());
  EXPECT_THROW(
      with_model(robot, Eigen::VectorXd::Ones(10), robot.extras, [](const auto&) { return 0; }),
      std::invalid_argument);
  RobotDescription eight = robot;
  eight.joints = 8;
  EXPECT_THROW(with_model(eight, [](const auto&) { return 0; }), std::invalid_argument);
}

TEST(ModelInterface, ASecondModelRunsInTheUnchangedObservers) {
  ObserverConfig c = paper_exp_config();
  const RobotDescription& robot = c.robot;
  const PlanarArm<double, 3> planar = ModelFactory<PlanarArm<double, 3>>::make(robot);
  EXPECT_EQ(planar.parameter_count(), 9);
  EXPECT_EQ(planar.parameter_names(), parameter_names(3, robot.extras));
  const ChristoffelArm other{planar};
  for (ObserverKind k :
       {ObserverKind::super_twisting, ObserverKind::sub_optimal, ObserverKind::momentum}) {
    c.kind = k;
    Diagnoser<3> a(c);
    DiagnoserFor<ChristoffelArm> b(c, other);
    Vec3 q(0.3, -0.6, 0.5);
    a.reset(q);
    b.reset(q);
    for (int i = 0; i < 3000; ++i) {
      const double t = 1e-3 * i;
      q = Vec3(0.3 + 0.2 * std::sin(t), -0.6 + 0.1 * std::cos(2 * t), 0.5 + 0.3 * std::sin(3 * t));
      const Vec3 tau(600 + 50 * std::sin(t) - (t > 1.5 ? 40 : 0), 50, 3);
      (void)a.step(q, tau);
      (void)b.step(q, tau);
      // Two derivations of the same dynamics: equal to round-off.
      ASSERT_LT((a.fault_estimate() - b.fault_estimate()).cwiseAbs().maxCoeff(),
                1e-6 * (1 + a.fault_estimate().cwiseAbs().maxCoeff()))
          << observer_kind_name(k) << " at t = " << t;
      ASSERT_EQ(a.alarms(), b.alarms()) << observer_kind_name(k) << " at t = " << t;
    }
    EXPECT_GT(a.fault_estimate().cwiseAbs().maxCoeff(), 1.0);  // the fault was seen
  }
}

TEST(FaultEstimator, DebounceAndHold) {
  ResidualSettings<3> rs;
  rs.a.setZero();
  rs.threshold = Vec3::Ones();
  rs.debounce = 3;
  rs.hold = 2;
  FaultEstimator<3> fe(rs, 1e-3);
  fe.reset();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const std::vector<double> in = {2, 2, 2, 2, 0, 0, 0, 0};
  const std::vector<bool> expect = {false, false, true, true, true, true, false, false};
  for (std::size_t k = 0; k < in.size(); ++k) {
    fe.step(I, Vec3(in[k], 0, 0));
    EXPECT_EQ(fe.alarms()(0), expect[k]) << k;
    EXPECT_FALSE(fe.alarms()(1));
  }
}

// Page's two-sided CUSUM written out by hand: T = 2 (u = Δτ̂/2), ν = 0.5,
// h = 1, no bias estimate: g⁺ ← min(2, max(0, g⁺ + u − 0.5)),
// g⁻ ← min(2, max(0, g⁻ − u − 0.5)), alarm while max(g⁺, g⁻) > 1.
TEST(FaultEstimator, CusumAlarmsAreTheHandWrittenRecursion) {
  ResidualSettings<3> rs;
  rs.a.setZero();
  rs.threshold = Vec3::Constant(2.0);
  rs.cusum = true;
  rs.drift = Vec3::Constant(0.5);
  rs.limit = Vec3::Constant(1.0);
  FaultEstimator<3> fe(rs, 1e-3);
  fe.reset();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  //   Δτ̂:  0.4  1.8  1.8  1.8  0.2  −4   −4     0    0    0    0
  //     u:  0.2  0.9  0.9  0.9  0.1  −2   −2     0    0    0    0
  //    g⁺:  0    0.4  0.8  1.2  0.8  0    0      0    0    0    0
  //    g⁻:  0    0    0    0    0    1.5  2(cap) 1.5  1.0  0.5  0
  const std::vector<double> in = {0.4, 1.8, 1.8, 1.8, 0.2, -4.0, -4.0, 0, 0, 0, 0};
  const std::vector<bool> expect = {false, false, false, true,  false, true,
                                    true,  true,  false, false, false};
  for (std::size_t k = 0; k < in.size(); ++k) {
    fe.step(I, Vec3(in[k], 0, 0));
    EXPECT_EQ(fe.alarms()(0), expect[k]) << "sample " << k;
    EXPECT_FALSE(fe.alarms()(1));
  }
  // An alternating residual does not accumulate (the one-sided CUSUM on
  // |Δτ̂| would alarm on it).
  FaultEstimator<3> alt(rs, 1e-3);
  alt.reset();
  for (int k = 0; k < 50; ++k) {
    alt.step(I, Vec3(k % 2 ? 1.8 : -1.8, 0, 0));
    EXPECT_FALSE(alt.alarms()(0)) << "sample " << k;
  }
  // With debounce 2 the alarm needs two samples over in a row.
  rs.debounce = 2;
  FaultEstimator<3> fd(rs, 1e-3);
  fd.reset();
  const std::vector<bool> debounced = {false, false, false, false, false, false,
                                       true,  true,  false, false, false};
  for (std::size_t k = 0; k < in.size(); ++k) {
    fd.step(I, Vec3(in[k], 0, 0));
    EXPECT_EQ(fd.alarms()(0), debounced[k]) << "sample " << k;
  }
}

// The bias estimate b ← b + κ(u − b): a constant residual of 0.6 T (model
// error) is learnt and never alarms; without the estimate it alarms once
// Σ(0.6 − 0.5) passes h = 1, at the 11th sample.  Written out: κ = 0.1,
// r_k = 0.6 · 0.9^k, g⁺ = max(0, g⁺ + r_k − 0.5): 0.1, 0.14, 0.126, …, then 0.
TEST(FaultEstimator, CusumBiasEstimateLearnsAConstantModelError) {
  ResidualSettings<3> rs;
  rs.a.setZero();
  rs.threshold = Vec3::Ones();
  rs.cusum = true;
  rs.drift = Vec3::Constant(0.5);
  rs.limit = Vec3::Ones();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  FaultEstimator<3> plain(rs, 1e-3);
  plain.reset();
  int first = -1;
  for (int k = 0; k < 200 && first < 0; ++k) {
    plain.step(I, Vec3(0.6, 0, 0));
    if (plain.alarms()(0)) first = k;
  }
  EXPECT_EQ(first, 10);
  rs.bias_gain = 0.1;
  FaultEstimator<3> tracked(rs, 1e-3);
  tracked.reset();
  double g = 0, b = 0;
  for (int k = 0; k < 200; ++k) {
    tracked.step(I, Vec3(0.6, 0, 0));
    g = std::min(2.0, std::max(0.0, g + (0.6 - b) - 0.5));
    b += 0.1 * (0.6 - b);
    EXPECT_FALSE(tracked.alarms()(0)) << "sample " << k;
    EXPECT_LT(g, 0.15);
  }
  // A step on top of the learnt bias is found.
  int found = -1;
  for (int k = 0; k < 50 && found < 0; ++k) {
    tracked.step(I, Vec3(1.6, 0, 0));
    if (tracked.alarms()(0)) found = k;
  }
  // g⁺ = 0.5, 0.9, 1.21: over h on the third sample (b learns 0.1 of the
  // step on each sample before the statistic is over, then freezes).
  EXPECT_EQ(found, 2);
}

}  // namespace

#include "hosmo/core/momentum.hpp"
#include "hosmo/core/sub_optimal.hpp"

namespace {

TEST(MomentumObserver, FirstOrderResponseToAStepFault) {
  Scenario sc = quiet_paper_exp();
  sc.sensors.quantize_position = false;
  const SimulationResult r = simulate(sc);
  const PlanarArm<double, 3> model(sc.robot.geometry<3>(), sc.robot.arm_parameters<3>());
  const double K = 50.0;
  MomentumObserver<3> mo(model, Vec3::Constant(K), r.sample_time);
  mo.reset(r.q.col(0), r.dq.col(0));
  Eigen::MatrixXd res(3, r.t.size());
  for (long k = 0; k < r.t.size(); ++k) {
    ASSERT_EQ(mo.step(r.q.col(k), r.tau.col(k)), ObserverStatus::ok);
    res.col(k) = mo.residual();
  }
  // Joint 1's −50 N·m step at 3 s: r follows −50 (1 − e^{−K t}), isolated on joint 1.
  for (double dt : {0.01, 0.02, 0.05, 0.2}) {
    const long k = static_cast<long>(std::lround((3.0 + dt) / r.sample_time));
    EXPECT_NEAR(res(0, k), -50.0 * (1.0 - std::exp(-K * dt)), 2.0) << "t − onset = " << dt;
    EXPECT_LT(std::abs(res(1, k)), 2.0);
    EXPECT_LT(std::abs(res(2, k)), 1.0);
  }
  // Fault-free stretch: residual near zero.
  for (long k = 500; k < 2900; ++k) EXPECT_LT(res.col(k).cwiseAbs().maxCoeff(), 1.0) << k;
}

TEST(SubOptimalObserver, ConvergesAndItsInjectionRecoversTheFault) {
  const Scenario sc = quiet_paper_exp();
  const SimulationResult r = simulate(sc);
  const PlanarArm<double, 3> model(sc.robot.geometry<3>(), sc.robot.arm_parameters<3>());
  // Bartolini with g = 1: α* = 0.6 and W_MAX > 5F/3, F the bound on the unknown acceleration's
  // rate.
  const Vec3 F(50, 200, 3000);
  SubOptimalObserver<3> so(model, 2.0 * F, Vec3::Constant(0.6), Vec3::Constant(30.0),
                           Vec3(20, 50, 400), r.sample_time);
  so.reset(r.q.col(0), r.dq.col(0));
  ResidualSettings<3> rs;
  rs.p = Vec3::Constant(0.02);
  FaultEstimator<3> fe(rs, r.sample_time);
  fe.reset();
  Eigen::MatrixXd est(3, r.t.size());
  for (long k = 0; k < r.t.size(); ++k) {
    ASSERT_NE(so.step(r.q.col(k), r.tau.col(k)), ObserverStatus::diverged) << k;
    fe.step(so.inertia(), so.injection());
    est.col(k) = fe.fault_estimate();
  }
  for (const auto& f : sc.faults) {
    double se = 0, n = 0;
    for (long k = 0; k < r.t.size(); ++k)
      if (r.t(k) >= f.start + 0.2 && r.t(k) < f.end) {
        se += std::pow(est(f.joint, k) - r.fault(f.joint, k), 2);
        n += 1;
      }
    EXPECT_LT(std::sqrt(se / n) / std::abs(f.magnitude), 0.15) << "joint " << f.joint + 1;
  }
}

}  // namespace
