/// @file
/// The runtime on a 7-joint spatial arm: the observers step without
/// allocating, observer.yaml keeps the identified base parameters, and logs
/// with libfranka's stamps (jitter, lost samples) are put on the
/// controller's grid and replayed with their gaps bridged.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/diagnosis/diagnosis.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/observer.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"
#include "hosmo/tune/run_set.hpp"
#include "hosmo/tune/thread_pool.hpp"
#include "panda_observer.hpp"

namespace {

using namespace hosmo;
namespace fs = std::filesystem;
using Vec7 = Eigen::Matrix<double, 7, 1>;

std::string config(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

using test::panda_config;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(SpatialDiagnoser, EverySevenJointObserverStepsWithoutAllocating) {
  using Dg = DiagnoserFor<SpatialModel<double, 7>>;
  for (int stages : {1, 2})  // eq. (16): the paper's one stage, or two in cascade
    for (DecisionKind dk : {DecisionKind::threshold, DecisionKind::adaptive, DecisionKind::motion,
                            DecisionKind::cusum})
      for (ObserverKind k :
           {ObserverKind::super_twisting, ObserverKind::sub_optimal, ObserverKind::momentum}) {
        ObserverConfig c = panda_config(k);
        c.filter_stages = stages;
        test::set_sample_decision(c, dk);
        std::string err;
        ASSERT_TRUE(c.is_valid(&err)) << err;
        Dg dg(c);
        const Vec7 q = (Vec7() << 0.1, -0.3, 0.2, -1.8, 0.1, 1.6, 0.3).finished();
        const auto arm = ModelFactory<SpatialModel<double, 7>>::make(c.robot);
        const Vec7 tau = arm.inverse_dynamics(q, Vec7::Zero(), Vec7::Zero());  // holds q still
        dg.reset(q);
        Eigen::internal::set_is_malloc_allowed(false);
        dg.bridge(q, tau, q, tau, 5);  // four lost samples bridged
        for (int i = 0; i < 2000; ++i) (void)dg.step(q, tau);
        Eigen::internal::set_is_malloc_allowed(true);
        // At rest under its own gravity torque the estimate settles at zero.
        EXPECT_LT(dg.fault_estimate().cwiseAbs().maxCoeff(), 1e-6) << observer_kind_name(k);
        EXPECT_FALSE(dg.alarms().any()) << decision_kind_name(dk);
      }
  static_assert(
      noexcept(std::declval<Dg&>().step(std::declval<const Vec7&>(), std::declval<const Vec7&>())));
  static_assert(noexcept(
      std::declval<Dg&>().bridge(std::declval<const Vec7&>(), std::declval<const Vec7&>(),
                                 std::declval<const Vec7&>(), std::declval<const Vec7&>(), 2)));
}

TEST(SpatialDiagnoser, BridgeStepsTheInterpolatedLostSamples) {
  using Vec7 = Eigen::Matrix<double, 7, 1>;
  using Dg = DiagnoserFor<SpatialModel<double, 7>>;
  const ObserverConfig c = panda_config(ObserverKind::super_twisting);
  const Vec7 q0 = (Vec7() << 0.1, -0.3, 0.2, -1.8, 0.1, 1.6, 0.3).finished();
  const Vec7 q1 = q0 + Vec7::Constant(0.004);
  const auto arm = ModelFactory<SpatialModel<double, 7>>::make(c.robot);
  const Vec7 t0 = arm.inverse_dynamics(q0, Vec7::Zero(), Vec7::Zero());
  const Vec7 t1 = t0 + Vec7::Constant(0.5);
  Dg a(c), b(c);
  a.reset(q0);
  b.reset(q0);
  for (int i = 0; i < 50; ++i) (void)a.step(q0, t0), (void)b.step(q0, t0);
  a.bridge(q0, t0, q1, t1, 4);   // three samples lost between q0 and q1
  for (int s = 1; s < 4; ++s) {  // the same, written out
    const double w = s / 4.0;
    (void)b.step(Vec7(q0 + w * (q1 - q0)), Vec7(t0 + w * (t1 - t0)));
  }
  (void)a.step(q1, t1);
  (void)b.step(q1, t1);
  EXPECT_LT((a.fault_estimate() - b.fault_estimate()).norm(), 1e-12);
  Dg none(c), plain(c);  // one period since the last sample: nothing to bridge
  none.reset(q0);
  plain.reset(q0);
  none.bridge(q0, t0, q1, t1, 1);
  (void)none.step(q1, t1);
  (void)plain.step(q1, t1);
  EXPECT_EQ(none.fault_estimate(), plain.fault_estimate());
}

TEST(SpatialDiagnoser, AConfigOfEightJointsIsRefused) {
  ObserverConfig c = panda_config(ObserverKind::super_twisting);
  c.robot.joints = 8;
  std::string err;
  EXPECT_FALSE(c.is_valid(&err));
  EXPECT_NE(err.find("2..7 for a spatial arm"), std::string::npos) << err;
}

class SpatialObserverFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hosmo_spobs_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// The deployed config must carry the identified θ: a model built from it
// that fell back to the robot's nominal parameters would see the nominal
// model's error as a fault.
TEST_F(SpatialObserverFile, KeepsTheIdentifiedBaseParameters) {
  ObserverConfig c = panda_config(ObserverKind::super_twisting);
  const Eigen::VectorXd nominal = c.robot.parameters;
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(0.9, 1.1);
  // Each link scaled as a whole (still a physical body), then reduced to the
  // base set: another θ with a positive definite B.
  Eigen::VectorXd pi = select_standard(7, c.robot.spatial->standard, c.robot.extras);
  for (int l = 0; l < 7; ++l) pi.segment(10 * l, 10) *= u(gen);
  c.robot.parameters = c.robot.base->combination * pi;
  c.robot.variances = 1e-4 * c.robot.parameters.cwiseAbs2();
  const std::string f = (dir_ / "observer.yaml").string();
  save_observer(f, c, ObserverProvenance{}, {});
  const ObserverConfig back = load_observer(f);
  EXPECT_EQ(back.robot.parameter_names, c.robot.parameter_names);
  EXPECT_EQ(back.robot.parameters, c.robot.parameters);  // shortest round-trip numbers
  EXPECT_EQ(back.robot.variances, c.robot.variances);
  EXPECT_NE(back.robot.parameters, nominal);

  // A file whose names are not the frames' base set is refused, naming them.
  std::ifstream in(f);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "names: [" + c.robot.parameter_names[0];
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "names: [XX1");
  const std::string g = (dir_ / "renamed.yaml").string();
  std::ofstream(g) << text;
  const std::string err = error_of([&] { (void)load_observer(g); });
  EXPECT_NE(err.find("parameters.names"), std::string::npos) << err;
  EXPECT_NE(err.find("base set of these frames"), std::string::npos) << err;
}

// A file written by a build whose rounding pivoted onto other columns names
// another base set of the same frames: it loads, with the same torques.
TEST_F(SpatialObserverFile, LoadsAnotherBaseSetOfTheSameFrames) {
  ObserverConfig c = panda_config(ObserverKind::super_twisting);
  const auto arm = ModelFactory<SpatialModel<double, 7>>::make(c.robot);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(7, M_PI);
  const Eigen::MatrixXd W = stacked_regressor(arm.full(), -hi, hi, 2.0, 5.0, 400, 1);
  const BaseParameters& a = *c.robot.base;
  std::vector<int> other = a.independent;
  for (long j = 0; j < a.combination.cols(); ++j)  // the first column folded into row 0
    if (std::find(other.begin(), other.end(), j) == other.end() &&
        std::abs(a.combination(0, j)) > 0.1) {
      other[0] = static_cast<int>(j);
      break;
    }
  ASSERT_NE(other, a.independent);
  const BaseParameters b = base_parameters_with(W, a.standard_names, other);
  ASSERT_NE(b.names, a.names);
  c.robot.parameter_names = b.names;
  c.robot.parameters = b.combination * a.embed(c.robot.parameters);
  c.robot.variances = Eigen::VectorXd::Constant(b.rank, 1e-6);
  const std::string f = (dir_ / "observer.yaml").string();
  save_observer(f, c, ObserverProvenance{}, {});
  const ObserverConfig back = load_observer(f);
  EXPECT_EQ(back.robot.parameter_names, b.names);
  const auto again = ModelFactory<SpatialModel<double, 7>>::make(back.robot);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int s = 0; s < 5; ++s) {
    Vec7 q, dq, ddq;
    for (int i = 0; i < 7; ++i) q(i) = 3 * u(gen), dq(i) = 2 * u(gen), ddq(i) = 5 * u(gen);
    const Vec7 tau = arm.inverse_dynamics(q, dq, ddq);
    EXPECT_LT((again.inverse_dynamics(q, dq, ddq) - tau).norm(), 1e-9 * (1 + tau.norm()));
  }
}

