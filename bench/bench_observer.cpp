/// @file
/// Runtime step for n = 3: each observer with the fault estimator (eqs. 19,
/// 20).  BM_*Step gives the mean per step (Google Benchmark timing, one step
/// per iteration); BM_*StepWorst times 10⁶ steps one by one and reports the
/// mean, p99.9 and max (the per-step clock read adds about 20-40 ns).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "hosmo/core/diagnoser.hpp"
#include "states.hpp"

namespace {

using Vec3 = Eigen::Vector3d;

hosmo::ObserverConfig config(hosmo::ObserverKind kind, hosmo::Discretization d) {
  hosmo::ObserverConfig c;
  c.robot.joints = 3;
  c.robot.lengths = Vec3(0.65, 0.6576, 0.34);
  c.robot.parameters.resize(9);
  c.robot.parameters << 0.297, 10.07, 87.91, 57.03, 9.21, 0.316, 66.3, 14.71, 8.29;
  c.kind = kind;
  c.discretization = d;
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

/// Inputs precomputed so the loop times the step only.
struct Inputs {
  std::vector<Vec3> q, tau;
  Inputs() {
    for (int k = 0; k < 4096; ++k) {
      const double t = k * 1e-3;
      q.emplace_back(0.3 + 0.2 * std::sin(t), -0.6 + 0.2 * std::cos(t),
                     0.5 + 0.1 * std::sin(2 * t));
      tau.emplace_back(650 + 10 * std::sin(t), 90, 3);
    }
  }
};

void step_mean(benchmark::State& st, const hosmo::ObserverConfig& c) {
  hosmo::Diagnoser<3> dg(c);
  const Inputs in;
  dg.reset(in.q[0]);
  std::size_t k = 0;
  for (auto _ : st) {
    const auto s = dg.step(in.q[k & 4095], in.tau[k & 4095]);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(dg.fault_estimate().data());
    benchmark::DoNotOptimize(dg.alarms().data());
    if (++k % 4096 == 0) dg.reset(in.q[0]);  // the inputs jump back: restart cleanly
  }
}
void step_mean(benchmark::State& st, hosmo::ObserverKind kind, hosmo::Discretization d) {
  step_mean(st, config(kind, d));
}

void step_worst(benchmark::State& st, hosmo::ObserverKind kind, hosmo::Discretization d) {
  hosmo::Diagnoser<3> dg(config(kind, d));
  const Inputs in;
  hosmo::bench::time_steps(st, dg, in.q, in.tau, 1000000);
}

using K = hosmo::ObserverKind;
using D = hosmo::Discretization;
void BM_SuperTwistingStep(benchmark::State& s) { step_mean(s, K::super_twisting, D::implicit); }
void BM_SuperTwistingExplicitStep(benchmark::State& s) {
  step_mean(s, K::super_twisting, D::explicit_euler);
}
void BM_SubOptimalStep(benchmark::State& s) { step_mean(s, K::sub_optimal, D::implicit); }
void BM_MomentumStep(benchmark::State& s) { step_mean(s, K::momentum, D::implicit); }
void BM_SuperTwistingStepWorst(benchmark::State& s) {
  step_worst(s, K::super_twisting, D::implicit);
}
void BM_SubOptimalStepWorst(benchmark::State& s) { step_worst(s, K::sub_optimal, D::implicit); }
void BM_MomentumStepWorst(benchmark::State& s) { step_worst(s, K::momentum, D::implicit); }
/// The Super-Twisting step with each decision kind (docs/observers.md).
void BM_DecisionStep(benchmark::State& st, hosmo::DecisionKind kind) {
  hosmo::ObserverConfig c = config(K::super_twisting, D::implicit);
  hosmo::DecisionConfig& d = c.decision;
  d.kind = kind;
  d.t0 = d.c = d.kv = d.drift = Vec3::Constant(0.5);
  d.ka = Vec3::Constant(0.01);
  d.noise_variance = Vec3::Constant(0.5);
  d.limit = Vec3::Constant(3.0);
  d.covariance = 1e-4 * Eigen::MatrixXd::Identity(9, 9);
  step_mean(st, c);
}
BENCHMARK_CAPTURE(BM_DecisionStep, threshold, hosmo::DecisionKind::threshold);
BENCHMARK_CAPTURE(BM_DecisionStep, adaptive, hosmo::DecisionKind::adaptive);
BENCHMARK_CAPTURE(BM_DecisionStep, motion, hosmo::DecisionKind::motion);
BENCHMARK_CAPTURE(BM_DecisionStep, cusum, hosmo::DecisionKind::cusum);
BENCHMARK(BM_SuperTwistingStep);
BENCHMARK(BM_SuperTwistingExplicitStep);
BENCHMARK(BM_SubOptimalStep);
BENCHMARK(BM_MomentumStep);
BENCHMARK(BM_SuperTwistingStepWorst)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SubOptimalStepWorst)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MomentumStepWorst)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
