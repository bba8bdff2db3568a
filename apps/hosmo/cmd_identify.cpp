/// @file
/// `hosmo identify` and `hosmo predict`: the identification stage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/ident/identify.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/json.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/model.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"
#include "hosmo/tune/thread_pool.hpp"

namespace hosmo::cli {

namespace {

struct IdentifyFlags {
  std::string robot, out, method = "ml", extras = "auto";
  std::vector<std::string> logs, validate;
  PreprocessOptions pre;
  bool no_filter_torque = false;
  bool quiet = false, json = false;
  int monte_carlo = 0, threads = 0;
  std::vector<double> position_noise;
  std::string scenario;
  long seed = 1;
  bool prior = false;
  bool physical = false;
  double prior_weight = 1.0;
};

void add_preprocess_options(CLI::App* sub, PreprocessOptions& pre) {
  sub->add_option("--cutoff", pre.cutoff_hz, "Butterworth cut-off (Hz); default min(5 Hz, fs/10)")
      ->check(positive_number());
  sub->add_option("--order", pre.order, "Butterworth order, applied forward and backward")
      ->capture_default_str()
      ->transform(whole_number_in(1, 12));
  sub->add_option("--decimate", pre.decimate,
                  "keep every k-th sample; default: rate about 10x cut-off")
      ->transform(whole_number_in(1, 1000000000));
  sub->add_option("--trim", pre.trim_s, "seconds dropped at each end; default 3/cut-off")
      ->check(non_negative_number());
  sub->add_flag("--use-logged-velocity", pre.use_logged_velocity,
                "differentiate the log's dq columns instead of q (the robot file's "
                "sensors.velocity: measured sets it)");
  CLI::Option* period =
      sub->add_option(
             "--period", pre.period_s,
             "periodic excitation: average whole periods of this length (s) and weight the fit "
             "with the noise estimated from their spread (Swevers)")
          ->check(positive_number());
  sub->add_option("--skip-periods", pre.skip_periods, "with --period: periods dropped at the start")
      ->transform(whole_number_in(0, 1000000000))
      ->needs(period);
  sub->add_flag_callback(
      "--torque-sampled", [&pre] { pre.torque_held = false; },
      "the torques are sampled measurements, not commands held over each period "
      "(default: held, re-centred by half a sample; the robot file's sensors.torque: "
      "measured sets it)");
}

}  // namespace

void add_identify(CLI::App& app, Action& action) {
  auto o = std::make_shared<IdentifyFlags>();
  CLI::App* sub = app.add_subcommand(
      "identify",
      "Fits θ of τ = Φ(q, q̇, q̈)θ and its covariance from fault-free logs (paper §V-B).\n"
      "Example: hosmo identify --robot configs/robots/comau_smart3.yaml --out model.yaml "
      "datasets/comau/excitation.csv");
  sub->add_option("--robot", o->robot, "robot file (hosmo-robot/1)")
      ->required()
      ->check(existing_input());
  sub->add_option("--out,-o", o->out, "model file to write (hosmo-model/1)")->required();
  sub->add_option("--method", o->method,
                  "ols | wls | ml | eiv (errors-in-variables ML: noise on the positions too)")
      ->capture_default_str()
      ->check(CLI::IsMember({"ols", "wls", "ml", "eiv"}));
  sub->add_option("--position-noise", o->position_noise,
                  "eiv: variance of the noise on each logged position (rad^2); default: from the "
                  "spread between periods (--period)")
      ->check(non_negative_number());
  sub->add_option("--extras", o->extras,
                  "extra regressor columns: 'auto' (chosen by BIC among every combination, "
                  "printed with their scores), 'none', or a list of coulomb,armature,offset")
      ->capture_default_str();
  sub->add_option("--validate", o->validate,
                  "held-out logs to report prediction errors on ('-' reads one from standard "
                  "input)")
      ->check(existing_input(/*allow_stdin=*/true));
  add_preprocess_options(sub, o->pre);
  sub->add_flag("--prior", o->prior,
                "MAP: the robot file's nominal parameters and variances as a Gaussian prior "
                "(holds the parameters the logs do not excite; method ml)");
  sub->add_flag("--physical", o->physical,
                "spatial arms: refit so that every link is a physically consistent rigid body "
                "(log-Cholesky pseudo-inertia, docs/identification.md), the robot file's nominal "
                "parameters as a prior of weight --prior-weight");
  sub->add_option("--prior-weight", o->prior_weight,
                  "with --prior or --physical: multiplies the prior's precision (variances / "
                  "weight); from 1e-12 to 1e12 (past 1e50 the solver fails)")
      ->capture_default_str()
      ->check(number_in(1e-12, 1e12));
  sub->add_flag("--no-filter-torque", o->no_filter_torque, "do not low-pass the torques");
  CLI::Option* monte_carlo =
      sub->add_option(
             "--monte-carlo", o->monte_carlo,
             "repeat the fit N times and report E[θ], Var[θ] (Table II): new noise seeds of "
             "--scenario, or a block bootstrap of the logs without it")
          ->transform(whole_number_in(2, 100000));
  sub->add_option("--scenario", o->scenario, "scenario to re-simulate for --monte-carlo")
      ->check(existing_input())
      ->needs(monte_carlo);
  sub->add_option("--seed", o->seed, "seed of the Monte Carlo runs")
      ->capture_default_str()
      ->transform(whole_number())
      ->check(non_negative_number())
      ->needs(monte_carlo);
  sub->add_option("--threads,-j", o->threads,
                  "worker threads for the runs (0: every core); the result does not depend on it")
      ->capture_default_str()
      ->transform(whole_number_in(0, 256));
  sub->add_flag("--quiet,-q", o->quiet, "no summary on stderr");
  sub->add_flag("--json", o->json, "print the result as JSON on stdout");
  sub->add_option("logs", o->logs, "fault-free logs (CSV; '-' reads one from standard input)")
      ->required()
      ->check(existing_input(/*allow_stdin=*/true));
  sub->callback([&action, o, sub] {
    // Options that only act with another: given alone they were ignored.
    if (sub->count("--prior-weight") > 0 && !o->prior && !o->physical)
      throw CLI::ValidationError(
          "--prior-weight weighs the prior of --prior or --physical: give one of them, or drop it");
    if (sub->count("--position-noise") > 0 && o->method != "eiv")
      throw CLI::ValidationError("--position-noise is the noise of --method eiv (the method is " +
                                 o->method + "): give --method eiv, or drop it");
    action = [o]() -> int {
      OutputPlan plan;
      plan.input(o->robot);
      plan.input(o->scenario);
      for (const auto& f : o->logs) plan.input(f);
      for (const auto& f : o->validate) plan.input(f);
      plan.output(o->out, "--out");
      plan.check();
      // One file twice (by name, link or path) would count its samples twice:
      // a covariance half as large as the data give.
      const auto same = [](const std::string& a, const std::string& b) {
        std::error_code ec;
        return std::filesystem::equivalent(a, b, ec) && !ec;
      };
      // Standard input is read once: one '-' among the logs and --validate.
      {
        std::vector<std::string> all = o->logs;
        all.insert(all.end(), o->validate.begin(), o->validate.end());
        const auto from_stdin = std::count(all.begin(), all.end(), "-");
        if (from_stdin > 1)
          throw InputError::at("-", 0, "logs",
                               "standard input is given as more than one log; it holds one");
        if (from_stdin == 1) note_stdin_terminal("identify");
      }
      for (std::size_t i = 0; i < o->logs.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          if (same(o->logs[i], o->logs[j]))
            throw InputError::at(
                o->logs[i], 0, "logs",
                "given twice (also as '" + o->logs[j] + "'): each log counts once in the fit");
      for (const auto& v : o->validate)
        for (const auto& f : o->logs)
          if (same(v, f))
            std::fprintf(stderr,
                         "identify: warning: --validate %s is also a log of the fit: its "
                         "prediction errors are not held-out figures\n",
                         v.c_str());
      const RobotDescription robot = load_robot(o->robot);
      hosmo::IdentifyOptions io;
      io.extras = extras_option(o->extras, /*allow_auto=*/true);
      io.select_extras = o->extras == "auto";
      io.method = o->method == "ols"   ? Method::ols
                  : o->method == "wls" ? Method::wls
                  : o->method == "eiv" ? Method::eiv
                                       : Method::ml;
      io.preprocess = o->pre;
      apply_sensor_defaults(robot, io.preprocess);
      io.preprocess.filter_torque = !o->no_filter_torque;
      if (!o->position_noise.empty())
        io.position_noise = Eigen::Map<const Eigen::VectorXd>(
            o->position_noise.data(), static_cast<long>(o->position_noise.size()));
      io.prior_weight = o->prior ? o->prior_weight : 0.0;
      io.physical = o->physical;
      io.physical_prior_weight = o->prior_weight;
      io.monte_carlo = o->monte_carlo;
      io.seed = static_cast<std::uint64_t>(o->seed);
      io.tool_version = HOSMO_VERSION;
      const bool tty = stderr_is_terminal() && !o->quiet;
      if (tty)
        io.progress = [](int done, int total) {
          std::fprintf(stderr, "\rmonte carlo: %d/%d", done, total);
        };
      if (o->monte_carlo > 0 && !o->scenario.empty()) {
        auto sc = std::make_shared<Scenario>(load_scenario(o->scenario));
        if (sc->robot.joints != robot.joints)
          throw InputError(o->scenario + ": scenario robot has " +
                           std::to_string(sc->robot.joints) + " joints, the robot file " +
                           std::to_string(robot.joints));
        io.simulate = [sc, path = o->scenario](std::uint64_t seed) {
          Scenario run = *sc;  // one copy per run: runs go in parallel
          run.seed = seed;
          const SimulationResult sim = simulate(run);
          JointLog jl;
          jl.source = path;
          jl.t = sim.t, jl.q = sim.q, jl.tau = sim.tau;
          if (sc->log.velocities) jl.dq = sim.dq;  // a robot that logs dq (libfranka)
          return jl;
        };
      }
      std::unique_ptr<ThreadPool> pool;
      if (o->monte_carlo > 0) {
        pool = std::make_unique<ThreadPool>(o->threads);
        io.parallel_for = [&pool](long count, const std::function<void(long)>& f) {
          pool->parallel_for(count, f);
        };
      }
      // A log from standard input ('-') is read whole; its digest is of
      // the text read, and the model names it '-'.
      const auto log_input = [&robot](const std::string& p) -> LogInput {
        if (p != "-") return {read_log(p, robot, 16), p, sha256_file(p)};
        const std::string text = read_stdin_text();
        return {parse_log(text, "<stdin>", robot, 16), p, sha256_text(text)};
      };
      std::vector<LogInput> fit, held_out;
      for (const auto& p : o->logs) fit.push_back(log_input(p));
      for (const auto& p : o->validate) held_out.push_back(log_input(p));
      const IdentifySummary summary = identify(robot, fit, held_out, io);
      if (tty && o->monte_carlo > 0 && io.simulate) std::fprintf(stderr, "\n");
      const ModelFile& m = summary.model;
      const std::vector<std::string>& names = m.names;
      // The Table II report is data: stdout, also with --quiet.  With --json,
      // stdout is the one JSON object (which holds E and Var in full), and
      // the table goes to stderr unless --quiet.
      FILE* table = o->json ? (o->quiet ? nullptr : stderr) : stdout;
      if (o->monte_carlo > 0 && table) {
        std::fprintf(table, "Monte Carlo (%s, %d runs): E and Var of the estimates\n",
                     m.monte_carlo_kind.c_str(), o->monte_carlo);
        // One width for every column; E[θ] to the digits its spread
        // supports (docs/formats.md, "Numbers written"), Var[θ] to two.
        int w = 11;
        for (const auto& nm : names) w = std::max(w, static_cast<int>(nm.size()) + 1);
        std::fprintf(table, "%-10s", "theta");
        for (const auto& nm : names) std::fprintf(table, " %*s", w, nm.c_str());
        std::fprintf(table, "\n%-10s", "E[theta]");
        for (long i = 0; i < m.monte_carlo_mean.size(); ++i)
          std::fprintf(table, " %*s", w,
                       round_to_deviation(m.monte_carlo_mean(i),
                                          std::sqrt(std::max(0.0, m.monte_carlo_variance(i))))
                           .value.c_str());
        std::fprintf(table, "\n%-10s", "Var[theta]");
        for (long i = 0; i < m.monte_carlo_variance.size(); ++i)
          std::fprintf(table, " %*s", w, format_significant(m.monte_carlo_variance(i), 2).c_str());
        std::fprintf(table, "\n");
      }
      std::vector<std::string> inputs = o->logs;
      inputs.insert(inputs.end(), o->validate.begin(), o->validate.end());
      inputs.push_back(o->robot);
      save_model(o->out, m, inputs);

      if (o->json) {
        Json j;
        j.begin_object()
            .string("format", "hosmo-identify/1")
            .string("method", m.method)
            .integer("samples", m.samples)
            .number("condition_number", m.condition_number)
            .begin_object("parameters");
        for (std::size_t i = 0; i < names.size(); ++i) {
          const auto k = static_cast<long>(i);
          j.begin_object(names[i])
              .number("value", m.values(k))
              .number("std", std::sqrt(m.covariance(k, k)))
              .end_object();
        }
        j.end_object().begin_array("noise_variance_Nm2");
        for (long i = 0; i < m.noise_variance.size(); ++i) j.number(m.noise_variance(i));
        j.end_array().begin_array("validation");
        for (const auto& v : m.validation) {
          j.begin_object()
              .string("file", v.file.path)
              .number("relative_error_total", v.relative_error_total)
              .begin_array("nrmse");
          for (long i = 0; i < v.nrmse.size(); ++i) j.number(v.nrmse(i));
          j.end_array().end_object();
        }
        j.end_array();
        j.string("extras", extras_name(m.extras));
        if (summary.selection) {
          const ExtrasSelection& sel = *summary.selection;
          j.begin_object("extras_selection").string("criterion", "bic").begin_array("candidates");
          for (const ExtrasCandidate& c : sel.candidates)
            j.begin_object()
                .string("extras", extras_name(c.extras))
                .integer("parameters", c.parameters)
                .boolean("identifiable", c.identifiable)
                .number("bic", c.identifiable ? c.bic : std::numeric_limits<double>::quiet_NaN())
                .end_object();
          j.end_array()
              .string("chosen",
                      extras_name(sel.candidates[static_cast<std::size_t>(sel.chosen)].extras))
              .string("reason", sel.reason)
              .end_object();
        }
        j.begin_object("residual_correlation").begin_array("sign_velocity");
        for (long i = 0; i < summary.residuals.sign_velocity.size(); ++i)
          j.number(summary.residuals.sign_velocity(i));
        j.end_array().begin_array("acceleration");
        for (long i = 0; i < summary.residuals.acceleration.size(); ++i)
          j.number(summary.residuals.acceleration(i));
        j.end_array().end_object();
        if (summary.physical) {
          const PhysicalFit& pf = *summary.physical;
          j.begin_object("physical")
              .number("data_cost", pf.data_cost)
              .number("unconstrained_data_cost", pf.unconstrained_data_cost)
              .begin_array("link_min_eigenvalue");
          for (long i = 0; i < pf.link_min_eigenvalue.size(); ++i)
            j.number(pf.link_min_eigenvalue(i));
          j.end_array().begin_array("unconstrained_link_min_eigenvalue");
          for (long i = 0; i < pf.unconstrained_link_min_eigenvalue.size(); ++i)
            j.number(pf.unconstrained_link_min_eigenvalue(i));
          j.end_array().begin_array("edge_links");
          for (int l : pf.edge_links) j.integer(l);
          j.end_array().begin_array("infeasible_links_unconstrained");
          for (int l : pf.infeasible_links) j.integer(l);
          j.end_array().begin_array("standard");
          for (long i = 0; i < pf.standard.size(); ++i) j.number(pf.standard(i));
          j.end_array().end_object();
        }
        if (o->monte_carlo > 0) {
          j.begin_object("monte_carlo")
              .string("kind", m.monte_carlo_kind)
              .integer("runs", o->monte_carlo)
              .begin_array("mean");
          for (long i = 0; i < m.monte_carlo_mean.size(); ++i) j.number(m.monte_carlo_mean(i));
          j.end_array().begin_array("variance");
          for (long i = 0; i < m.monte_carlo_variance.size(); ++i)
            j.number(m.monte_carlo_variance(i));
          j.end_array().end_object();
        }
        j.end_object();
        std::printf("%s\n", j.text().c_str());
      }
      if (!o->quiet) {
        if (summary.selection) {
          const ExtrasSelection& sel = *summary.selection;
          std::fprintf(stderr, "identify: --extras auto, BIC of each model structure:\n");
          for (std::size_t i = 0; i < sel.candidates.size(); ++i) {
            const ExtrasCandidate& c = sel.candidates[i];
            if (c.identifiable)
              std::fprintf(stderr, "  %-24s %3d parameters  BIC %10.1f%s\n",
                           extras_name(c.extras).c_str(), c.parameters, c.bic,
                           static_cast<int>(i) == sel.chosen ? "  <- chosen" : "");
            else
              std::fprintf(stderr, "  %-24s %3d parameters  not identifiable from these logs\n",
                           extras_name(c.extras).c_str(), c.parameters);
          }
          std::fprintf(stderr, "  %s\n", sel.reason.c_str());
        }
        std::fprintf(stderr,
                     "identify: %s, %ld samples from %zu log(s), cond(Φ) = %.3g, cut-off %.3g Hz, "
                     "extras %s\n",
                     m.method.c_str(), m.samples, static_cast<std::size_t>(summary.logs),
                     m.condition_number, m.cutoff_hz, extras_name(m.extras).c_str());
        // Each value to the digits its standard deviation supports.
        int w = 8;
        for (const auto& nm : names) w = std::max(w, static_cast<int>(nm.size()));
        std::fprintf(stderr, "  %-*s %14s %12s\n", w, "param", "value", "std");
        for (std::size_t i = 0; i < names.size(); ++i) {
          const auto k = static_cast<long>(i);
          const Rounded r = round_to_deviation(m.values(k), std::sqrt(m.covariance(k, k)));
          std::fprintf(stderr, "  %-*s %14s %12s\n", w, names[i].c_str(), r.value.c_str(),
                       r.deviation.c_str());
        }
        for (const auto& v : m.validation) {
          std::fprintf(stderr,
                       "  validation %s: relative torque error %.4f, NRMSE (RMSE / peak |τ|)",
                       v.file.path.c_str(), v.relative_error_total);
          for (long i = 0; i < v.nrmse.size(); ++i) std::fprintf(stderr, " %.4f", v.nrmse(i));
          std::fprintf(stderr, "\n");
        }
        // What the fit leaves unexplained (docs/identification.md, "Model structure").
        const ResidualDiagnostic& rd = summary.residuals;
        std::fprintf(stderr, "  residual correlation with sign(dq):");
        for (long i = 0; i < rd.sign_velocity.size(); ++i)
          std::fprintf(stderr, " %+.2f", rd.sign_velocity(i));
        std::fprintf(stderr, "; with ddq:");
        for (long i = 0; i < rd.acceleration.size(); ++i)
          std::fprintf(stderr, " %+.2f", rd.acceleration(i));
        std::fprintf(stderr, "\n");
        for (long i = 0; i < rd.sign_velocity.size(); ++i) {
          if (std::abs(rd.sign_velocity(i)) > 0.3 && !m.extras.coulomb)
            std::fprintf(stderr,
                         "  warning: joint %ld's residual follows sign(dq) (r = %+.2f): an "
                         "unmodelled Coulomb friction; try --extras coulomb\n",
                         i + 1, rd.sign_velocity(i));
          if (std::abs(rd.acceleration(i)) > 0.3 && !m.extras.armature)
            std::fprintf(stderr,
                         "  warning: joint %ld's residual follows ddq (r = %+.2f): an unmodelled "
                         "inertia; try --extras armature\n",
                         i + 1, rd.acceleration(i));
        }
        if (summary.physical) {
          const PhysicalFit& pf = *summary.physical;
          std::string edge;
          for (int l : pf.edge_links) edge += (edge.empty() ? "" : ", ") + std::to_string(l);
          std::fprintf(stderr,
                       "  physical: every link a rigid body%s; whitened data cost %.6g against "
                       "%.6g unconstrained (%+.3g %%), %d iterations\n",
                       edge.empty() ? ""
                                    : (", link(s) " + edge +
                                       " at the edge (degenerate bodies: the data push them there)")
                                          .c_str(),
                       pf.data_cost, pf.unconstrained_data_cost,
                       100 * (pf.data_cost - pf.unconstrained_data_cost) /
                           std::max(pf.unconstrained_data_cost, 1e-300),
                       pf.iterations);
          std::fprintf(stderr, "  physical: unconstrained fit, per link (nearest standard set):");
          for (long i = 0; i < pf.unconstrained_link_min_eigenvalue.size(); ++i)
            std::fprintf(stderr, " %s", pf.unconstrained_link_min_eigenvalue(i) > 0 ? "ok" : "NOT");
          std::fprintf(stderr, "\n");
        }
        for (const auto& w : m.warnings) std::fprintf(stderr, "  warning: %s\n", w.c_str());
        std::fprintf(stderr, "identify: wrote %s\n", o->out.c_str());
      }
      return 0;
    };
  });
}

void add_predict(CLI::App& app, Action& action) {
  struct PredictOptions {
    std::string model, robot, out, log;
    PreprocessOptions pre;
    bool quiet = false, json = false;
  };
  auto o = std::make_shared<PredictOptions>();
  CLI::App* sub = app.add_subcommand(
      "predict",
      "Inverse dynamics of a model along a log's motion: writes t, tau1..n (the log's torques "
      "after "
      "the same preprocessing) and tau_pred1..n.\n"
      "Example: hosmo predict --model model.yaml --out pred.csv datasets/comau/paper_exp.csv");
  auto* model =
      sub->add_option("--model", o->model, "model file (hosmo-model/1)")->check(existing_input());
  auto* robot =
      sub->add_option("--robot", o->robot,
                      "use a robot file's nominal parameters instead of a model (to compare "
                      "with published parameters)")
          ->check(existing_input());
  model->excludes(robot);
  sub->add_option("--out,-o", o->out, "output CSV; '-' for standard output")->required();
  sub->add_flag("--quiet,-q", o->quiet, "no summary on stderr");
  sub->add_flag("--json", o->json,
                "print the errors as JSON on stdout (hosmo-predict/1; not with --out -)");
  sub->add_option("log", o->log, "log (CSV; '-' reads it from standard input)")
      ->required()
      ->check(existing_input(/*allow_stdin=*/true));
  add_preprocess_options(sub, o->pre);
  sub->callback([&action, o] {
    action = [o]() -> int {
      if (o->model.empty() == o->robot.empty())
        throw InputError("predict: give exactly one of --model or --robot");
      if (o->json && o->out == "-")
        throw InputError(
            "predict: --json and --out - would both write to standard output; give --out a file");
      OutputPlan plan;
      plan.input(o->model);
      plan.input(o->robot);
      plan.input(o->log);
      plan.output(o->out, "--out");
      plan.check();
      ModelFile m;
      if (!o->model.empty()) {
        m = load_model(o->model);
      } else {
        m.robot = load_robot(o->robot);
        m.extras = m.robot.extras;
        m.names = m.robot.parameter_names;
        m.values = m.robot.parameters;
        m.covariance = m.robot.variances.asDiagonal();
      }
      const RobotDescription robot = m.identified_robot();
      PreprocessOptions pre = o->pre;
      apply_sensor_defaults(robot, pre);
      if (o->log == "-") note_stdin_terminal("predict");
      const Prediction pr = predict(m, read_log(o->log, robot, 16), pre);
      CsvTable t;
      t.comments = {"format: hosmo-prediction/1", "model: " + o->model, "log: " + o->log};
      t.time_decimals = grid_decimals(robot.sample_time);
      t.add("t", std::vector<double>(pr.t.data(), pr.t.data() + pr.t.size()));
      const int n = robot.joints;
      for (int i = 0; i < n; ++i) {
        const Eigen::VectorXd c = pr.tau.col(i);
        t.add("tau" + std::to_string(i + 1), std::vector<double>(c.data(), c.data() + c.size()));
      }
      for (int i = 0; i < n; ++i) {
        const Eigen::VectorXd c = pr.tau_pred.col(i);
        t.add("tau_pred" + std::to_string(i + 1),
              std::vector<double>(c.data(), c.data() + c.size()));
      }
      write_csv(o->out, t);
      for (const auto& w : pr.warnings) std::fprintf(stderr, "predict: warning: %s\n", w.c_str());
      const Validation& v = pr.validation;
      if (o->json) {
        Json j;
        j.begin_object()
            .string("format", "hosmo-predict/1")
            .string("log", o->log)
            .string("out", o->out)
            .integer("samples", pr.samples())
            .number("relative_error_total", v.relative_error_total)
            .begin_array("relative_error");
        for (long i = 0; i < v.relative_error.size(); ++i) j.number(v.relative_error(i));
        j.end_array().begin_array("nrmse");
        for (long i = 0; i < v.nrmse.size(); ++i) j.number(v.nrmse(i));
        j.end_array().begin_array("warnings");
        for (const auto& w : pr.warnings) j.string(w);
        j.end_array().end_object();
        std::printf("%s\n", j.text().c_str());
      }
      if (o->quiet) return 0;
      std::fprintf(stderr,
                   "predict: %ld samples, relative torque error %.4f (per joint:", pr.samples(),
                   v.relative_error_total);
      for (long i = 0; i < v.relative_error.size(); ++i)
        std::fprintf(stderr, " %.4f", v.relative_error(i));
      std::fprintf(stderr, "), NRMSE (RMSE / peak |τ|) per joint:");
      for (long i = 0; i < v.nrmse.size(); ++i) std::fprintf(stderr, " %.4f", v.nrmse(i));
      std::fprintf(stderr, " -> %s\n", o->out.c_str());
      return 0;
    };
  });
}

}  // namespace hosmo::cli
