/// @file
/// 1024 seeded random states (q, q̇, q̈) that the model benchmarks cycle
/// through, so the compiler cannot hoist the work out of the loop.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdlib>
#include <vector>

namespace hosmo::bench {

template <class Vec>
struct States {
  std::vector<Vec> q, dq, ddq;
  States() {
    std::srand(1);
    for (int i = 0; i < 1024; ++i) {
      q.push_back(Vec::Random() * 3);
      dq.push_back(Vec::Random() * 2);
      ddq.push_back(Vec::Random() * 5);
    }
  }
};

/// Times `count` runtime steps one by one over 4096 precomputed inputs
/// (reset where the inputs jump back) and reports mean, p99.9 and max in
/// st's counters; the clock reads add about 20-40 ns to each step.
template <class Dg, class Vec>
void time_steps(benchmark::State& st, Dg& dg, const std::vector<Vec>& q,
                const std::vector<Vec>& tau, std::size_t count) {
  std::vector<double> ns(count);
  for (auto _ : st) {
    for (std::size_t k = 0; k < ns.size(); ++k) {
      if (k % 4096 == 0) dg.reset(q[0]);
      const auto t0 = std::chrono::steady_clock::now();
      const auto s = dg.step(q[k & 4095], tau[k & 4095]);
      const auto t1 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(s);
      ns[k] = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
  }
  double mean = 0;
  for (double v : ns) mean += v / static_cast<double>(ns.size());
  std::sort(ns.begin(), ns.end());
  st.counters["mean_ns"] = mean;
  st.counters["p99.9_ns"] = ns[static_cast<std::size_t>(0.999 * static_cast<double>(ns.size()))];
  st.counters["max_ns"] = ns.back();
}

}  // namespace hosmo::bench
