/// @file
/// Tuning: observer replay throughput (the inner loop of every evaluation)
/// and one objective evaluation of the default tuning set with 1 and 2
/// threads (the speed-up of the thread pool).
#include <benchmark/benchmark.h>

#include "hosmo/core/dispatch.hpp"
#include "hosmo/diagnosis/diagnosis.hpp"
#include "hosmo/ident/estimate.hpp"
#include "hosmo/ident/preprocess.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/tuning_set.hpp"
#include "hosmo/tune/objective.hpp"
#include "hosmo/tune/run_set.hpp"

namespace {

using namespace hosmo;

std::string source(const std::string& rel) { return std::string(HOSMO_SOURCE_DIR) + "/" + rel; }

/// The COMAU model identified from the bundled excitation, the default set's
/// runs simulated once.
struct Setup {
  ModelFile model;
  TuningSet set;
  std::vector<TuningRun> runs;
  Setup() {
    const RobotDescription robot = load_robot(source("configs/robots/comau_smart3.yaml"));
    const JointLog log = read_log(source("datasets/comau/excitation.csv"), robot);
    const auto names = parameter_names(robot.joints, {});
    const Estimate e = estimate(build_regression(robot, {}, {preprocess(log, {})}), names, {});
    model.robot = robot;
    model.names = names;
    model.values = e.theta;
    model.covariance = e.covariance;
    model.noise_variance = e.noise_variance;
    set = load_tuning_set(source("configs/tuning/comau_default.yaml"));
    runs = expand_group(set, set.tuning, "tuning", model);
    ThreadPool pool(0);
    simulate_runs(runs, pool);
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

void BM_ReplayEstimates(benchmark::State& state) {
  const Setup& s = setup();
  const auto kind = static_cast<ObserverKind>(state.range(0));
  const ObserverConfig c = rule_based_config(s.model, kind, Discretization::implicit, 0.25);
  const JointLog& log = s.runs[5].log;
  Eigen::MatrixXd est;
  std::vector<long> resets;
  for (auto _ : state) {
    replay_estimates(c, log, est, resets);
    benchmark::DoNotOptimize(est.data());
  }
  state.SetItemsProcessed(state.iterations() * log.samples());
  state.SetLabel(observer_kind_name(kind));
}
BENCHMARK(BM_ReplayEstimates)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_TuneEvaluation(benchmark::State& state) {
  const Setup& s = setup();
  ThreadPool pool(static_cast<int>(state.range(0)));
  Evaluator ev(s.runs, s.set.objective, s.set.scoring, pool);
  const ObserverConfig start =
      rule_based_config(s.model, ObserverKind::super_twisting, Discretization::implicit, 0.25);
  const Eigen::VectorXd extra = Eigen::VectorXd::Zero(3);
  for (auto _ : state) {
    ObserverConfig c = start;
    benchmark::DoNotOptimize(ev.score_robust(c, extra, s.set.bounds.margin_lo).objective);
  }
  state.SetItemsProcessed(state.iterations() * ev.samples());
  state.counters["runs"] = static_cast<double>(s.runs.size());
}
BENCHMARK(BM_TuneEvaluation)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
