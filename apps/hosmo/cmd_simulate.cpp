/// @file
/// `hosmo simulate SCENARIO.yaml --out LOG.csv`: closed-loop run of a scenario.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"

namespace hosmo::cli {

namespace {
struct SimulateOptions {
  std::string scenario;
  std::string out;
  long seed = -1;
  bool quiet = false;
};
}  // namespace

void add_simulate(CLI::App& app, Action& action) {
  auto opt = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Closed-loop run of a scenario file (robot, trajectory, controller, noise, mismatch, "
      "faults); writes a hosmo-log/1 CSV.\n"
      "Example: hosmo simulate configs/scenarios/paper_exp.yaml --out paper_exp.csv");
  sub->add_option("scenario", opt->scenario, "scenario file (hosmo-scenario/1)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out,-o", opt->out, "output log (CSV); '-' for standard output")->required();
  sub->add_option("--seed", opt->seed, "override the scenario's seed (noise and plant mismatch)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--quiet,-q", opt->quiet, "no summary on stderr");
  sub->callback([&action, opt] {
    action = [opt]() -> int {
      Scenario sc = load_scenario(opt->scenario);
      if (opt->seed >= 0) sc.seed = static_cast<std::uint64_t>(opt->seed);
      const bool tty = stderr_is_terminal() && !opt->quiet;
      const auto t0 = std::chrono::steady_clock::now();
      const SimulationResult r = simulate(sc, [&](long k, long total) {
        if (tty) std::fprintf(stderr, "\rsimulate: %ld/%ld samples", k, total);
      });
      if (tty) std::fprintf(stderr, "\n");
      const std::string text = format_csv(simulation_table(r, sc.log, simulation_comments(sc)));
      write_file_atomic(opt->out, text, {opt->scenario});
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!opt->quiet)
        std::fprintf(stderr, "simulate: %s: %ld samples (%.1f s simulated) in %.2f s -> %s\n",
                     sc.name.c_str(), static_cast<long>(r.t.size()), sc.duration, secs,
                     opt->out.c_str());
      return 0;
    };
  });
}

}  // namespace hosmo::cli