// --- stamps ---------------------------------------------------------------

TEST(StampGrid, PutsJitteredStampsOnTheGridAndCountsLostSamples) {
  const double h = 0.001;
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> jitter(-0.35 * h, 0.35 * h), u(0.0, 1.0);
  StampGrid grid(h);
  long slot = 0, last = 0;
  int checked = 0;
  EXPECT_EQ(grid.advance(0.25 * h + jitter(gen), "x.csv", 2, "t"), 0);  // a shifted grid
  for (int k = 1; k < 20000; ++k) {
    ++slot;
    if (u(gen) < 0.1) continue;  // lost
    const double t = (static_cast<double>(slot) + 0.25) * h + jitter(gen);
    ASSERT_EQ(grid.advance(t, "x.csv", 2 + k, "t"), slot - last) << "at slot " << slot;
    last = slot;
    ++checked;
  }
  EXPECT_GT(checked, 17000);
}

// A log stamped by a PC clock that runs at another rate than the robot's:
// the grid follows the drift (a grid of fixed period refused a 50 ppm clock
// after 6 s of the bundled fault run), over a minute at 1 kHz, with jitter
// and lost samples; a 5 % rate error is still refused.
TEST(StampGrid, FollowsAClockThatDriftsAgainstTheControllersRate) {
  const double h = 0.001;
  for (const double ppm : {-1000.0, -100.0, 50.0, 100.0, 1000.0}) {
    std::mt19937 gen(7);
    std::uniform_real_distribution<double> jitter(-0.3 * h, 0.3 * h), u(0.0, 1.0);
    StampGrid grid(h);
    const double period = h * (1.0 + ppm * 1e-6);  // a robot period on the stamps' clock
    long last = 0;
    EXPECT_EQ(grid.advance(0.0, "d.csv", 2, "t"), 0);
    for (long slot = 1; slot < 60000; ++slot) {
      if (u(gen) < 0.1) continue;  // lost
      const double t = static_cast<double>(slot) * period + jitter(gen);
      ASSERT_EQ(grid.advance(t, "d.csv", 2 + slot, "t"), slot - last)
          << ppm << " ppm, at slot " << slot;
      last = slot;
    }
  }
  for (const double rate : {1.05, 0.95}) {
    const std::string err = error_of([&] {
      StampGrid grid(h);
      for (long k = 0; k < 5000; ++k) (void)grid.advance(k * rate * h, "d.csv", 2 + k, "t");
    });
    EXPECT_NE(err.find("d.csv:"), std::string::npos) << rate << ": " << err;
  }
  // 0.3 %, regular: no stamp is off the grid, the rate is what is refused.
  const std::string err = error_of([&] {
    StampGrid grid(h);
    for (long k = 0; k < 5000; ++k) (void)grid.advance(k * 1.003 * h, "d.csv", 2 + k, "t");
  });
  EXPECT_NE(err.find("ppm off the config's sample_time 1 ms (at most 2000 ppm is followed)"),
            std::string::npos)
      << err;
}

