/// @file
/// hosmo_bench entry point (Google Benchmark), and the machine's own
/// interruptions, against which the step benchmarks' worst cases are read.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace {

/// The machine, not hosmo: a thread that only reads the clock for 1 s, and
/// every gap between two reads over 5 µs (a timer interrupt, the
/// hypervisor, another process).  interruptions_per_s is the rate at which
/// any code run back to back on this core is stopped; a step of s µs is hit
/// with a probability of about rate · s · 1e-6, so its p99.9 is the
/// interruption's length, not the step's, once rate · s exceeds 1000
/// (docs/benchmarks.md, "The p99.9 here measures this VM").
void BM_MachineInterruptions(benchmark::State& st) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> gaps;  // the first 2^16, for the median
  gaps.reserve(1 << 16);
  double seconds = 0, longest = 0;
  long count = 0;
  for (auto _ : st) {
    gaps.clear();
    count = 0;
    longest = 0;
    const auto t0 = Clock::now();
    auto prev = t0;
    for (;;) {
      const auto t = Clock::now();
      const double us = std::chrono::duration<double, std::micro>(t - prev).count();
      if (us > 5.0) {
        ++count;
        longest = std::max(longest, us);
        if (gaps.size() < gaps.capacity()) gaps.push_back(us);
      }
      prev = t;
      if (t - t0 >= std::chrono::seconds(1)) break;
    }
    seconds = std::chrono::duration<double>(prev - t0).count();
  }
  std::sort(gaps.begin(), gaps.end());
  st.counters["interruptions_per_s"] = static_cast<double>(count) / seconds;
  st.counters["median_us"] = gaps.empty() ? 0.0 : gaps[gaps.size() / 2];
  st.counters["max_us"] = longest;
}
BENCHMARK(BM_MachineInterruptions)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
