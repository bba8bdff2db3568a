/// @file
/// `hosmo simulate SCENARIO.yaml --out LOG.csv`: closed-loop run of a scenario.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/output.hpp"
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
      ->check(existing_input());
  sub->add_option("--out,-o", opt->out, "output log (CSV); '-' for standard output")->required();
  sub->add_option("--seed", opt->seed, "override the scenario's seed (noise and plant mismatch)")
      ->transform(whole_number())
      ->check(non_negative_number());
  sub->add_flag("--quiet,-q", opt->quiet, "no summary on stderr");
  sub->callback([&action, opt] {
    action = [opt]() -> int {
      OutputPlan plan;
      plan.input(opt->scenario);
      plan.output(opt->out, "--out");
      plan.check();
      Scenario sc = load_scenario(opt->scenario);
      plan.input(sc.robot.source);
      if (!sc.trajectory.file.empty()) plan.input(sc.trajectory.file);
      plan.check();
      if (opt->seed >= 0) sc.seed = static_cast<std::uint64_t>(opt->seed);
      // A fault the run ends before is most likely a shortened duration.
      for (std::size_t i = 0; i < sc.faults.size(); ++i)
        if (sc.faults[i].start >= sc.duration)
          std::fprintf(stderr,
                       "simulate: warning: %s: faults[%zu] (joint %d) starts at %g s, at or after "
                       "the run's end (duration %g s): it never acts, and the log has no fault "
                       "there\n",
                       opt->scenario.c_str(), i, sc.faults[i].joint + 1, sc.faults[i].start,
                       sc.duration);
      const bool tty = stderr_is_terminal() && !opt->quiet;
      const auto t0 = std::chrono::steady_clock::now();
      const SimulationResult r = simulate(sc, [&](long k, long total) {
        if (tty) std::fprintf(stderr, "\rsimulate: %ld/%ld samples", k, total);
      });
      if (tty) std::fprintf(stderr, "\n");
      for (long k = 0; k < static_cast<long>(r.t.size()); ++k)
        if (!r.q.col(k).allFinite() || (r.q.col(k).array().abs() > 1e4).any() ||
            !r.tau.col(k).allFinite())
          throw std::runtime_error(
              "simulate: " + sc.name +
              ": the closed loop diverged at t = " + std::to_string(r.t(k)) +
              " s (the plant's state is not finite or beyond 1e4 rad); nothing was written. "
              "Check the controller gains, the faults and the noise against the robot");
      write_csv(opt->out, simulation_table(r, sc.log, simulation_comments(sc), sc.seed));
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!opt->quiet)
        std::fprintf(stderr, "simulate: %s: %ld samples (%.1f s simulated) in %.2f s -> %s\n",
                     sc.name.c_str(), static_cast<long>(r.t.size()), sc.duration, secs,
                     opt->out.c_str());
      if (!opt->quiet && r.max_substeps > sc.substeps)
        std::fprintf(stderr,
                     "simulate: the plant's Coulomb friction is stiff against its inertia: "
                     "periods near a velocity reversal took up to %d RK4 sub-steps "
                     "(substeps: %d) to stay stable (docs/simulator.md)\n",
                     r.max_substeps, sc.substeps);
      // Written either way: a run a real arm would have stopped is worth
      // knowing before it is used (a tuning set of such runs scores them).
      const std::vector<std::string> excursions = limit_excursions(sc, r);
      if (!excursions.empty())
        std::fprintf(stderr,
                     "simulate: warning: %s: the motion leaves the robot file's joint limits "
                     "(a real arm would stop); check the gains, the faults and the reference:\n",
                     opt->scenario.c_str());
      for (const std::string& line : excursions) std::fprintf(stderr, "  %s\n", line.c_str());
      return 0;
    };
  });
}

}  // namespace hosmo::cli
