/// @file
/// Runtime step: Super-Twisting observer + fault estimator for n = 3, mean
/// and worst case (p99.9 and max over 10⁶ timed steps), both discretisations.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "hosmo/core/residual.hpp"
#include "hosmo/core/super_twisting.hpp"

namespace {

using Vec3 = Eigen::Vector3d;

hosmo::PlanarArm<double, 3> comau() {
  hosmo::ArmGeometry<3> g;
  g.length << 0.65, 0.6576, 0.34;
  Eigen::Matrix<double, 9, 1> th;
  th << 0.297, 10.07, 87.91, 57.03, 9.21, 0.316, 66.3, 14.71, 8.29;
  return {g, hosmo::ArmParameters<double, 3>::from_theta(th, {})};
}

void BM_SuperTwistingStep(benchmark::State& st) {
  const auto d =
      st.range(0) ? hosmo::Discretization::implicit : hosmo::Discretization::explicit_euler;
  const Vec3 L(5, 10, 60);
  hosmo::SuperTwistingObserver<3> obs(comau(), 1.5 * L.cwiseSqrt(), 1.1 * L, 1e-3, d);
  hosmo::FaultEstimator<3> fe(hosmo::ResidualSettings<3>{}, 1e-3);
  obs.reset(Vec3(0.3, -0.6, 0.5));
  std::vector<double> ns;
  ns.reserve(1000000);
  double t = 0;
  for (auto _ : st) {
    ns.clear();
    for (int k = 0; k < 1000000; ++k, t += 1e-3) {
      const Vec3 q(0.3 + 0.2 * std::sin(t), -0.6 + 0.2 * std::cos(t), 0.5 + 0.1 * std::sin(2 * t));
      const Vec3 tau(650 + 10 * std::sin(t), 90, 3);
      const auto t0 = std::chrono::steady_clock::now();
      const auto status = obs.step(q, tau);
      fe.step(obs.inertia(), obs.injection());
      const auto t1 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(status);
      benchmark::DoNotOptimize(fe.fault_estimate().data());
      ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
      if (status == hosmo::ObserverStatus::diverged) obs.reset(q);
    }
  }
  double mean = 0;
  for (double v : ns) mean += v / static_cast<double>(ns.size());
  std::sort(ns.begin(), ns.end());
  st.counters["mean_ns"] = mean;
  st.counters["p99.9_ns"] = ns[static_cast<std::size_t>(0.999 * static_cast<double>(ns.size()))];
  st.counters["max_ns"] = ns.back();
}
BENCHMARK(BM_SuperTwistingStep)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("implicit")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