TEST(StampGrid, RefusesStampsOffTheGridInOnePeriodOrBeyondAGapOrAtAnotherRate) {
  const double h = 0.001;
  auto run = [&](const std::vector<double>& t) {
    return error_of([&] {
      StampGrid grid(h);
      for (std::size_t k = 0; k < t.size(); ++k)
        (void)grid.advance(t[k], "x.csv", 2 + static_cast<long>(k), "t");
    });
  };
  std::vector<double> t;
  for (int k = 0; k < 40; ++k) t.push_back(k * h);
  EXPECT_EQ(run(t), "");
  auto off = t;
  off.push_back(39.5 * h);
  EXPECT_NE(run(off).find("x.csv:42: field 't': stamp 0.0395 s is 0.5 ms off the 1 ms grid"),
            std::string::npos)
      << run(off);
  auto two = t;
  two.push_back(40 * h), two.push_back(40.3 * h);
  EXPECT_NE(run(two).find("two samples in one 1 ms period"), std::string::npos) << run(two);
  auto gap = t;
  gap.push_back(100 * h);
  EXPECT_NE(run(gap).find("x.csv:42: field 't': a gap of 61 ms (60 lost samples"),
            std::string::npos)
      << run(gap);
  std::vector<double> slow;
  for (int k = 0; k < 40; ++k) slow.push_back(2 * k * h);
  EXPECT_NE(run(slow).find("x.csv:3: field 't': time step 2 ms differs from the config's "
                           "sample_time 1 ms: ten steps in a row skip a period"),
            std::string::npos)
      << run(slow);
}

