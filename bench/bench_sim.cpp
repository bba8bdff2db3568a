/// @file
/// Simulator throughput: control periods (1 ms, 4 RK4 sub-steps) per second
/// of the COMAU excitation scenario, with faults and sensors on.
#include <benchmark/benchmark.h>

#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"

namespace {

void BM_SimulatePaperSim(benchmark::State& st) {
  hosmo::Scenario sc =
      hosmo::load_scenario(std::string(HOSMO_SOURCE_DIR) + "/configs/scenarios/paper_sim.yaml");
  sc.duration = 10.0;
  long samples = 0;
  for (auto _ : st) {
    const auto r = hosmo::simulate(sc);
    samples += r.t.size();
    benchmark::DoNotOptimize(r.q.data());
  }
  st.SetItemsProcessed(samples);
  st.counters["x_real_time"] = benchmark::Counter(
      static_cast<double>(samples) * sc.robot.sample_time, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatePaperSim)->Unit(benchmark::kMillisecond);

}  // namespace
