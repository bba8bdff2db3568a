/// @file
/// The tuning stage: thread pool, tuning-set loading and its errors, the
/// plant draw from a full covariance, the objective against the runtime
/// replay, and the optimiser's determinism and effect.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "hosmo/core/dispatch.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/planar_arm.hpp"
#include "hosmo/core/random.hpp"
#include "hosmo/core/robot.hpp"
#include "hosmo/diagnosis/diagnosis.hpp"
#include "hosmo/ident/estimate.hpp"
#include "hosmo/ident/preprocess.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/model.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/io/tuning_set.hpp"
#include "hosmo/sim/simulator.hpp"
#include "hosmo/tune/communicator.hpp"
#include "hosmo/tune/objective.hpp"
#include "hosmo/tune/run_set.hpp"
#include "hosmo/tune/thread_pool.hpp"
#include "hosmo/tune/tuner.hpp"
#include "scratch.hpp"

namespace {

using namespace hosmo;
namespace fs = std::filesystem;

std::string source(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

/// The COMAU model identified (ML) from the bundled fault-free excitation.
const ModelFile& comau_model() {
  static const ModelFile m = [] {
    const RobotDescription robot = load_robot(source("configs/robots/comau_smart3.yaml"));
    const JointLog log = read_log(source("datasets/comau/excitation.csv"), robot);
    const auto names = parameter_names(robot.joints, {});
    const Estimate e = estimate(build_regression(robot, {}, {preprocess(log, {})}), names, {});
    ModelFile mf;
    mf.robot = robot;
    mf.names = names;
    mf.values = e.theta;
    mf.covariance = e.covariance;
    mf.noise_variance = e.noise_variance;
    return mf;
  }();
  return m;
}

/// Writes `text` to a file in a fresh temporary folder next to copies of the
/// test scenario, and returns its path.
std::string write_set(const std::string& name, const std::string& text) {
  // A folder per process and set name: ctest runs each test in its own
  // process, side by side, and several tests write a set of the same name.
  const fs::path dir = hosmo::test::scratch_path("tune_sets_" + name);
  // Removed when the test process ends.
  static struct Folders {
    std::set<fs::path> made;
    ~Folders() {
      std::error_code ec;
      for (const auto& d : made) fs::remove_all(d, ec);
    }
  } folders;
  folders.made.insert(dir);
  fs::create_directories(dir);
  fs::copy_file(source("tests/data/tune_short.yaml"), dir / "tune_short.yaml",
                fs::copy_options::overwrite_existing);
  {  // the robot path of the copy must still resolve
    std::ifstream in(dir / "tune_short.yaml");
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    s.replace(s.find("../../configs/robots/"), 21, source("configs/robots/"));
    std::ofstream(dir / "tune_short.yaml") << s;
  }
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

const char* kSmallSet = R"(format: hosmo-tuning/1
fault_duration: 1.0
faults:
  - {kind: abrupt, magnitude: [0.02, 0.03, 0.10]}
sets:
  tuning: {scenario: tune_short.yaml, seeds: [1], onsets: [1.3], fault_free: 1}
  holdout: {scenario: tune_short.yaml, seeds: [9], onsets: [1.45], fault_free: 1}
)";

std::string error_of(const std::string& text) {
  try {
    (void)load_tuning_set(write_set("bad.yaml", text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  if (at == std::string::npos) throw std::logic_error("no '" + from + "' in the text");
  return s.replace(at, from.size(), to);
}

// --- thread pool -------------------------------------------------------------

TEST(ThreadPool, RunsEveryIndexOnceAndRethrowsTheLowestFailure) {
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (int round = 0; round < 3; ++round) {
      std::vector<std::atomic<int>> hits(1000);
      pool.parallel_for(1000, [&](long i) { ++hits[static_cast<std::size_t>(i)]; });
      for (const auto& h : hits) ASSERT_EQ(h.load(), 1);
    }
    try {
      pool.parallel_for(100, [](long i) {
        if (i == 37 || i == 80) throw std::runtime_error("task " + std::to_string(i));
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "task 37");
    }
  }
}

// --- tuning sets ---------------------------------------------------------------

TEST(TuningSet, DefaultSetLoadsAndExpands) {
  const TuningSet s = load_tuning_set(source("configs/tuning/comau_default.yaml"));
  EXPECT_EQ(s.faults.size(), 5u);
  EXPECT_EQ(s.tuning.base.robot.joints, 3);
  const auto runs = expand_group(s, s.tuning, "tuning", comau_model());
  // Per seed: fault-free runs, then one run per fault shape and joint.
  const std::size_t per_seed = static_cast<std::size_t>(s.tuning.fault_free) + 5 * 3;
  ASSERT_EQ(runs.size(), s.tuning.seeds.size() * per_seed);
  std::set<std::uint64_t> noise_seeds;
  std::set<std::string> names;
  for (const auto& r : runs) {
    noise_seeds.insert(r.scenario.seed);
    names.insert(r.name);
    EXPECT_EQ(r.fault_free, r.scenario.faults.empty());
    // The controller runs on θ̂ and the plant draws from Cov θ̂.
    EXPECT_TRUE(r.scenario.robot.parameters.isApprox(comau_model().values));
    EXPECT_EQ(r.scenario.plant.covariance.rows(), comau_model().covariance.rows());
    for (const auto& f : r.scenario.faults) {
      EXPECT_GE(f.start, s.scoring.warmup);
      EXPECT_LE(f.end, r.scenario.duration);
      if (f.kind != FaultSpec::Kind::loss_of_effectiveness) {
        EXPECT_NEAR(std::abs(f.magnitude),
                    s.faults[0].magnitude(f.joint) * r.scenario.robot.torque_limits(f.joint), 1e-9);
      }
    }
  }
  EXPECT_EQ(noise_seeds.size(), runs.size()) << "every run has its own noise";
  EXPECT_EQ(names.size(), runs.size());
  // The fault-free runs use the calibration motion, the fault runs another.
  EXPECT_FALSE(runs.front().scenario.trajectory.a.isApprox(runs.back().scenario.trajectory.a));
  // The base scenario's unmodelled Coulomb guess is added to a model
  // without Coulomb columns, and never to one that identified its own.
  EXPECT_GT(runs.front().scenario.plant.coulomb.norm(), 0);
  ModelFile with = comau_model();
  with.extras.coulomb = true;
  with.names = parameter_names(3, with.extras);
  with.values.conservativeResize(12);
  with.values.tail(3) << 12, 4, 1;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(12, 12);
  cov.topLeftCorner(9, 9) = comau_model().covariance;
  cov.diagonal().tail(3).setConstant(0.01);
  with.covariance = cov;
  for (const auto& r : expand_group(s, s.tuning, "tuning", with))
    EXPECT_EQ(r.scenario.plant.coulomb.size(), 0) << r.name;
  // The hold-out's mismatch (a payload and more friction than the model
  // has) applies to every hold-out run, with or without Coulomb columns.
  EXPECT_EQ(s.holdout.mismatch_payload, 0);  // a payload change alarms as a fault would
  ASSERT_EQ(s.holdout.mismatch_coulomb.size(), 3);
  for (const ModelFile* m : {&comau_model(), static_cast<const ModelFile*>(&with)})
    for (const auto& r : expand_group(s, s.holdout, "holdout", *m)) {
      EXPECT_EQ(r.scenario.plant.payload,
                s.holdout.base.plant.payload + s.holdout.mismatch_payload);
      const Eigen::VectorXd guess = m->extras.coulomb
                                        ? Eigen::VectorXd::Zero(3)
                                        : Eigen::VectorXd(s.holdout.base.plant.coulomb);
      EXPECT_TRUE(r.scenario.plant.coulomb.isApprox(guess + s.holdout.mismatch_coulomb)) << r.name;
    }
  EXPECT_EQ(s.tuning.mismatch_payload, 0);
  // A payload mismatch reaches every run of its group; bad values are refused.
  const std::string with_payload =
      replace(kSmallSet, "onsets: [1.45], fault_free: 1}",
              "onsets: [1.45], fault_free: 1, mismatch: {payload: 0.5, "
              "coulomb: [1, 2, 3]}}");
  const TuningSet p = load_tuning_set(write_set("mismatch.yaml", with_payload));
  for (const auto& r : expand_group(p, p.holdout, "holdout", comau_model())) {
    EXPECT_EQ(r.scenario.plant.payload, p.holdout.base.plant.payload + 0.5);
    EXPECT_TRUE(
        r.scenario.plant.coulomb.isApprox(p.holdout.base.plant.coulomb + Eigen::Vector3d(1, 2, 3)));
  }
  for (const auto& r : expand_group(p, p.tuning, "tuning", comau_model()))
    EXPECT_EQ(r.scenario.plant.payload, p.tuning.base.plant.payload);
  EXPECT_NE(error_of(replace(with_payload, "payload: 0.5", "payload: -1")).find("payload"),
            std::string::npos);
  EXPECT_NE(
      error_of(replace(with_payload, "coulomb: [1, 2, 3]", "coulomb: [1, 2]")).find("coulomb"),
      std::string::npos);
  // The scenario loader's friction rules (one shared helper), with their field.
  const std::string negative = error_of(replace(with_payload, "[1, 2, 3]", "[1, -2, 3]"));
  EXPECT_NE(negative.find("field 'sets.holdout.mismatch.coulomb': joint 2's -2 N·m is outside "
                          "[0, 1e7] N·m"),
            std::string::npos)
      << negative;
  const std::string above = error_of(replace(with_payload, "[1, 2, 3]", "[1, 2, 9000]"));
  EXPECT_NE(above.find("joint 3's 9000 N·m is above its torque limit of"), std::string::npos)
      << above;
  EXPECT_NE(above.find("the joint could not move"), std::string::npos) << above;
}

TEST(TuningSet, BadInputNamesTheFieldAndTheRule) {
  EXPECT_NE(
      error_of(replace(kSmallSet, "magnitude: [", "joints: [4], magnitude: [")).find("joint 4"),
      std::string::npos);
  const std::string bounds = std::string(kSmallSet) + "bounds: {threshold_margin: [2.0, 1.5]}\n";
  const std::string e = error_of(bounds);
  EXPECT_NE(e.find("bounds.threshold_margin"), std::string::npos) << e;
  EXPECT_NE(e.find("above the upper bound"), std::string::npos) << e;
  EXPECT_NE(error_of(replace(kSmallSet, "onsets: [1.3]", "onsets: [2.5]")).find("does not fit"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kSmallSet, "onsets: [1.3]", "onsets: [0.5]")).find("warm-up"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kSmallSet, "kind: abrupt", "kind: wobble")).find("unknown fault"),
            std::string::npos);
  // A missing scenario names the set's line and key, not the scenario alone.
  const std::string missing =
      error_of(replace(kSmallSet, "{scenario: tune_short.yaml", "{scenario: nothere.yaml"));
  EXPECT_NE(missing.find("bad.yaml:"), std::string::npos) << missing;
  EXPECT_NE(missing.find("field 'sets.tuning.scenario': "), std::string::npos) << missing;
  EXPECT_NE(missing.find("nothere.yaml: no such file (a path relative to this file's folder)"),
            std::string::npos)
      << missing;
  EXPECT_NE(
      error_of(replace(kSmallSet, "fault_duration", "fault_durration")).find("fault_durration"),
      std::string::npos);
  EXPECT_EQ(error_of(kSmallSet), "");
  // A mismatch friction the joint's torque cannot overcome (COMAU joint 3: 71 N·m).
  const std::string stuck =
      error_of(replace(kSmallSet, "onsets: [1.45], fault_free: 1}",
                       "onsets: [1.45], fault_free: 1, mismatch: {coulomb: [0, 0, 80]}}"));
  EXPECT_NE(stuck.find("field 'sets.holdout.mismatch.coulomb': joint 3's 80 N·m is above its "
                       "torque limit of 71 N·m"),
            std::string::npos)
      << stuck;
  // Seeds are positive integers; a huge one is refused before any cast
  // (1e308 to an integer is undefined: clang's UBSan found it).
  for (const char* bad : {"0", "1.5", "-3", "1e308", "1e16"}) {
    const std::string e =
        error_of(replace(kSmallSet, "seeds: [1]", std::string("seeds: [") + bad + "]"));
    EXPECT_NE(e.find("seeds are positive integers"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_EQ(error_of(replace(kSmallSet, "seeds: [1]", "seeds: [9007199254740992]")), "");
  // Joint numbers likewise (joints: [1e300] was cast to an integer before the check).
  for (const char* bad : {"1e300", "1.5", "2.0", "99999999999999999999", "[1]"}) {
    const std::string e = error_of(
        replace(kSmallSet, "magnitude: [", std::string("joints: [") + bad + "], magnitude: ["));
    EXPECT_NE(e.find("field 'faults[0].joints': joint numbers are integers"), std::string::npos)
        << bad << ": " << e;
  }
  EXPECT_NE(
      error_of(replace(kSmallSet, "magnitude: [", "joints: [0], magnitude: [")).find("joint 0"),
      std::string::npos);
  // A deadline is a positive, finite number of seconds.
  const auto deadline = [](const char* v) {
    return replace(kSmallSet, "magnitude: [", std::string("deadline: ") + v + ", magnitude: [");
  };
  for (const char* bad : {"0", "-0.02", "1e999", "11", ".nan"}) {
    const std::string e = error_of(deadline(bad));
    EXPECT_NE(e.find("deadline"), std::string::npos) << bad << ": " << e;
  }
  const TuningSet d = load_tuning_set(write_set("deadline.yaml", deadline("0.02")));
  EXPECT_EQ(d.faults[0].deadline, 0.02);
  for (const auto& r : expand_group(d, d.tuning, "tuning", comau_model()))
    EXPECT_EQ(r.deadline, r.fault_free ? 0.0 : 0.02) << r.name;
  EXPECT_EQ(load_tuning_set(write_set("ok.yaml", kSmallSet)).faults[0].deadline, 0.0);
}

TEST(TuningSet, ModelOfAnotherRobotIsRejected) {
  const TuningSet s = load_tuning_set(write_set("ok.yaml", kSmallSet));
  EXPECT_NO_THROW(check_model_matches(s, comau_model()));
  ModelFile other = comau_model();
  other.robot = load_robot(source("configs/robots/double_pendulum.yaml"));
  EXPECT_THROW(check_model_matches(s, other), InputError);
  other = comau_model();
  other.robot.lengths(1) += 0.1;
  EXPECT_THROW(check_model_matches(s, other), InputError);
}

// --- plant draw from a full covariance ----------------------------------------------

TEST(Simulator, PlantDrawHasTheGivenMeanAndCovariance) {
  Scenario sc = load_scenario(source("tests/data/tune_short.yaml"));
  sc.duration = 0.002;
  const long p = sc.robot.parameters.size();
  // A correlated covariance on γ4 and γ5 (indices 3, 4) and a variance on γ7.
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(p, p);
  cov(3, 3) = 0.04, cov(4, 4) = 0.01, cov(3, 4) = cov(4, 3) = 0.012, cov(6, 6) = 0.25;
  sc.plant.covariance = cov;
  const int draws = 4000;
  Eigen::MatrixXd X(p, draws);
  for (int k = 0; k < draws; ++k) {
    sc.plant.seed = static_cast<std::uint64_t>(k + 1);
    X.col(k) = simulate(sc).plant_theta - sc.robot.parameters;
  }
  const Eigen::VectorXd mean = X.rowwise().mean();
  const Eigen::MatrixXd C = (X.colwise() - mean) * (X.colwise() - mean).transpose() / (draws - 1);
  // Sampling errors of 4000 draws: a few percent of each entry.
  for (long i = 0; i < p; ++i)
    EXPECT_NEAR(mean(i), 0.0, 4.0 * std::sqrt(cov(i, i) / draws) + 1e-15);
  EXPECT_NEAR(C(3, 3), 0.04, 0.004);
  EXPECT_NEAR(C(4, 4), 0.01, 0.001);
  EXPECT_NEAR(C(3, 4), 0.012, 0.0015);
  EXPECT_NEAR(C(6, 6), 0.25, 0.025);
  EXPECT_EQ(C(0, 0), 0.0);  // parameters without variance stay exact
}

// --- the objective against the runtime ------------------------------------------

struct Fixture {
  TuningSet set;
  std::vector<TuningRun> tuning, holdout;
  ObserverConfig start;
  Fixture() {
    set = load_tuning_set(source("tests/data/tuning_small.yaml"));
    tuning = expand_group(set, set.tuning, "tuning", comau_model());
    holdout = expand_group(set, set.holdout, "holdout", comau_model());
    ThreadPool pool(2);
    simulate_runs(tuning, pool);
    simulate_runs(holdout, pool);
    start = rule_based_config(comau_model(), ObserverKind::super_twisting, Discretization::implicit,
                              0.25);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

TEST(Objective, AlarmsFromTheEstimateAreTheRuntimeAlarms) {
  const Fixture& f = fixture();
  ObserverConfig c = f.start;
  c.threshold = Eigen::Vector3d(8.0, 3.0, 1.5);
  for (const auto& [debounce, hold] : {std::pair{1, 0}, {3, 0}, {2, 5}, {7, 20}}) {
    c.debounce = debounce;
    c.hold = hold;
    for (const TuningRun& r : f.tuning) {
      const Diagnosis d = replay(c, r.log);
      Eigen::MatrixXd est;
      std::vector<long> resets;
      replay_estimates(c, r.log, est, resets);
      ASSERT_EQ(est, d.fault_estimate) << r.name;
      Eigen::MatrixXi alarm;
      alarms_from_estimate(est, c.threshold, debounce, hold, resets, alarm);
      ASSERT_EQ(alarm, d.alarm) << r.name << " debounce " << debounce << " hold " << hold;
    }
  }
}

TEST(Objective, ResetsClearTheAlarmStateAsTheRuntimeDoes) {
  // A tiny divergence bound makes the observer reset now and then.
  const Fixture& f = fixture();
  ObserverConfig c = f.start;
  c.divergence_bound = 2e-5;
  c.threshold = Eigen::Vector3d(0.5, 0.5, 0.5);
  c.debounce = 2;
  c.hold = 3;
  const TuningRun& r = f.tuning.back();
  const Diagnosis d = replay(c, r.log);
  Eigen::MatrixXd est;
  std::vector<long> resets;
  replay_estimates(c, r.log, est, resets);
  ASSERT_FALSE(resets.empty());
  EXPECT_EQ(resets.front(), d.diverged_at);
  Eigen::MatrixXi alarm;
  alarms_from_estimate(est, c.threshold, c.debounce, c.hold, resets, alarm);
  EXPECT_EQ(alarm, d.alarm);
}

TEST(Objective, ScoresAreTheEvaluationOfTheRuntimeReplay) {
  const Fixture& f = fixture();
  ThreadPool pool(2);
  Evaluator ev(f.tuning, f.set.objective, f.set.scoring, pool);
  ObserverConfig c = f.start;
  const Eigen::VectorXd margin = Eigen::Vector3d(1.2, 1.3, 1.4);
  const SetScore s = ev.score_calibrated(c, margin);

  // Thresholds: calibrate_thresholds' rule on the fault-free runs.
  std::vector<JointLog> quiet;
  for (const auto& r : f.tuning)
    if (r.fault_free) quiet.push_back(r.log);
  ObserverConfig ref = f.start;
  calibrate_thresholds(ref, quiet, 1.0, f.set.scoring.warmup);
  EXPECT_EQ(c.threshold, margin.cwiseProduct(ref.threshold).cwiseMax(1e-6));

  // Every run's figures are evaluate() of the runtime's own replay, and J is
  // recomputed here from them by the documented formula.
  ASSERT_EQ(s.per_run.size(), f.tuning.size());
  std::vector<double> scores;
  int violations = 0;
  double fa_time = 0, excess = 0;
  for (std::size_t i = 0; i < f.tuning.size(); ++i) {
    const Evaluation e = evaluate(replay(c, f.tuning[i].log), f.tuning[i].log, f.set.scoring);
    const RunScore& r = s.per_run[i];
    ASSERT_EQ(r.evaluation.events.size(), e.events.size());
    for (std::size_t k = 0; k < e.events.size(); ++k) {
      EXPECT_EQ(r.evaluation.events[k].detection_delay, e.events[k].detection_delay);
      EXPECT_EQ(r.evaluation.events[k].nrmse, e.events[k].nrmse);
      EXPECT_EQ(r.evaluation.events[k].isolated, e.events[k].isolated);
      const auto& ev_k = e.events[k];
      const double delay = ev_k.detection_delay >= 0
                               ? ev_k.detection_delay
                               : ev_k.end - ev_k.onset + f.set.scoring.recovery;
      scores.push_back(1000.0 * delay +
                       f.set.objective.nrmse_weight * 100.0 * std::max(ev_k.nrmse, 0.0));
      violations += ev_k.detection_delay < 0 || !ev_k.isolated;
    }
    EXPECT_EQ(r.false_alarms, e.false_alarms.sum());
    violations += e.false_alarms.sum();
    fa_time += e.false_alarm_time.sum();
    excess += std::max(0.0, r.quiet_ratio - f.set.objective.clearance);
  }
  std::vector<double> sorted = scores;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  const std::size_t tail = static_cast<std::size_t>(
      std::ceil(f.set.objective.tail_fraction * static_cast<double>(sorted.size())));
  double mean = 0, tail_mean = 0;
  for (double v : scores) mean += v / static_cast<double>(scores.size());
  for (std::size_t i = 0; i < tail; ++i) tail_mean += sorted[i] / static_cast<double>(tail);
  const double w = f.set.objective.tail_weight, P = f.set.objective.penalty;
  EXPECT_EQ(s.violations, violations);
  EXPECT_NEAR(s.objective,
              P * violations + 10 * P * excess + 1000 * fa_time + (1 - w) * mean + w * tail_mean,
              1e-9 * std::max(1.0, s.objective));
  EXPECT_GT(s.events, 0);
}

TEST(Objective, ALateDetectionCostsItsLatenessOverTheDeadline) {
  const Fixture& f = fixture();
  ThreadPool pool(2);
  ObserverConfig c = f.start;
  const Eigen::VectorXd margin = Eigen::Vector3d(1.2, 1.3, 1.4);
  Evaluator plain(f.tuning, f.set.objective, f.set.scoring, pool);
  const SetScore s0 = plain.score_calibrated(c, margin);
  EXPECT_FALSE(s0.deadlines);
  EXPECT_EQ(s0.late, 0);
  // The median detection delay as every fault run's deadline: about half
  // the events are late, some by more than the deadline itself (capped at 1).
  std::vector<double> delays;
  for (const RunScore& r : s0.per_run)
    for (const FaultEvent& e : r.evaluation.events)
      if (e.detection_delay >= 0) delays.push_back(e.detection_delay);
  ASSERT_GE(delays.size(), 4u);
  std::nth_element(delays.begin(), delays.begin() + static_cast<long>(delays.size() / 2),
                   delays.end());
  const double d = delays[delays.size() / 2];
  std::vector<TuningRun> runs = f.tuning;
  for (TuningRun& r : runs)
    if (!r.fault_free) r.deadline = d;
  Evaluator timed(runs, f.set.objective, f.set.scoring, pool);
  ObserverConfig c1 = f.start;
  const SetScore s1 = timed.score_calibrated(c1, margin);
  EXPECT_EQ(c1.threshold, c.threshold);
  int late = 0;
  double lateness = 0;
  for (const RunScore& r : s0.per_run)
    for (const FaultEvent& e : r.evaluation.events)
      if (e.detection_delay > d) ++late, lateness += std::min(1.0, (e.detection_delay - d) / d);
  EXPECT_TRUE(s1.deadlines);
  EXPECT_GT(late, 0);
  EXPECT_EQ(s1.late, late);
  EXPECT_NEAR(s1.lateness, lateness, 1e-12);
  // Everything else is the same: J grows by P per unit of lateness.
  EXPECT_EQ(s1.violations, s0.violations);
  EXPECT_EQ(s1.mean_delay, s0.mean_delay);
  EXPECT_NEAR(s1.objective - s0.objective, f.set.objective.penalty * lateness, 1e-9 * s1.objective);
  // A deadline no event misses changes nothing, to the bit.
  for (TuningRun& r : runs)
    if (!r.fault_free) r.deadline = 10.0;
  Evaluator loose(runs, f.set.objective, f.set.scoring, pool);
  ObserverConfig c2 = f.start;
  const SetScore s2 = loose.score_calibrated(c2, margin);
  EXPECT_EQ(s2.late, 0);
  EXPECT_EQ(s2.objective, s0.objective);
}

TEST(Objective, QuietRatioIsThePeakOverTheThresholdOutsideFaults) {
  const Fixture& f = fixture();
  ThreadPool pool(1);
  Evaluator ev(f.tuning, f.set.objective, f.set.scoring, pool);
  ObserverConfig c = f.start;
  const SetScore s = ev.score_calibrated(c, Eigen::Vector3d(1.25, 1.25, 1.25));
  // The set has one fault-free run: it sets every joint's peak, so its ratio
  // is exactly 1/margin; the fault runs' quiet stretches give other values.
  int fault_free = 0;
  for (const auto& r : s.per_run) {
    if (!r.fault_free) continue;
    ++fault_free;
    EXPECT_NEAR(r.quiet_ratio, 1.0 / 1.25, 1e-12) << r.name;
  }
  EXPECT_EQ(fault_free, 1);
  EXPECT_GE(s.quiet_ratio, 1.0 / 1.25 - 1e-12);
}

TEST(Objective, SustainedPeakIsTheLargestValueHeldForDSamples) {
  // Oracle: the naive max over windows of the window minimum.
  Rng rng(3);
  Eigen::VectorXd x(400);
  for (long k = 0; k < x.size(); ++k) x(k) = std::abs(rng.normal());
  std::vector<char> use(400, 1);
  for (long k = 100; k < 130; ++k) use[static_cast<std::size_t>(k)] = 0;
  for (int d : {1, 2, 3, 7, 20}) {
    double naive = 0;
    for (long k = 0; k + d <= x.size(); ++k) {
      bool ok = true;
      double lo = 1e300;
      for (long i = k; i < k + d; ++i) {
        ok = ok && use[static_cast<std::size_t>(i)];
        lo = std::min(lo, x(i));
      }
      if (ok) naive = std::max(naive, lo);
    }
    EXPECT_EQ(sustained_peak(x, use, d), naive) << "d = " << d;
  }
  EXPECT_EQ(sustained_peak(x, std::vector<char>(400, 0), 1), 0.0);
}

// --- the optimiser ---------------------------------------------------------------

TuneResult run_tune(const Fixture& f, int threads, int evals, std::uint64_t seed,
                    std::function<bool()> stop = {}, const TuneReplay* replay = nullptr,
                    const std::function<void(TuneOptions&)>& more = {}) {
  ThreadPool pool(threads);
  Evaluator ev(f.tuning, f.set.objective, f.set.scoring, pool);
  TuneOptions o;
  o.max_evals = evals;
  o.seed = seed;
  o.stop = std::move(stop);
  o.replay = replay;
  if (more) more(o);
  return tune(f.start, Eigen::Vector3d::Constant(1.2), noise_acceleration(comau_model()),
              f.set.bounds, ev, o);
}

TEST(Tuner, ZeroEvaluationsGiveTheRuleBasedStart) {
  const Fixture& f = fixture();
  const TuneResult r = run_tune(f, 2, 0, 1);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_EQ(r.best.lambda, f.start.lambda);
  EXPECT_EQ(r.best.alpha, f.start.alpha);
  EXPECT_EQ(r.best.p, f.start.p);
  EXPECT_EQ(r.best.a, f.start.a);
  EXPECT_EQ(r.best.debounce, f.start.debounce);
  std::vector<JointLog> quiet;
  for (const auto& run : f.tuning)
    if (run.fault_free) quiet.push_back(run.log);
  ObserverConfig exported = f.start;
  calibrate_thresholds(exported, quiet, 1.2, f.set.scoring.warmup);
  EXPECT_EQ(r.best.threshold, exported.threshold) << "not what export writes";
}

TEST(Tuner, SameResultWithOneOrTwoThreadsAndFromTheSameSeed) {
  const Fixture& f = fixture();
  const TuneResult a = run_tune(f, 1, 60, 5), b = run_tune(f, 2, 60, 5), c = run_tune(f, 2, 60, 5);
  EXPECT_EQ(a.history, b.history);
  EXPECT_EQ(b.history, c.history);
  EXPECT_EQ(a.best.alpha, b.best.alpha);
  EXPECT_EQ(a.best.lambda, b.best.lambda);
  EXPECT_EQ(a.best.threshold, b.best.threshold);
  EXPECT_EQ(a.best.debounce, b.best.debounce);
  const TuneResult d = run_tune(f, 2, 60, 6);
  EXPECT_NE(a.history, d.history) << "the seed does not reach the global phase";
}

// A stop (a signal in `hosmo tune`) ends the search where it is asked: the
// evaluations up to it are the whole search's first ones, and the result is
// the best of them, scored as the whole search scores its optimum.
TEST(Tuner, AStopKeepsTheBestOfTheEvaluationsMadeSoFar) {
  const Fixture& f = fixture();
  const TuneResult whole = run_tune(f, 2, 60, 5);
  ASSERT_EQ(whole.history.size(), 60u);
  ASSERT_FALSE(whole.stopped);
  // 60 evaluations: the start, 36 global (GN_CRS2_LM), 23 local (LN_SBPLX).
  // K = 20 stops the global phase; K = 45 the local one.
  for (const int k : {20, 45}) {
    int asked = 0;
    const TuneResult r = run_tune(f, 2, 60, 5, [&] { return ++asked > k; });
    EXPECT_TRUE(r.stopped);
    ASSERT_EQ(r.evaluations, k);
    // Asked before the search and after each evaluation, never again after
    // it said stop: every MPI rank asks the same number of times.
    EXPECT_EQ(asked, k + 1);
    EXPECT_EQ(r.history, std::vector<double>(whole.history.begin(), whole.history.begin() + k));
    const double best = *std::min_element(r.history.begin(), r.history.end());
    ASSERT_LT(best, r.start_score.objective) << "K too small to leave the start";
    EXPECT_EQ(r.best_score.objective, best);
    EXPECT_EQ(r.algorithm,
              k == 20 ? "GN_CRS2_LM (19) + LN_SBPLX (0)" : "GN_CRS2_LM (36) + LN_SBPLX (8)");
  }
  // Asked to stop before the search: the calibrated start, no evaluation.
  const TuneResult none = run_tune(f, 2, 60, 5, [] { return true; });
  EXPECT_TRUE(none.stopped);
  EXPECT_EQ(none.evaluations, 0);
  EXPECT_TRUE(none.history.empty());
  EXPECT_EQ(none.best.threshold, whole.start.threshold);
  EXPECT_EQ(none.best_score.objective, whole.start_score.objective);
  // A stop never asked for changes nothing.
  const TuneResult never = run_tune(f, 2, 60, 5, [] { return false; });
  EXPECT_FALSE(never.stopped);
  EXPECT_EQ(never.history, whole.history);
  EXPECT_EQ(never.best.threshold, whole.best.threshold);
}

/// The first k evaluations of `r` as a stopped tune's --history holds them
/// (row 0 on line 4 of "h.csv").
TuneReplay replay_of(const TuneResult& r, int k) {
  TuneReplay h;
  h.source = "h.csv";
  h.first_line = 4;
  h.variables = r.coordinates;
  h.start = r.start_score.objective;
  h.start_x = r.start_x;
  h.objective.assign(r.history.begin(), r.history.begin() + k);
  h.x.assign(r.history_x.begin(), r.history_x.begin() + k);
  return h;
}

// tune --resume: a search given back a stopped one's evaluations asks for the
// same points, continues as the uninterrupted search, and evaluates only
// what the history does not hold.
TEST(Tuner, AResumedSearchIsTheUninterruptedOne) {
  const Fixture& f = fixture();
  const TuneResult whole = run_tune(f, 2, 60, 5);
  ASSERT_EQ(whole.history_x.size(), 60u);
  ASSERT_EQ(whole.start_x.size(), whole.coordinates.size());
  ASSERT_EQ(whole.replayed, 0);
  // K = 0 (row 0 alone), in the global phase, in the local one, all of it.
  for (const int k : {0, 1, 20, 45, 60}) {
    const TuneReplay h = replay_of(whole, k);
    const TuneResult r = run_tune(f, 2, 60, 5, {}, &h);
    EXPECT_EQ(r.replayed, k);
    EXPECT_EQ(r.evaluations, 60);
    EXPECT_EQ(r.history, whole.history) << k;
    EXPECT_EQ(r.history_x, whole.history_x) << k;
    EXPECT_EQ(r.algorithm, whole.algorithm);
    EXPECT_EQ(r.best.threshold, whole.best.threshold);
    EXPECT_EQ(r.best.alpha, whole.best.alpha);
    EXPECT_EQ(r.best_score.objective, whole.best_score.objective);
  }
  // Given back, not evaluated again: a row's objective, changed, is what the
  // search sees there (and so it takes that row's point as its best).
  {
    TuneReplay h = replay_of(whole, 20);
    h.objective[10] = 1e-3;
    const TuneResult r = run_tune(f, 2, 60, 5, {}, &h);
    EXPECT_EQ(r.replayed, 20);
    EXPECT_EQ(r.history[10], 1e-3);
    EXPECT_EQ(r.history_x[10], whole.history_x[10]);
  }
  // A history of another tune is refused where it parts from this one.
  auto refused = [&](const TuneReplay& h, std::uint64_t seed, const std::string& where) {
    try {
      (void)run_tune(f, 2, 60, seed, {}, &h);
      ADD_FAILURE() << "not refused: " << where;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  };
  // Another seed: CRS2's first point is the start (evaluation 2), its next
  // a random one (evaluation 3, on row 3, line 4 + 3).
  ASSERT_EQ(whole.history_x[1], whole.start_x);
  refused(replay_of(whole, 20), 6,
          "h.csv:7: field '" + whole.coordinates[0] + "': evaluation 3 of this tune is at ");
  TuneReplay other_start = replay_of(whole, 20);
  other_start.start *= 1.5;
  refused(other_start, 5, "h.csv:4: field 'objective': row 0 (the rule-based start) has J ");
  TuneReplay other_x0 = replay_of(whole, 20);
  other_x0.start_x[0] += 1e-9;
  refused(other_x0, 5,
          "h.csv:4: field '" + whole.coordinates[0] + "': row 0 (the rule-based start) is at ");
  TuneReplay other_variables = replay_of(whole, 20);
  other_variables.variables.back() = "debounce_x";
  refused(other_variables, 5, "h.csv:3: the history's decision variables (");
}

// tune --also-local: the main search is the default one, evaluation for
// evaluation, and the local search from the start that follows it is the
// search of --global none, bit for bit (its two oracles: the same tune
// without the option, and with --global none).
TEST(Tuner, AlsoLocalAddsTheSearchOfGlobalNoneAndLeavesTheMainOne) {
  const Fixture& f = fixture();
  auto also = [](TuneOptions& o) { o.also_local = true; };
  auto none = [](TuneOptions& o) { o.global_algorithm = "none"; };
  const TuneResult main = run_tune(f, 2, 60, 5);
  const TuneResult local = run_tune(f, 2, 60, 5, {}, nullptr, none);
  const TuneResult both = run_tune(f, 2, 60, 5, {}, nullptr, also);
  ASSERT_FALSE(main.has_local);
  ASSERT_TRUE(both.has_local);
  ASSERT_EQ(local.history.size(), 60u);
  EXPECT_EQ(both.evaluations, 119);
  EXPECT_EQ(both.local_evaluations, 59);
  ASSERT_EQ(both.history.size(), 119u);
  // Rows 1..60 are the default search's, rows 61..119 --global none's 2..60
  // (its row 1 is the start's robust evaluation, which both share).
  EXPECT_EQ(std::vector<double>(both.history.begin(), both.history.begin() + 60), main.history);
  EXPECT_EQ(std::vector<double>(both.history.begin() + 60, both.history.end()),
            std::vector<double>(local.history.begin() + 1, local.history.end()));
  EXPECT_EQ(std::vector<std::vector<double>>(both.history_x.begin() + 60, both.history_x.end()),
            std::vector<std::vector<double>>(local.history_x.begin() + 1, local.history_x.end()));
  EXPECT_EQ(both.algorithm, main.algorithm + "; LN_SBPLX from the start (59)");
  EXPECT_EQ(local.algorithm, "none (0) + LN_SBPLX (59)");
  // The main optimum is the default one; the local one --global none's.
  EXPECT_EQ(both.best.alpha, main.best.alpha);
  EXPECT_EQ(both.best.lambda, main.best.lambda);
  EXPECT_EQ(both.best.threshold, main.best.threshold);
  EXPECT_EQ(both.best_score.objective, main.best_score.objective);
  EXPECT_EQ(both.best_margin, main.best_margin);
  EXPECT_EQ(both.local.alpha, local.best.alpha);
  EXPECT_EQ(both.local.lambda, local.best.lambda);
  EXPECT_EQ(both.local.a, local.best.a);
  EXPECT_EQ(both.local.p, local.best.p);
  EXPECT_EQ(both.local.debounce, local.best.debounce);
  EXPECT_EQ(both.local.threshold, local.best.threshold);
  EXPECT_EQ(both.local_score.objective, local.best_score.objective);
  EXPECT_EQ(both.local_margin, local.best_margin);
  ASSERT_LT(local.best_score.objective, local.start_score.objective)
      << "the local search found nothing: the comparison above shows little";
  EXPECT_NE(both.local.alpha, both.best.alpha) << "the two searches met: nothing is compared";
  // A stop in the local search keeps the best of its evaluations so far, and
  // a resume from there is the uninterrupted tune.
  int asked = 0;
  const TuneResult stopped = run_tune(
      f, 2, 60, 5, [&] { return ++asked > 90; }, nullptr, also);
  EXPECT_TRUE(stopped.stopped);
  ASSERT_EQ(stopped.evaluations, 90);
  EXPECT_EQ(stopped.local_evaluations, 30);
  EXPECT_EQ(stopped.history, std::vector<double>(both.history.begin(), both.history.begin() + 90));
  const double local_best =
      std::min({*std::min_element(stopped.history.begin() + 60, stopped.history.end()),
                stopped.history.front(), stopped.start_score.objective});
  EXPECT_EQ(stopped.best_score.objective, both.best_score.objective);
  ASSERT_LT(local_best, stopped.start_score.objective)
      << "the fixture's local search no longer improves on the start within 30 evaluations";
  EXPECT_EQ(stopped.local_score.objective, local_best);
  EXPECT_FALSE(stopped.local_is_start);
  // A stop right after the main search: the local search never ran, and its
  // candidate is the start or the start's robust evaluation (history row 1),
  // the one point it shares with the main search.
  asked = 0;
  const TuneResult before_local = run_tune(
      f, 2, 60, 5, [&] { return ++asked > 60; }, nullptr, also);
  ASSERT_EQ(before_local.evaluations, 60);
  EXPECT_EQ(before_local.local_evaluations, 0);
  EXPECT_FALSE(before_local.best_is_start);
  // On this fixture row 1 is below the start, so the candidate is row 1's
  // config (its robust thresholds), not the start: the flag must say so.
  ASSERT_LT(before_local.history.front(), before_local.start_score.objective)
      << "the fixture's robust start evaluation is no longer below the start";
  EXPECT_FALSE(before_local.local_is_start);
  EXPECT_EQ(before_local.local_score.objective, before_local.history.front());
  EXPECT_NE(before_local.local.threshold, before_local.start.threshold);
  // The candidate is the start itself when neither the local search (here
  // stopped before it ran) nor row 1 is below the start: row 1 given back
  // above it (a replayed row's objective is what the search sees there).
  // It is the start bit for bit, so that a hold-out reuses the start's score.
  {
    TuneReplay h = replay_of(main, 60);
    h.objective[0] = 2 * main.start_score.objective;
    asked = 0;
    const TuneResult r = run_tune(
        f, 2, 60, 5, [&] { return ++asked > 60; }, &h, also);
    ASSERT_EQ(r.evaluations, 60);
    EXPECT_EQ(r.replayed, 60);
    EXPECT_EQ(r.local_evaluations, 0);
    EXPECT_TRUE(r.has_local);
    EXPECT_TRUE(r.local_is_start);
    EXPECT_EQ(r.local.threshold, r.start.threshold);
    EXPECT_EQ(r.local.alpha, r.start.alpha);
    EXPECT_EQ(r.local.lambda, r.start.lambda);
    EXPECT_EQ(r.local_score.objective, r.start_score.objective);
    EXPECT_EQ(r.local_margin, Eigen::VectorXd(Eigen::Vector3d::Constant(1.2)));
    // The main search's best is untouched: row 1 was not its best.
    EXPECT_FALSE(r.best_is_start);
    EXPECT_EQ(r.best_score.objective, main.best_score.objective);
  }
  // The flags say whether a config is the start, for a hold-out to reuse its score.
  EXPECT_FALSE(both.best_is_start);
  EXPECT_FALSE(both.local_is_start);
  EXPECT_NE(both.local.threshold, both.start.threshold);
  const TuneResult none_run = run_tune(f, 2, 0, 5);
  EXPECT_TRUE(none_run.best_is_start);
  EXPECT_EQ(none_run.best.threshold, none_run.start.threshold);
  // So is a resume from a finished plain tune's history: its 60 evaluations
  // are the default search's, and the local search follows.
  for (const auto& [given, rows] : {std::pair{&stopped, 90}, {&main, 60}}) {
    const TuneReplay h = replay_of(*given, rows);
    const TuneResult resumed = run_tune(f, 2, 60, 5, {}, &h, also);
    EXPECT_EQ(resumed.replayed, rows);
    EXPECT_EQ(resumed.history, both.history) << rows;
    EXPECT_EQ(resumed.local.alpha, both.local.alpha) << rows;
    EXPECT_EQ(resumed.local_score.objective, both.local_score.objective) << rows;
  }
  // Without a global phase there is nothing beside which to run it.
  EXPECT_THROW((void)run_tune(f, 2, 60, 5, {}, nullptr,
                              [](TuneOptions& o) {
                                o.also_local = true;
                                o.global_algorithm = "none";
                              }),
               InputError);
}

TEST(Tuner, DecisionSpaceRoundTripsTheStartAndRespectsTheBounds) {
  const Fixture& f = fixture();
  for (ObserverKind kind :
       {ObserverKind::super_twisting, ObserverKind::sub_optimal, ObserverKind::momentum}) {
    const ObserverConfig s = rule_based_config(comau_model(), kind, Discretization::implicit, 0.25);
    const DecisionSpace space(s, Eigen::Vector3d::Constant(1.2), noise_acceleration(comau_model()),
                              f.set.bounds);
    Eigen::VectorXd margin;
    const ObserverConfig back = space.apply(space.start(), margin);
    EXPECT_TRUE(back.lambda.isApprox(s.lambda, 1e-12));
    EXPECT_TRUE(back.alpha.isApprox(s.alpha, 1e-12));
    EXPECT_TRUE(back.gain.isApprox(s.gain, 1e-12));
    EXPECT_TRUE(back.momentum_gain.isApprox(s.momentum_gain, 1e-12));
    EXPECT_TRUE(margin.isZero()) << "the start has no threshold headroom";
    // Every corner of the box is a valid config.
    for (const auto& corner : {space.lower(), space.upper()}) {
      ObserverConfig c = space.apply(corner, margin);
      c.threshold.setOnes();
      std::string err;
      EXPECT_TRUE(c.is_valid(&err)) << observer_kind_name(kind) << ": " << err;
      EXPECT_TRUE((c.a.array() < 0.2).all());
      if (kind == ObserverKind::super_twisting) {
        EXPECT_TRUE((c.alpha.array() >= noise_acceleration(comau_model()).array() - 1e-12).all());
      }
    }
  }
}

TEST(Tuner, ImprovesOnTheTuningSetAndOnTheHoldOut) {
  const Fixture& f = fixture();
  const TuneResult r = run_tune(f, 2, 250, 1);
  EXPECT_LT(r.best_score.objective, 0.95 * r.start_score.objective);
  EXPECT_LT(r.best_score.mean_delay, 0.9 * r.start_score.mean_delay);
  EXPECT_EQ(r.best_score.violations, 0);
  EXPECT_EQ(r.evaluations, 250);
  ASSERT_EQ(r.history.size(), 250u);
  // Runs the tuner has never seen: another plant and noise seed, other onsets.
  ThreadPool pool(2);
  Evaluator hold(f.holdout, f.set.objective, f.set.scoring, pool);
  const SetScore s0 = hold.score(r.start), s1 = hold.score(r.best);
  EXPECT_EQ(s1.violations, 0);
  EXPECT_EQ(s1.missed, 0);
  EXPECT_EQ(s1.not_isolated, 0);
  EXPECT_LT(s1.mean_delay, 0.9 * s0.mean_delay);
}

// ---- decision kinds (issue 13) -------------------------------------------

/// f.start with decision `kind`, calibrated (margin 1.2) on the fixture's
/// fault-free tuning runs.
ObserverConfig calibrated_decision(const Fixture& f, DecisionKind kind) {
  ObserverConfig c = f.start;
  start_decision(c, kind, comau_model());
  std::vector<JointLog> quiet;
  for (const auto& r : f.tuning)
    if (r.fault_free) quiet.push_back(r.log);
  calibrate_thresholds(c, quiet, 1.2, f.set.scoring.warmup);
  std::string err;
  EXPECT_TRUE(c.is_valid(&err)) << err;
  return c;
}

TEST(Decision, OfflineAlarmsAreTheRuntimeAlarmsForEveryKind) {
  const Fixture& f = fixture();
  for (DecisionKind k : {DecisionKind::threshold, DecisionKind::adaptive, DecisionKind::motion,
                         DecisionKind::cusum}) {
    ObserverConfig c = calibrated_decision(f, k);
    c.debounce = 2;
    c.hold = 3;
    for (const TuningRun& r : f.tuning) {
      const Diagnosis d = replay(c, r.log);
      Eigen::MatrixXd est, T;
      std::vector<long> resets;
      DecisionTrace trace;
      replay_estimates(c, r.log, est, resets, &trace);
      ASSERT_EQ(est, d.fault_estimate) << r.name;
      decision_thresholds(c, trace, est.cols(), T);
      Eigen::MatrixXi alarm;
      const bool profile = k == DecisionKind::adaptive || k == DecisionKind::motion;
      alarms_from_estimate(est, c, profile ? &T : nullptr, resets, alarm);
      ASSERT_EQ(alarm, d.alarm) << r.name << " " << decision_kind_name(k);
    }
  }
}

// T_i(t) = T0_i + c_i sqrt(σ²_i + φ_i Cov φ_iᵀ) at the runtime's own state
// (measured q, filtered velocity and acceleration estimates), with φ_i built
// independently: column j of Φ is the inverse dynamics of the model whose θ
// is the unit vector e_j (the model is linear in θ).
TEST(Decision, AdaptiveThresholdIsTheClosedFormAtSampledStates) {
  const Fixture& f = fixture();
  const ObserverConfig c = calibrated_decision(f, DecisionKind::adaptive);
  const JointLog& log = f.tuning.front().log;
  const RobotDescription& robot = c.robot;
  const long P = robot.parameters.size();
  Diagnoser<3> dg(c);
  dg.reset(log.q.col(0));
  int checked = 0;
  for (long k = 0; k < log.samples(); ++k) {
    (void)dg.step(log.q.col(k), log.tau.col(k));
    if (k % 397 != 200) continue;
    const Eigen::Vector3d q = log.q.col(k), v = dg.velocity(), a = dg.acceleration();
    Eigen::MatrixXd phi(3, P);
    for (long j = 0; j < P; ++j)
      phi.col(j) =
          ModelFactory<PlanarArm<double, 3>>::make(robot, Eigen::VectorXd::Unit(P, j), robot.extras)
              .inverse_dynamics(q, v, a);
    for (int i = 0; i < 3; ++i) {
      const double s2 = c.decision.noise_variance(i) +
                        phi.row(i).dot(c.decision.covariance * phi.row(i).transpose());
      const double want = c.decision.t0(i) + c.decision.c(i) * std::sqrt(s2);
      EXPECT_NEAR(dg.threshold()(i), want, 1e-9 * want) << "sample " << k << " joint " << i + 1;
    }
    ++checked;
  }
  EXPECT_GE(checked, 5);
  // The threshold follows the motion: it is not a constant.
  EXPECT_GT(c.decision.c.minCoeff(), 0.0);
}

// The fixture's model has no Coulomb columns and its plants have Coulomb
// friction.  The threshold kinds hold on an unseen fault-free run; the
// CUSUM does not: at each velocity reversal the unmodelled friction steps
// the residual by about 1.6 T, which it sums as it would a fault
// (docs/observers.md; identify's default --extras auto models the friction).
TEST(Decision, CalibratedKindsAreNeverCrossedOnFaultFreeRunsTheyWereNotCalibratedOn) {
  const Fixture& f = fixture();
  for (DecisionKind k : {DecisionKind::threshold, DecisionKind::adaptive, DecisionKind::motion}) {
    const ObserverConfig c = calibrated_decision(f, k);
    for (const TuningRun& r : f.holdout) {
      if (!r.fault_free) continue;
      const Diagnosis d = replay(c, r.log);
      for (long s = 0; s < d.t.size(); ++s) {
        if (d.t(s) - d.t(0) < f.set.scoring.warmup) continue;
        EXPECT_EQ(d.alarm.col(s).sum(), 0)
            << decision_kind_name(k) << " alarm on " << r.name << " at t = " << d.t(s);
      }
    }
  }
}

TEST(Decision, TheTunerScoresEveryKindAndKeepsItsShape) {
  const Fixture& f = fixture();
  ThreadPool pool(2);
  Evaluator ev(f.tuning, f.set.objective, f.set.scoring, pool);
  for (DecisionKind k : {DecisionKind::adaptive, DecisionKind::motion, DecisionKind::cusum}) {
    ObserverConfig start = f.start;
    start_decision(start, k, comau_model());
    TuneOptions o;
    o.max_evals = 12;
    o.global_algorithm = "none";
    const TuneResult r = tune(start, Eigen::Vector3d::Constant(1.2),
                              noise_acceleration(comau_model()), f.set.bounds, ev, o);
    EXPECT_EQ(r.best.decision.kind, k);
    std::string err;
    EXPECT_TRUE(r.best.is_valid(&err)) << err;
    EXPECT_LE(r.best_score.objective, r.start_score.objective);
    // The score of the config as written is its own (score(), no calibration).
    const SetScore again = ev.score(r.best);
    EXPECT_EQ(again.false_alarms, r.best_score.false_alarms) << decision_kind_name(k);
    EXPECT_EQ(again.missed, r.best_score.missed) << decision_kind_name(k);
    EXPECT_NEAR(again.objective, r.best_score.objective, 1e-9 * r.best_score.objective + 1e-9)
        << decision_kind_name(k);
  }
}

}  // namespace

// --- distributed scoring (communicator.hpp) ---------------------------------------

/// Ranks as threads of one process: every collective meets at a barrier.
/// The Evaluator's distributed path without MPI (and so under the
/// sanitizers); tests/campaign.sh runs the same code over Open MPI.
class ThreadRanks {
 public:
  explicit ThreadRanks(int size) : size_(size), slots_(static_cast<std::size_t>(size)) {}
  std::vector<std::string> exchange(int rank, const std::string& bytes) {
    std::unique_lock<std::mutex> lock(m_);
    slots_[static_cast<std::size_t>(rank)] = bytes;
    const long gen = generation_;
    if (++arrived_ == size_) {
      result_ = slots_;
      arrived_ = 0;
      ++generation_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return generation_ != gen; });
    }
    return result_;
  }
  [[nodiscard]] int size() const { return size_; }
  std::atomic<int> collectives{0};

 private:
  int size_;
  std::mutex m_;
  std::condition_variable cv_;
  int arrived_ = 0;
  long generation_ = 0;
  std::vector<std::string> slots_, result_;
};

class ThreadCommunicator final : public Communicator {
 public:
  ThreadCommunicator(ThreadRanks& r, int rank) : r_(r), rank_(rank) {}
  [[nodiscard]] int rank() const noexcept override { return rank_; }
  [[nodiscard]] int size() const noexcept override { return r_.size(); }
  void max(Eigen::VectorXd& v) override {
    ++r_.collectives;
    std::string b(reinterpret_cast<const char*>(v.data()),
                  static_cast<std::size_t>(v.size()) * sizeof(double));
    for (const std::string& o : r_.exchange(rank_, b)) {
      Eigen::VectorXd w(v.size());
      std::memcpy(w.data(), o.data(), o.size());
      v = v.cwiseMax(w);
    }
  }
  std::vector<std::string> all_gather(const std::string& bytes) override {
    ++r_.collectives;
    return r_.exchange(rank_, bytes);
  }
  void broadcast(std::string& bytes) override { bytes = r_.exchange(rank_, bytes).front(); }
  std::unique_ptr<Communicator> split(int) override {
    throw std::logic_error("not used by the Evaluator");
  }

 private:
  ThreadRanks& r_;
  int rank_;
};

/// Runs `body(comm, r)` for every rank r of `world`, each on its own thread
/// with its ThreadCommunicator, and waits for all of them.
template <class Body>
void on_thread_ranks(ThreadRanks& world, Body body) {
  std::vector<std::thread> threads;
  for (int r = 0; r < world.size(); ++r)
    threads.emplace_back([&world, &body, r] {
      ThreadCommunicator comm(world, r);
      body(comm, r);
    });
  for (auto& t : threads) t.join();
}

TEST(Distributed, OwnedRunsCoverEveryRunOnceAndBalanceTheCost) {
  const std::vector<long> cost = {100, 100, 50, 50, 50, 50, 10, 300};
  for (int ranks : {1, 2, 3, 8, 11}) {
    std::vector<int> seen(cost.size(), 0);
    std::vector<long> load(static_cast<std::size_t>(ranks), 0);
    for (int r = 0; r < ranks; ++r)
      for (long i : owned_runs(cost, r, ranks)) {
        ++seen[static_cast<std::size_t>(i)];
        load[static_cast<std::size_t>(r)] += cost[static_cast<std::size_t>(i)];
      }
    for (int s : seen) EXPECT_EQ(s, 1) << ranks << " ranks";
    if (ranks == 2) {
      // Greedy longest-first: 300 | 100 100 ... the loads differ by at most the smallest cost.
      EXPECT_LE(std::abs(load[0] - load[1]), 10);
    }
  }
  // The split worked by hand: longest first, each run to the least-loaded
  // rank (the lower rank on a tie): 300 -> 0; 100, 100, 50, 50 -> 1 (loads
  // 300, 300); 50 (run 4) -> 0; 50 (run 5) -> 1; 10 -> 0 (350, 350).
  EXPECT_EQ(owned_runs(cost, 0, 2), (std::vector<long>{4, 6, 7}));
  EXPECT_EQ(owned_runs(cost, 1, 2), (std::vector<long>{0, 1, 2, 3, 5}));
}

/// SetScore fields bit for bit, with every run's events.
void expect_same_score(const SetScore& a, const SetScore& b, const std::string& what) {
  EXPECT_EQ(a.objective, b.objective) << what;
  EXPECT_EQ(a.violations, b.violations) << what;
  EXPECT_EQ(a.quiet_ratio, b.quiet_ratio) << what;
  EXPECT_EQ(a.clearance_excess, b.clearance_excess) << what;
  EXPECT_EQ(a.tail_score, b.tail_score) << what;
  EXPECT_EQ(a.thresholds, b.thresholds) << what;
  ASSERT_EQ(a.per_run.size(), b.per_run.size()) << what;
  for (std::size_t i = 0; i < a.per_run.size(); ++i) {
    const RunScore &x = a.per_run[i], &y = b.per_run[i];
    EXPECT_EQ(x.name, y.name) << what;
    EXPECT_EQ(x.quiet_peak, y.quiet_peak) << what << " " << x.name;
    EXPECT_EQ(x.quiet_ratio, y.quiet_ratio) << what << " " << x.name;
    EXPECT_EQ(x.false_alarms, y.false_alarms) << what << " " << x.name;
    EXPECT_EQ(x.evaluation.false_alarm_time, y.evaluation.false_alarm_time) << what;
    ASSERT_EQ(x.evaluation.events.size(), y.evaluation.events.size()) << what;
    for (std::size_t e = 0; e < x.evaluation.events.size(); ++e) {
      EXPECT_EQ(x.evaluation.events[e].detection_delay, y.evaluation.events[e].detection_delay);
      EXPECT_EQ(x.evaluation.events[e].nrmse, y.evaluation.events[e].nrmse);
      EXPECT_EQ(x.evaluation.events[e].isolated, y.evaluation.events[e].isolated);
    }
  }
}

TEST(Distributed, ScoresOverRanksAreTheOneProcessScoresBitForBit) {
  const Fixture& f = fixture();
  std::vector<ObserverConfig> configs;
  for (DecisionKind k :
       {DecisionKind::threshold, DecisionKind::adaptive, DecisionKind::motion, DecisionKind::cusum})
    configs.push_back(calibrated_decision(f, k));
  const Eigen::VectorXd margin = Eigen::Vector3d(1.2, 1.3, 1.1),
                        extra = Eigen::Vector3d(0, 0.2, 0.1);
  auto scores = [&](Evaluator& ev) {
    std::vector<SetScore> out;
    for (const ObserverConfig& c0 : configs) {
      ObserverConfig c = c0;
      out.push_back(ev.score_calibrated(c, margin));
      c = c0;
      out.push_back(ev.score_robust(c, extra, 1.1));
      out.push_back(ev.score(c0));
    }
    return out;
  };
  ThreadPool pool(1);
  Evaluator one(f.tuning, f.set.objective, f.set.scoring, pool);
  const std::vector<SetScore> reference = scores(one);
  for (int ranks : {2, 3}) {
    ThreadRanks world(ranks);
    std::vector<std::vector<SetScore>> got(static_cast<std::size_t>(ranks));
    std::vector<std::size_t> owned(static_cast<std::size_t>(ranks));
    on_thread_ranks(world, [&](Communicator& comm, int r) {
      // Each rank simulates nothing here: it is given every log, and
      // replays only its own runs (the Evaluator's split).
      ThreadPool p(1);
      Evaluator ev(f.tuning, f.set.objective, f.set.scoring, p, comm);
      owned[static_cast<std::size_t>(r)] = ev.owned().size();
      got[static_cast<std::size_t>(r)] = scores(ev);
    });
    std::size_t total = 0;
    for (int r = 0; r < ranks; ++r) {
      total += owned[static_cast<std::size_t>(r)];
      EXPECT_LT(owned[static_cast<std::size_t>(r)], f.tuning.size()) << "rank " << r << " owns all";
      for (std::size_t k = 0; k < reference.size(); ++k)
        expect_same_score(reference[k], got[static_cast<std::size_t>(r)][k],
                          std::to_string(ranks) + " ranks, rank " + std::to_string(r) + ", score " +
                              std::to_string(k));
    }
    EXPECT_EQ(total, f.tuning.size());
    EXPECT_GT(world.collectives.load(), 0);
  }
}

TEST(Distributed, LimitExcursionsAreSharedAsOneProcessHasThem) {
  // Five runs, three of them over a limit (one on two joints); each rank
  // knows only the runs it simulated, and after sharing every rank holds
  // every run's lines, in their order.
  std::vector<TuningRun> full(5);
  for (std::size_t i = 0; i < full.size(); ++i) {
    full[i].name = "tuning/s1/abrupt/j" + std::to_string(i + 1);
    full[i].scenario.name = full[i].name;
  }
  full[0].limit_excursions = {"joint 1: speed 2.5 rad/s at t = 2.6 s, above its limit 1.5 rad/s",
                              "joint 3: position 3.1 rad at t = 4 s, above its range's 2.9 rad"};
  full[3].limit_excursions = {"joint 4: speed 3 rad/s at t = 1 s, above its limit 2 rad/s"};
  full[4].limit_excursions = {"joint 5: position -3 rad at t = 0.5 s, below its range's -2.9 rad"};
  EXPECT_EQ(limit_excursion_lines(full),
            (std::vector<std::string>{"tuning/s1/abrupt/j1: " + full[0].limit_excursions[0],
                                      "tuning/s1/abrupt/j1: " + full[0].limit_excursions[1],
                                      "tuning/s1/abrupt/j4: " + full[3].limit_excursions[0],
                                      "tuning/s1/abrupt/j5: " + full[4].limit_excursions[0]}));
  const std::vector<long> cost = {500, 100, 300, 200, 400};
  for (int ranks : {2, 3}) {
    ThreadRanks world(ranks);
    std::vector<std::vector<TuningRun>> got(static_cast<std::size_t>(ranks));
    on_thread_ranks(world, [&](Communicator& comm, int r) {
      std::vector<TuningRun>& runs = got[static_cast<std::size_t>(r)];
      runs = full;
      const std::vector<long> mine = owned_runs(cost, r, ranks);
      for (long i = 0; i < 5; ++i)
        if (std::find(mine.begin(), mine.end(), i) == mine.end())
          runs[static_cast<std::size_t>(i)].limit_excursions.clear();
      share_limit_excursions(runs, mine, comm);
    });
    for (int r = 0; r < ranks; ++r)
      for (std::size_t i = 0; i < full.size(); ++i)
        EXPECT_EQ(got[static_cast<std::size_t>(r)][i].limit_excursions, full[i].limit_excursions)
            << ranks << " ranks, rank " << r << ", run " << i;
  }
}

TEST(Distributed, RanksThatComputeOtherNumbersAreRefusedOnEveryRank) {
  // The fingerprint is this process's: the same on every call.
  const std::string mine = numerics_fingerprint();
  EXPECT_EQ(mine, numerics_fingerprint());
  EXPECT_NE(mine.find("libm "), std::string::npos) << mine;
  for (const bool differ : {false, true}) {
    ThreadRanks world(3);
    std::vector<std::string> what(3);
    on_thread_ranks(world, [&](Communicator& comm, int r) {
      try {
        check_same_numerics(comm, differ && r == 2 ? "libm 0000" : mine,
                            "host n" + std::to_string(r));
      } catch (const std::runtime_error& e) {
        what[static_cast<std::size_t>(r)] = e.what();
      }
    });
    if (!differ) {
      for (const std::string& w : what) EXPECT_EQ(w, "");
      continue;
    }
    const std::string expected =
        "the MPI ranks would not compute the same numbers: rank 2 (host "
        "n2: libm 0000) differs from rank 0 (host n0: " +
        mine + ")";
    for (const std::string& w : what) {
      EXPECT_EQ(w.substr(0, expected.size()), expected) << w;
      EXPECT_NE(w.find("Run every rank on one CPU type"), std::string::npos) << w;
    }
  }
  // One process: nothing to compare.
  EXPECT_NO_THROW(check_same_numerics(local_communicator(), "anything", "here"));
}

TEST(Distributed, AnErrorOnOneRankIsThrownOnEveryRank) {
  ThreadRanks world(2);
  std::vector<std::string> what(2);
  on_thread_ranks(world, [&](Communicator& comm, int r) {
    try {
      comm.check(r == 1 ? "rank 1's plant diverged" : "");
    } catch (const InputError& e) {
      what[static_cast<std::size_t>(r)] = e.what();
    }
  });
  EXPECT_EQ(what[0], "rank 1's plant diverged");
  EXPECT_EQ(what[1], "rank 1's plant diverged");
}