// A robot with regular stamps keeps the 10 % rule: the same jittered log is
// refused for it.
TEST(StampGrid, OnlyARobotWithJitteredStampsGetsThem) {
  RobotDescription r = load_robot(config("configs/robots/franka_panda.yaml"));
  ASSERT_TRUE(r.jittered_stamps);
  JointLog log = read_log(config("datasets/panda/faults.csv"), r, 2, true);
  check_sample_times(log, r, r.sample_time);
  ASSERT_EQ(log.steps.size(), static_cast<std::size_t>(log.samples()));
  long periods = 0;
  for (int s : log.steps) periods += s;
  EXPECT_EQ(periods, 12000);  // 12 s at 1 kHz, whichever samples were lost
  r.jittered_stamps = false;
  const std::string err = error_of([&] { check_sample_times(log, r, r.sample_time); });
  EXPECT_NE(err.find("differs from the config's sample_time"), std::string::npos) << err;
}

TEST(StampGrid, AnUnknownStampsValueIsRefusedWithTheChoices) {
  std::ifstream in(config("configs/robots/franka_panda.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("stamps: jittered");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 16, "stamps: wobbly");
  const fs::path f = fs::temp_directory_path() / ("hosmo_stamps_" + std::to_string(::getpid()));
  std::ofstream(f) << text;
  const std::string err = error_of([&] { (void)load_robot(f.string()); });
  fs::remove(f);
  EXPECT_NE(err.find("field 'sensors.stamps': must be 'regular' ("), std::string::npos) << err;
  EXPECT_NE(err.find("or 'jittered' ("), std::string::npos) << err;
  EXPECT_NE(err.find("got 'wobbly'"), std::string::npos) << err;
}

// Replaying the libfranka-like log (jittered stamps, 10 % of the samples
// lost) gives at its samples the estimates the full regular log of the same
// simulation gives: the bridged gaps cost little.
TEST(SpatialReplay, BridgedGapsGiveTheEstimatesOfTheFullLog) {
  const Scenario sc = load_scenario(config("configs/scenarios/panda_faults.yaml"));
  const SimulationResult sim = simulate(sc);
  LogSpec regular = sc.log;
  regular.stamp_jitter = 0;
  regular.drop_probability = 0;
  const std::vector<std::string> comments = simulation_comments(sc);
  JointLog full = to_joint_log(simulation_table(sim, regular, comments, sc.seed), sc.robot);
  JointLog lossy = to_joint_log(simulation_table(sim, sc.log, comments, sc.seed), sc.robot);
  check_sample_times(full, sc.robot, sc.robot.sample_time);
  check_sample_times(lossy, sc.robot, sc.robot.sample_time);
  ASSERT_TRUE(full.steps.empty());
  ASSERT_FALSE(lossy.steps.empty());
  const ObserverConfig c = panda_config(ObserverKind::super_twisting);
  const Diagnosis a = replay(c, full), b = replay(c, lossy);
  double worst = 0, peak = 0;
  long slot = 0;
  for (long k = 0; k < lossy.samples(); ++k) {
    slot += lossy.steps[static_cast<std::size_t>(k)];
    if (full.t(slot) < 1.0) continue;  // the start-up transient
    worst = std::max(worst,
                     (b.fault_estimate.col(k) - a.fault_estimate.col(slot)).cwiseAbs().maxCoeff());
    peak = std::max(peak, a.fault_estimate.col(slot).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(peak, 8.0);           // the 8.7 N·m faults are seen
  EXPECT_LT(worst, 0.02 * peak);  // within 2 % of the largest estimate
  std::printf("bridged gaps: largest difference %.4f N·m (largest estimate %.2f N·m)\n", worst,
              peak);
}

// A tuning run of a scenario that records as libfranka does (jittered
// stamps, lost samples) is the log `simulate` writes for that scenario as
// observe reads it: the same samples, stamps and bridged periods, so the
// tuner scores the estimates observe gives.
TEST(SpatialReplay, ATuningRunHasTheLostSamplesOfTheLogSimulateWrites) {
  Scenario sc = load_scenario(config("configs/scenarios/panda_faults.yaml"));
  sc.duration = 3.0;
  sc.faults.resize(1);  // joint 2's, from 2 s
  ASSERT_GT(sc.log.drop_probability, 0);
  ASSERT_GT(sc.log.stamp_jitter, 0);
  std::vector<TuningRun> runs(1);
  runs[0].name = "lossy";
  runs[0].scenario = sc;
  ThreadPool pool(1);
  simulate_runs(runs, pool);
  const JointLog& tuned = runs[0].log;
  JointLog read = to_joint_log(
      simulation_table(simulate(sc), sc.log, simulation_comments(sc), sc.seed), sc.robot);
  check_sample_times(read, sc.robot, sc.robot.sample_time);
  ASSERT_FALSE(read.steps.empty());
  ASSERT_EQ(tuned.samples(), read.samples());
  EXPECT_LT(tuned.samples(), 2900);  // about 10 % of the 3001 samples lost
  EXPECT_EQ(tuned.steps, read.steps);
  // The same bits: one draw of the kept samples and stamps, one table.
  EXPECT_TRUE(tuned.t == read.t) << (tuned.t - read.t).cwiseAbs().maxCoeff();
  EXPECT_TRUE(tuned.q == read.q) << (tuned.q - read.q).cwiseAbs().maxCoeff();
  EXPECT_TRUE(tuned.tau == read.tau) << (tuned.tau - read.tau).cwiseAbs().maxCoeff();
  EXPECT_TRUE(tuned.fault == read.fault) << (tuned.fault - read.fault).cwiseAbs().maxCoeff();
  const ObserverConfig c = panda_config(ObserverKind::super_twisting);
  const Diagnosis a = replay(c, tuned), b = replay(c, read);
  EXPECT_TRUE(a.fault_estimate == b.fault_estimate)
      << (a.fault_estimate - b.fault_estimate).cwiseAbs().maxCoeff();
  EXPECT_EQ(a.alarm, b.alarm);
  // Without lost samples or jitter a run keeps every sample, on k·h.
  runs[0].scenario.log.drop_probability = 0;
  runs[0].scenario.log.stamp_jitter = 0;
  simulate_runs(runs, pool);
  EXPECT_EQ(runs[0].log.samples(), 3001);
  EXPECT_TRUE(runs[0].log.steps.empty());
}

}  // namespace

// --- the bundled Panda's tuned observers on its fault run -------------------

// configs/observers/panda_<kind>.yaml are what scripts/make-panda-observers.sh
// makes: the Panda identified from datasets/panda/excitation.csv, each
// observer tuned on configs/tuning/panda_default.yaml (simulated runs around
// that model; the bundled fault run is never used) with --also-local, the
// hold-out choosing between the two searches' optima.  Here they meet
// datasets/panda/faults.csv, in libfranka's layout: three abrupt faults of
// 10 % of their joint's torque limit.  The Super-Twisting observer (fixed
// thresholds) and the momentum observer (the motion-dependent threshold,
// tune --decision motion) are bundled: they meet these targets.  Tuned the
// same way, the Sub-Optimal observer's best configs so far (--also-local,
// fixed or motion-dependent thresholds) find joint 2's and joint 6's faults
// after 22.9–24.4 ms, without false alarms; the default search's finds
// joint 6's after 29.7 ms, with two (docs/spatial.md, with what was tried
// against it).  Tracker #12 stays open for it.
class PandaFaultRun : public ::testing::TestWithParam<const char*> {};

TEST_P(PandaFaultRun, EveryAbruptFaultIsFoundOnItsJointWithin20msWithoutFalseAlarms) {
  const std::string kind = GetParam();
  const ObserverConfig c = load_observer(config("configs/observers/panda_" + kind + ".yaml"));
  ASSERT_EQ(observer_kind_name(c.kind), kind);
  ASSERT_EQ(c.robot.joints, 7);
  JointLog log = read_log(config("datasets/panda/faults.csv"), c.robot);
  check_sample_times(log, c.robot, c.sample_time);
  ASSERT_FALSE(log.steps.empty());  // samples were lost
  const Evaluation ev = evaluate(replay(c, log), log, EvaluationOptions{});
  ASSERT_EQ(ev.events.size(), 3u);
  for (const FaultEvent& e : ev.events) {
    ASSERT_GE(e.peak, 0.05 * c.robot.torque_limits(e.joint));
    EXPECT_GE(e.detection_delay, 0.0) << "joint " << e.joint + 1 << " missed";
    EXPECT_LE(e.detection_delay, 0.020) << "joint " << e.joint + 1;
    EXPECT_TRUE(e.isolated) << "joint " << e.joint + 1;
    EXPECT_GE(e.nrmse, 0.0);
    EXPECT_LE(e.nrmse, 0.15) << "joint " << e.joint + 1;
    std::printf("%s: joint %d, delay %.1f ms, NRMSE %.3f\n", kind.c_str(), e.joint + 1,
                1e3 * e.detection_delay, e.nrmse);
  }
  EXPECT_EQ(ev.false_alarms.sum(), 0) << ev.false_alarms.transpose();
}

INSTANTIATE_TEST_SUITE_P(Observers, PandaFaultRun, ::testing::Values("super_twisting", "momentum"));

// The momentum observer's O(N) terms (a dual Newton–Euler pass) against the
// matrices of the dual composite-rigid-body pass: p = B q̇ and Ḃ q̇.
TEST(SpatialMomentumTerms, MatchBAndBdotOfTheCompositeRigidBodyPass) {
  RobotDescription r = load_robot(config("configs/robots/franka_panda.yaml"));
  r.extras = RegressorExtras{true, true, true};
  set_nominal_base_parameters(r);
  const auto arm = ModelFactory<SpatialModel<double, 7>>::make(r);
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Vec7 q, dq;
    for (int i = 0; i < 7; ++i) q(i) = 2.5 * u(gen), dq(i) = 2.0 * u(gen);
    Eigen::Matrix<double, 7, 7> B, Bdot;
    Vec7 n_crba, n, p, Bdot_dq;
    arm.inertia_bias_and_rate(q, dq, B, n_crba, Bdot);
    arm.momentum_terms(q, dq, n, p, Bdot_dq);
    const double scale = B.cwiseAbs().maxCoeff() * (1 + dq.cwiseAbs().maxCoeff());
    EXPECT_LT((n - n_crba).cwiseAbs().maxCoeff(), 1e-12 * (1 + n.cwiseAbs().maxCoeff()));
    EXPECT_LT((p - B * dq).cwiseAbs().maxCoeff(), 1e-12 * scale) << "trial " << trial;
    EXPECT_LT((Bdot_dq - Bdot * dq).cwiseAbs().maxCoeff(), 1e-11 * scale) << "trial " << trial;
  }
}

// --- kept step terms (the tuner's replays, hosmo/core/step_terms.hpp) -------

namespace {

/// The bundled Panda fault run as the tuner replays it: jittered stamps, so
/// some steps are bridged lost samples.
JointLog panda_fault_log(const RobotDescription& r) {
  JointLog log = read_log(config("datasets/panda/faults.csv"), r, 2, true);
  check_sample_times(log, r, r.sample_time);
  return log;
}

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

// For every observer kind: a replay that keeps its terms, and the replays
// that read them with other gains (the tuner's candidates), give the
// estimates and resets of replays that compute every term, bit for bit;
// a changed model θ is not read from the old terms.
TEST(SpatialReplay, KeptStepTermsGiveTheSameBitsForEveryCandidate) {
  for (ObserverKind k :
       {ObserverKind::super_twisting, ObserverKind::sub_optimal, ObserverKind::momentum}) {
    const ObserverConfig c = panda_config(k);
    const JointLog log = panda_fault_log(c.robot);
    ASSERT_FALSE(log.steps.empty());
    ASSERT_GT(ReplayTerms::bytes(c, log), 0u);
    ObserverConfig other = c;  // another candidate: other gains, resets on divergence
    other.lambda *= 1.7, other.alpha *= 0.6, other.gain *= 1.3, other.momentum_gain *= 2.0;
    other.divergence_bound = 2e-4;
    ObserverConfig refit = c;  // another model
    refit.robot.parameters *= 1.01;
    ReplayTerms terms;
    for (const ObserverConfig* cfg :
         std::vector<const ObserverConfig*>{&c, &other, &c, &refit, &other}) {
      Eigen::MatrixXd plain, kept;
      std::vector<long> plain_resets, kept_resets;
      replay_estimates(*cfg, log, plain, plain_resets);
      replay_estimates(*cfg, log, kept, kept_resets, nullptr, &terms);
      EXPECT_TRUE(same_bits(plain, kept)) << observer_kind_name(k);
      EXPECT_EQ(plain_resets, kept_resets) << observer_kind_name(k);
      if (cfg == &other && k != ObserverKind::momentum) {  // it has no divergence bound
        EXPECT_FALSE(kept_resets.empty()) << observer_kind_name(k);
      }
    }
  }
}

// The kept terms are what the steps use: a step given a tampered entry
// (its q kept) changes, every other step reads its entry unchanged, and an
// entry whose q is not the step's is ignored.  Steps with terms do not
// allocate.
TEST(SpatialDiagnoser, StepsReadTheirKeptTermsWithoutAllocating) {
  using Model = SpatialModel<double, 7>;
  using Dg = DiagnoserFor<Model>;
  static_assert(Dg::kKeepsTerms);
  static_assert(!DiagnoserFor<PlanarArm<double, 3>>::kKeepsTerms);
  for (ObserverKind kind :
       {ObserverKind::super_twisting, ObserverKind::sub_optimal, ObserverKind::momentum}) {
    const ObserverConfig c = panda_config(kind);
    const auto arm = ModelFactory<Model>::make(c.robot);
    constexpr int steps = 300;
    std::vector<Vec7> q(steps), tau(steps);
    for (int s = 0; s < steps; ++s) {
      const double t = 1e-3 * s;
      for (int i = 0; i < 7; ++i) q[static_cast<std::size_t>(s)](i) = 0.3 * std::sin(2.0 * t + i);
      tau[static_cast<std::size_t>(s)] =
          arm.inverse_dynamics(q[static_cast<std::size_t>(s)], Vec7::Zero(), Vec7::Zero());
    }
    auto run = [&](StepTermsStore<7>* store, bool fill) {
      Dg dg(c, arm);
      dg.use_terms(store, fill);
      dg.reset(q[0]);
      Eigen::MatrixXd out(7, steps);
      Eigen::internal::set_is_malloc_allowed(false);
      for (int s = 0; s < steps; ++s) {
        (void)dg.step(q[static_cast<std::size_t>(s)], tau[static_cast<std::size_t>(s)]);
        out.col(s) = dg.fault_estimate();
      }
      Eigen::internal::set_is_malloc_allowed(true);
      return out;
    };
    const Eigen::MatrixXd plain = run(nullptr, false);
    StepTermsStore<7> store;
    if (kind == ObserverKind::momentum)
      store.momentum.resize(steps);
    else
      store.inertia.resize(steps);
    EXPECT_TRUE(same_bits(run(&store, true), plain));
    EXPECT_TRUE(same_bits(run(&store, false), plain));
    constexpr int at = 150;
    if (kind == ObserverKind::momentum)
      store.momentum[at].n(2) += 1.0;  // 1 N·m more bias on joint 3
    else
      store.inertia[at].factor.inv_d[2] *= 2.0;
    const Eigen::MatrixXd tampered = run(&store, false);
    EXPECT_TRUE(same_bits(tampered.leftCols(at), plain.leftCols(at)));
    EXPECT_FALSE(same_bits(tampered.rightCols(steps - at), plain.rightCols(steps - at)))
        << observer_kind_name(kind);
    // An entry of another q is not used.
    if (kind == ObserverKind::momentum)
      store.momentum[at].q(0) += 1e-9;
    else
      store.inertia[at].q(0) += 1e-9;
    EXPECT_TRUE(same_bits(run(&store, false), plain));
  }
}
