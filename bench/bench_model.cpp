/// @file
/// Model benchmarks for the 3-link case: B(q), n(q, q̇), inverse and forward
/// dynamics, the regressor.  Inputs cycle through 1024 random states so the
/// compiler cannot hoist the work.
#include <benchmark/benchmark.h>

#include <vector>

#include "hosmo/core/planar_arm.hpp"
#include "states.hpp"

namespace {

using Arm = hosmo::PlanarArm<double, 3>;
using Vec = Arm::Vec;

using States = hosmo::bench::States<Vec>;

Arm comau() {
  hosmo::ArmGeometry<3> g;
  g.length << 0.65, 0.6576, 0.34;
  Eigen::Matrix<double, 9, 1> th;
  th << 0.297, 10.07, 87.91, 57.03, 9.21, 0.316, 66.3, 14.71, 8.29;
  return Arm(g, hosmo::ArmParameters<double, 3>::from_theta(th, {}));
}

void BM_InertiaAndBias(benchmark::State& st) {
  const Arm arm = comau();
  const States s;
  std::size_t i = 0;
  for (auto _ : st) {
    const auto B = arm.inertia(s.q[i & 1023]);
    const auto n = arm.bias(s.q[i & 1023], s.dq[i & 1023]);
    benchmark::DoNotOptimize(B);
    benchmark::DoNotOptimize(n);
    ++i;
  }
}
BENCHMARK(BM_InertiaAndBias);

void BM_InertiaAndBiasShared(benchmark::State& st) {
  const Arm arm = comau();
  const States s;
  Arm::Mat B;
  Vec n;
  std::size_t i = 0;
  for (auto _ : st) {
    arm.inertia_and_bias(s.q[i & 1023], s.dq[i & 1023], B, n);
    benchmark::DoNotOptimize(B.data());
    benchmark::DoNotOptimize(n.data());
    benchmark::ClobberMemory();
    ++i;
  }
}
BENCHMARK(BM_InertiaAndBiasShared);

void BM_InverseDynamics(benchmark::State& st) {
  const Arm arm = comau();
  const States s;
  std::size_t i = 0;
  for (auto _ : st) {
    auto tau = arm.inverse_dynamics(s.q[i & 1023], s.dq[i & 1023], s.ddq[i & 1023]);
    benchmark::DoNotOptimize(tau);
    ++i;
  }
}
BENCHMARK(BM_InverseDynamics);

void BM_ForwardDynamics(benchmark::State& st) {
  const Arm arm = comau();
  const States s;
  std::size_t i = 0;
  for (auto _ : st) {
    auto ddq = arm.forward_dynamics(s.q[i & 1023], s.dq[i & 1023], s.ddq[i & 1023] * 50);
    benchmark::DoNotOptimize(ddq);
    ++i;
  }
}
BENCHMARK(BM_ForwardDynamics);

void BM_Regressor(benchmark::State& st) {
  const Arm arm = comau();
  const States s;
  Arm::Regressor Phi;
  std::size_t i = 0;
  for (auto _ : st) {
    Arm::regressor(arm.geometry(), {}, s.q[i & 1023], s.dq[i & 1023], s.ddq[i & 1023], Phi);
    benchmark::DoNotOptimize(Phi.data());
    benchmark::ClobberMemory();
    ++i;
  }
}
BENCHMARK(BM_Regressor);

}  // namespace
