/// @file
/// `hosmo excite`: designs an optimal excitation trajectory.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/number.hpp"
#include "hosmo/ident/excitation.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/scenario.hpp"

namespace hosmo::cli {

void add_excite(CLI::App& app, Action& action) {
  struct Options {
    std::string robot, out, criterion = "condition", extras = "none";
    ExcitationOptions ex;
    std::vector<double> q0, range, vel, acc;
    long seed = 1;
    bool no_torque = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "excite",
      "Designs an optimal excitation trajectory: a finite Fourier series per joint, at rest at its "
      "start and end, minimising cond(Φ) (or maximising log det ΦᵀΦ) within position, velocity, "
      "acceleration and torque limits (NLopt: CRS2, then Subplex, over motions scaled into the "
      "limits).\n"
      "Example: hosmo excite --robot configs/robots/comau_smart3.yaml --out traj.yaml\n"
      "Use it in a scenario with  trajectory: {kind: file, file: traj.yaml}");
  sub->add_option("--robot", o->robot, "robot file")->required()->check(existing_input());
  sub->add_option("--out,-o", o->out, "trajectory file to write (hosmo-trajectory/1)")->required();
  sub->add_option("--harmonics", o->ex.harmonics, "harmonics per joint")
      ->capture_default_str()
      ->transform(whole_number_in(2, 20));
  sub->add_option("--base-frequency", o->ex.base_frequency,
                  "base frequency (Hz); the period is its inverse. From 1e-4 Hz to the "
                  "robot's Nyquist frequency over --harmonics")
      ->capture_default_str()
      ->check(positive_number());
  sub->add_option("--q0", o->q0, "centre of motion per joint (rad); default 0")
      ->check(finite_number());
  sub->add_option("--range", o->range, "max |q - q0| per joint (rad); default 1")
      ->check(positive_number());
  sub->add_option("--velocity-limit", o->vel, "max |dq| per joint (rad/s); default 1.5")
      ->check(positive_number());
  sub->add_option("--acceleration-limit", o->acc, "max |ddq| per joint (rad/s^2); default 5")
      ->check(positive_number());
  sub->add_flag("--no-torque-limits", o->no_torque, "ignore the robot's torque limits");
  sub->add_option("--criterion", o->criterion, "condition | logdet")
      ->capture_default_str()
      ->check(CLI::IsMember({"condition", "logdet"}));
  sub->add_option("--extras", o->extras,
                  "extra regressor columns to excite too: 'none', or a list of "
                  "coulomb,armature,offset (as identify's --extras names them)")
      ->capture_default_str();
  sub->add_option("--max-evals", o->ex.max_evaluations, "NLopt evaluations")
      ->capture_default_str()
      ->transform(whole_number_in(1, 100000000));
  sub->add_option("--seed", o->seed, "seed of the global search")
      ->capture_default_str()
      ->transform(whole_number())
      ->check(non_negative_number());
  sub->add_flag("--quiet,-q", o->quiet, "no summary on stderr");
  sub->callback([&action, o] {
    action = [o]() -> int {
      OutputPlan plan;
      plan.input(o->robot);
      plan.output(o->out, "--out");
      plan.check();
      const RobotDescription robot = load_robot(o->robot);
      const long n = robot.joints;
      auto vec = [&](const std::vector<double>& v, const char* name) -> Eigen::VectorXd {
        if (v.empty()) return {};
        if (static_cast<long>(v.size()) != n)
          throw InputError(std::string("--") + name + ": expected " + std::to_string(n) +
                           " values (one per joint)");
        Eigen::VectorXd e = Eigen::Map<const Eigen::VectorXd>(v.data(), n);
        return e;
      };
      o->ex.q0 = vec(o->q0, "q0");
      o->ex.position_range = vec(o->range, "range");
      o->ex.velocity_limit = vec(o->vel, "velocity-limit");
      o->ex.acceleration_limit = vec(o->acc, "acceleration-limit");
      for (const auto* v :
           {&o->ex.position_range, &o->ex.velocity_limit, &o->ex.acceleration_limit})
        if (v->size() && (v->array() <= 0).any())
          throw InputError("excite: limits must be positive");
      o->ex.torque_limits = !o->no_torque;
      o->ex.criterion = o->criterion == "logdet" ? ExcitationOptions::Criterion::log_det
                                                 : ExcitationOptions::Criterion::condition;
      // As identify reads its --extras, less 'auto' (which picks by the fit).
      o->ex.extras = extras_option(o->extras, /*allow_auto=*/false);
      o->ex.seed = static_cast<std::uint64_t>(o->seed);
      const ExcitationResult r = design_excitation(robot, o->ex);
      if (r.max_violation > 1e-3) {
        // The coefficients are velocity amplitudes: a slower motion travels
        // further (position ∝ 1/ω), a faster one accelerates harder (∝ ω).
        static const char* const limit[] = {"position range", "velocity limit",
                                            "acceleration limit", "torque limit (90 %)"};
        static const char* const advice[] = {
            "widen --range, or raise --base-frequency (a slower motion travels further)",
            "raise --max-evals or --velocity-limit",
            "raise --acceleration-limit, or lower --base-frequency",
            "lower --base-frequency or the motion's --range, or give --no-torque-limits"};
        const int k = std::clamp(r.worst_limit, 0, 3);
        std::fprintf(stderr,
                     "excite: no design met every limit after %d evaluations: the worst excess "
                     "is over joint %d's %s, by %.1f%%; %s; nothing written\n",
                     r.evaluations, r.worst_joint + 1, limit[k], 100 * r.max_violation, advice[k]);
        return 1;
      }
      save_trajectory(o->out, r.trajectory,
                      {{"robot", robot.name},
                       {"criterion", o->criterion},
                       {"condition_number", format_number(r.condition_number)},
                       {"log_det", format_number(r.log_det)},
                       {"max_violation", format_number(r.max_violation)},
                       {"evaluations", std::to_string(r.evaluations)},
                       {"seed", std::to_string(o->seed)}},
                      {o->robot});
      // A fast motion within its acceleration limits hardly moves: a
      // conditioned Φ (its columns are scaled) but torques of friction and
      // inertia under the noise.  Said, not refused: the limits are met.
      std::string still;
      for (long i = 0; i < n; ++i)
        if (r.range_used(i) < 0.1) {
          char pct[32];
          std::snprintf(pct, sizeof pct, "%.2g", 100 * r.range_used(i));
          still += (still.empty() ? "" : ", ") + std::to_string(i + 1) + " (" + pct + " %)";
        }
      if (!still.empty())
        std::fprintf(stderr,
                     "excite: warning: joint(s) %s move over less than 10 %% of their --range: "
                     "their velocity or acceleration limit binds at --base-frequency %s Hz; a "
                     "lower --base-frequency makes a motion that travels further, whose "
                     "friction and inertia torques stand above the noise\n",
                     still.c_str(), format_number(o->ex.base_frequency).c_str());
      if (!o->quiet)
        std::fprintf(stderr,
                     "excite: cond(Φ) = %.4g, log det = %.4g, closest limit reached to %.1f %% "
                     "of its bound (over 100 %%: a limit is exceeded) after %d evaluations -> %s\n",
                     r.condition_number, r.log_det, 100 * (1 + r.max_violation), r.evaluations,
                     o->out.c_str());
      return 0;
    };
  });
}

}  // namespace hosmo::cli
