/// @file
/// `hosmo tune`: optimises an observer against fault-injected runs and writes
/// the deployable config (the same format as `export`).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "commands.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/diagnosis/diagnosis.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/json.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/observer.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/tune_history.hpp"
#include "hosmo/io/tuning_set.hpp"
#include "hosmo/tune/objective.hpp"
#include "hosmo/tune/run_set.hpp"
#include "hosmo/tune/session.hpp"
#include "hosmo/tune/tuner.hpp"
#include "parallel.hpp"

namespace hosmo::cli {

namespace {}  // namespace

TuningMetrics metrics(const SetScore& s) {
  TuningMetrics m;
  m.objective = s.objective;
  m.runs = s.runs;
  m.events = s.events;
  m.false_alarms = s.false_alarms;
  m.missed = s.missed;
  m.not_isolated = s.not_isolated;
  m.diverged = s.diverged;
  m.late = s.deadlines ? s.late : -1;
  m.mean_delay = s.mean_delay;
  m.max_delay = s.max_delay;
  m.mean_nrmse = s.mean_nrmse;
  return m;
}

namespace {

void json_score(Json& j, std::string_view key, const SetScore& s) {
  const double none = std::numeric_limits<double>::quiet_NaN();  // written as null
  j.begin_object(key)
      .number("objective", s.objective)
      .integer("runs", s.runs)
      .integer("events", s.events)
      .integer("violations", s.violations)
      .integer("false_alarms", s.false_alarms)
      .integer("missed", s.missed)
      .integer("not_isolated", s.not_isolated)
      .integer("diverged", s.diverged)
      .number("mean_delay_s", s.mean_delay)
      .number("max_delay_s", s.max_delay)
      .number("mean_nrmse", s.mean_nrmse)
      .number("tail_score_ms", s.tail_score)
      .number("quiet_ratio", s.quiet_ratio)
      .number("clearance_excess", s.clearance_excess);
  if (s.deadlines) j.integer("late", s.late).number("lateness", s.lateness);
  j.begin_array("thresholds_Nm");
  for (long i = 0; i < s.thresholds.size(); ++i) j.number(s.thresholds(i));
  j.end_array().begin_array("per_run");
  for (const RunScore& x : s.per_run) {
    j.begin_object()
        .string("name", x.name)
        .boolean("fault_free", x.fault_free)
        .boolean("diverged", x.diverged)
        .integer("false_alarms", x.false_alarms)
        .number("false_alarm_time_s", x.false_alarm_time)
        .integer("missed", x.missed)
        .integer("not_isolated", x.not_isolated)
        .number("quiet_ratio", x.quiet_ratio)
        .begin_array("events");
    for (const FaultEvent& e : x.evaluation.events)
      j.begin_object()
          .integer("joint", e.joint + 1)
          .number("onset_s", e.onset)
          .number("peak_Nm", e.peak)
          .number("detection_delay_s", e.detection_delay >= 0 ? e.detection_delay : none)
          .boolean("isolated", e.isolated)
          .number("nrmse", e.nrmse >= 0 ? e.nrmse : none)
          .end_object();
    j.end_array().end_object();
  }
  j.end_array().end_object();
}

void add_score_rows(std::string& csv, const char* set, const char* stage, const SetScore& s) {
  for (const RunScore& r : s.per_run) {
    if (r.evaluation.events.empty()) {
      csv += std::string(set) + "," + stage + "," + r.name + ",,,,,," +
             std::to_string(r.false_alarms) + "\n";
      continue;
    }
    for (const FaultEvent& e : r.evaluation.events) {
      csv +=
          std::string(set) + "," + stage + "," + r.name + "," + std::to_string(e.joint + 1) + ",";
      append_number(csv, e.onset);
      csv += ",";
      if (e.detection_delay >= 0) append_number(csv, 1000.0 * e.detection_delay);
      csv += std::string(",") + (e.isolated ? "1" : "0") + ",";
      if (e.nrmse >= 0) append_number(csv, e.nrmse);
      csv += "," + std::to_string(r.false_alarms) + "\n";
    }
  }
}

std::string log_csv(const JointLog& l, const std::string& name, double sample_time) {
  CsvTable t;
  t.comments = {"format: hosmo-log/1", "tuning run: " + name};
  t.time_decimals = grid_decimals(sample_time);
  const long m = l.samples();
  auto row = [&](const Eigen::MatrixXd& M, long i) {
    std::vector<double> v(static_cast<std::size_t>(m));
    for (long k = 0; k < m; ++k) v[static_cast<std::size_t>(k)] = M(i, k);
    return v;
  };
  t.add("t", std::vector<double>(l.t.data(), l.t.data() + m));
  for (long i = 0; i < l.q.rows(); ++i) t.add("q" + std::to_string(i + 1), row(l.q, i));
  for (long i = 0; i < l.q.rows(); ++i) t.add("tau" + std::to_string(i + 1), row(l.tau, i));
  for (long i = 0; i < l.q.rows(); ++i) t.add("fault" + std::to_string(i + 1), row(l.fault, i));
  return format_csv(t);
}

std::string summary(const SetScore& s) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "J %.4g, delay %.2f ms, NRMSE %.1f %%, violations %d", s.objective,
                1000.0 * s.mean_delay, 100.0 * s.mean_nrmse, s.violations);
  std::string out = buf;
  if (s.deadlines) out += ", late " + std::to_string(s.late);
  return out;
}

/// OUT with ".kind" before its extension: observer.yaml -> observer.cusum.yaml.
std::string kind_path(const std::string& out, DecisionKind k) {
  const std::filesystem::path p(out);
  std::filesystem::path q = p.parent_path() / p.stem();
  q += std::string(".") + decision_kind_name(k) + p.extension().string();
  return q.string();
}

}  // namespace

std::vector<FileDigest> read_calibration_logs(const std::vector<std::string>& files,
                                              const RobotDescription& robot,
                                              TuningSessionOptions& so) {
  std::vector<FileDigest> digests;
  for (const auto& f : files) {
    JointLog l = read_log(f, robot, 16, /*motion_only=*/true);
    check_sample_times(l, robot, robot.sample_time);
    digests.push_back({f, sha256_file(f), l.samples()});
    so.calibration.push_back(calibration_run("calibration/" + f, std::move(l)));
  }
  return digests;
}

namespace {
/// How a search was stopped early, for the file, the history and stderr.
std::string stopped_text(int sig, int evaluations, int max_evals) {
  return "by signal " + std::to_string(sig) + " (" + strsignal(sig) + ") after " +
         std::to_string(evaluations) + " of " + std::to_string(max_evals) + " evaluations";
}
}  // namespace

ObserverProvenance tuned_provenance(const TuningSessionSummary& session, const TunedInputs& in) {
  const TuneResult& r = session.result;
  const SetScore& start_holdout = session.start_holdout;
  const SetScore& best_holdout = session.best_holdout;
  ObserverProvenance p;
  p.tool_version = HOSMO_VERSION;
  p.model_file = in.model;
  p.model_sha256 = sha256_file(in.model);
  p.rule = in.max_evals > 0
               ? "tuned against fault-injected runs (docs/tuning.md), started from the "
                 "rule-based config"
               : "rule-based start of tune: Levant gains from L = max(B^-1)_ii "
                 "(fault_fraction*tau_max + 3 sigma_noise); thresholds = margin x peak "
                 "fault-free |estimate| after the warm-up";
  p.threshold_margin = in.margin;
  p.calibration = in.calibration;
  p.tuning.present = true;
  p.tuning.scenario_set = in.scenarios;
  p.tuning.scenario_set_sha256 = sha256_file(in.scenarios);
  p.tuning.set_name = in.set->name;
  for (const std::string& f : {in.set->tuning.scenario_file, in.set->tuning.calibration_file,
                               in.set->holdout.scenario_file, in.set->holdout.calibration_file}) {
    bool seen = false;
    for (const auto& d : p.tuning.scenario_files) seen = seen || d.path == f;
    if (!seen) p.tuning.scenario_files.push_back({f, sha256_file(f), 0});
  }
  p.tuning.seed = in.seed;
  p.tuning.algorithm = r.algorithm;
  p.tuning.evaluations = r.evaluations;
  p.tuning.threshold_margin =
      session.start_kept()
          ? Eigen::VectorXd(Eigen::VectorXd::Constant(r.start.robot.joints, in.margin))
          : Eigen::VectorXd(session.choice == SessionChoice::local ? r.local_margin
                                                                   : r.best_margin);
  p.tuning.chosen = session.chosen_name();
  if (r.stopped) p.tuning.stopped = stopped_text(in.stop_signal, r.evaluations, in.max_evals);
  p.tuning.start_tuning = metrics(r.start_score);
  p.tuning.best_tuning = metrics(r.best_score);
  p.tuning.start_holdout = metrics(start_holdout);
  p.tuning.best_holdout = metrics(best_holdout);
  if (r.has_local) {
    p.tuning.has_local = true;
    p.tuning.local_tuning = metrics(r.local_score);
    p.tuning.local_holdout = metrics(session.local_holdout);
  }
  return p;
}

void add_tune(CLI::App& app, Action& action) {
  struct Options {
    RuleOptions rule;
    std::string scenarios = "configs/tuning/comau_default.yaml";
    std::vector<std::string> calibrate;
    int max_evals = 800, threads = 0;
    long seed = 1;
    double margin = 1.2, global_share = 0.6, checkpoint = 30;
    std::string global = "GN_CRS2_LM", local = "LN_SBPLX", history, scores, write_logs, resume;
    bool json = false, quiet = false, also_local = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "tune",
      "Optimises the observer's gains, filter constants (eqs. 16, 18), threshold margins "
      "(eq. 19) and debounce against fault-injected closed-loop runs simulated around the "
      "identified model (docs/tuning.md), then writes the deployable config. --max-evals 0 "
      "writes the rule-based start (the config 'export' writes) for comparison. Ctrl-C "
      "stops the search at the end of its evaluation and writes the best config so far "
      "(exit 130; under mpirun send SIGUSR1); a second Ctrl-C quits without writing. "
      "--resume continues a stopped tune from its --history.\n"
      "Example: hosmo tune --model model.yaml --out observer.yaml --scenarios "
      "configs/tuning/comau_default.yaml --calibrate datasets/comau/excitation.csv");
  add_rule_options(sub, o->rule, /*allow_all=*/true);
  sub->add_option("--scenarios", o->scenarios, "tuning scenario set (hosmo-tuning/1)")
      ->capture_default_str()
      ->check(existing_input());
  sub->add_option("--calibrate", o->calibrate,
                  "measured fault-free logs: join the threshold calibration and false-alarm "
                  "checks")
      ->check(existing_input());
  sub->add_option("--max-evals", o->max_evals, "objective evaluations (0: the rule-based start)")
      ->capture_default_str()
      ->transform(whole_number_in(0, 1000000));
  sub->add_option(
         "--threads,-j", o->threads,
         "worker threads for the runs (0: every core), per MPI rank under mpirun; the result "
         "does not depend on it")
      ->capture_default_str()
      ->transform(whole_number_in(0, 256));
  sub->add_option("--seed", o->seed, "seed of the stochastic global phase")
      ->capture_default_str()
      ->transform(whole_number())
      ->check(non_negative_number());
  sub->add_option("--margin", o->margin, "start: thresholds = margin × peak fault-free |Δτ̂|")
      ->capture_default_str()
      ->check(number_in(1.0, 100.0));
  sub->add_option("--global", o->global, "NLopt global algorithm, or none")->capture_default_str();
  sub->add_option("--local", o->local, "NLopt local algorithm, or none")->capture_default_str();
  sub->add_option("--global-share", o->global_share, "share of --max-evals for the global phase")
      ->capture_default_str()
      ->check(number_in(0.0, 1.0));
  sub->add_flag("--also-local", o->also_local,
                "after the search, also run the local algorithm alone from the start (the "
                "search of --global none: --max-evals - 1 more evaluations), and write whichever "
                "of the start, the optimum and this local optimum scores best on the hold-out "
                "runs (docs/tuning.md, \"Choice of algorithms\")");
  CLI::Option* history =
      sub->add_option("--history", o->history,
                      "CSV of the objective of every evaluation (with --decision all, also one "
                      "per kind, as --out)")
          ->check(output_path());
  sub->add_option("--checkpoint", o->checkpoint,
                  "with --history: rewrite it every this many seconds during the search, so "
                  "that a tune killed outright (SIGKILL, a lost node) can be resumed from it "
                  "(0: write it at the end only)")
      ->capture_default_str()
      ->check(number_in(0.0, 1e6))
      ->needs(history);  // given alone it checkpointed nothing: a killed tune had no resume
  sub->add_option(
         "--resume", o->resume,
         "a stopped tune's --history: its evaluations are given back to the search instead of "
         "being simulated again, so the result is the uninterrupted tune's, bit for bit (the "
         "same inputs and options; with --decision all, the per-kind histories beside it)")
      ->check(existing_input());
  sub->add_option("--scores", o->scores,
                  "CSV of every run's scores (set, stage, run, joint, onset, delay, isolation, "
                  "NRMSE, false alarms) at the start and the optimum")
      ->check(output_path());
  sub->add_option("--write-logs", o->write_logs,
                  "folder to write the simulated runs to (hosmo-log/1 CSV)")
      ->check(output_path("DIR"));
  sub->add_flag("--json", o->json, "summary and per-run scores as JSON on stdout");
  sub->add_flag("--quiet,-q", o->quiet, "no progress or summary on stderr");
  sub->callback([&action, o, sub] {
    check_rule_options(*sub, o->rule);
    action = [o]() -> int {
      const auto t0 = std::chrono::steady_clock::now();
      auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      };
      // Under an MPI launcher the runs are divided among the ranks
      // (docs/campaigns.md); rank 0 alone reports and writes.
      Communicator& comm = world();
      const bool root = comm.rank() == 0;
      const bool quiet = o->quiet || !root;
      const bool tty = stderr_is_terminal() && !quiet;
      // Every output is checked against every input before the first write.
      OutputPlan plan;
      plan.input(o->rule.model);
      plan.input(o->scenarios);
      for (const auto& f : o->calibrate) plan.input(f);
      plan.output(o->rule.out, "--out");
      const std::vector<DecisionKind> kinds =
          o->rule.decision == "all"
              ? std::vector<DecisionKind>{DecisionKind::threshold, DecisionKind::adaptive,
                                          DecisionKind::motion, DecisionKind::cusum}
              : std::vector<DecisionKind>{decision_kind_from(o->rule.decision)};
      if (!o->history.empty()) plan.output(o->history, "--history");
      if (!o->scores.empty()) plan.output(o->scores, "--scores");
      if (kinds.size() > 1)
        for (DecisionKind k : kinds) {
          plan.output(kind_path(o->rule.out, k), "--out (per kind)");
          if (!o->history.empty()) plan.output(kind_path(o->history, k), "--history (per kind)");
          if (!o->scores.empty()) plan.output(kind_path(o->scores, k), "--scores (per kind)");
        }
      if (!o->write_logs.empty()) plan.output_dir(o->write_logs, "--write-logs");
      // The histories to resume from: one per kind, as --history wrote them.
      std::vector<std::string> resume_files;
      if (!o->resume.empty()) {
        if (o->max_evals == 0)
          throw InputError(
              "--resume gives back a search's evaluations, and --max-evals 0 makes "
              "none: give the stopped tune's --max-evals");
        for (DecisionKind k : kinds)
          resume_files.push_back(kinds.size() > 1 ? kind_path(o->resume, k) : o->resume);
        for (const auto& f : resume_files) plan.input(f);
      }
      plan.check();
      // Before any simulation: a bad local algorithm used to fail only
      // after the global phase.
      check_algorithm(o->global, "--global");
      check_algorithm(o->local, "--local");
      check_also_local(o->also_local, o->global, o->local, o->max_evals, "--also-local");
      const ModelFile model = load_model(o->rule.model);
      const TuningSet set = load_tuning_set(o->scenarios);
      for (const std::string& f : {set.tuning.scenario_file, set.tuning.calibration_file,
                                   set.holdout.scenario_file, set.holdout.calibration_file})
        plan.input(f);
      plan.check();
      const RobotDescription robot = model.identified_robot();
      TuningSessionOptions so;
      std::vector<std::size_t> resume_rows;  // (so is moved into the sessions)
      for (const auto& f : resume_files) {
        so.replays.push_back(read_tune_history(f));
        resume_rows.push_back(so.replays.back().objective.size());
      }
      const std::vector<FileDigest> calibration = read_calibration_logs(o->calibrate, robot, so);
      ThreadPool pool(o->threads);
      so.comm = &comm;
      so.simulate_all = !o->write_logs.empty();
      // Progress: on a terminal one line redrawn; in a log (a pipe, nohup,
      // a Slurm job's output) a line at each tenth of the evaluations, at
      // most one each 5 s.
      const bool talk = !quiet;
      // A signal stops the search at the end of the evaluation it falls in,
      // on every rank at once (the largest signal number any rank got), and
      // the best config so far is written; a second signal quits without
      // writing.  Under mpirun, SIGINT and SIGTERM end the job within
      // seconds, so SIGUSR1 (which mpirun forwards) is the one to send
      // (docs/tuning.md, "Stopping a tune").
      int stop_sig = 0;
      if (o->max_evals > 0) {
        install_work_stop_handlers(  // the note on rank 0 alone, unless -q
            quiet
                ? nullptr
                : "\ntune: stopping at the end of this evaluation; the best config so far will be "
                  "written (a second signal quits without writing)\n");
        so.tune.stop = [&comm, &stop_sig] {
          Eigen::VectorXd sig = Eigen::VectorXd::Constant(1, stop_signal());
          comm.max(sig);
          stop_sig = static_cast<int>(sig(0));
          return stop_sig != 0;
        };
      }
      if (talk)
        so.before_simulation = [&pool, &comm](std::size_t tuning, std::size_t holdout) {
          std::fprintf(stderr,
                       "tune: simulating %zu tuning and %zu hold-out runs on %d rank(s) x %d "
                       "thread(s)\n",
                       tuning, holdout, comm.size(), pool.size());
        };
      // Where the simulated runs leave a spatial robot's joint ranges or
      // speeds: said once the runs are simulated, listed in --json.
      std::vector<std::string> excursions;
      if (root)
        so.after_simulation = [&](const std::vector<TuningRun>& tuning_runs,
                                  const std::vector<TuningRun>& holdout_runs) {
          std::size_t simulated = 0;
          const std::size_t leaving =
              runs_over_limits(tuning_runs) + runs_over_limits(holdout_runs);
          for (const auto* group : {&tuning_runs, &holdout_runs}) {
            for (const auto& r : *group) simulated += r.scenario.name.empty() ? 0 : 1;
            for (std::string& line : limit_excursion_lines(*group))
              excursions.push_back(std::move(line));
          }
          if (talk && leaving > 0) {
            std::fprintf(stderr,
                         "tune: warning: %zu of %zu simulated runs leave the robot's joint ranges "
                         "or speeds. The simulator goes on where a real arm would stop, so those "
                         "runs ask the observer for more than a deployment will: lower the set's "
                         "fault sizes or stiffen its controller (docs/tuning.md, \"Joint "
                         "limits\"). The runs, each with its first joint over a limit:\n",
                         leaving, simulated);
            constexpr std::size_t kShown = 5;
            std::size_t shown = 0;
            for (const auto* group : {&tuning_runs, &holdout_runs})
              for (const auto& r : *group)
                if (!r.limit_excursions.empty() && shown++ < kShown)
                  std::fprintf(stderr, "  %s: %s%s\n", r.name.c_str(),
                               r.limit_excursions.front().c_str(),
                               r.limit_excursions.size() > 1 ? " (and more joints)" : "");
            if (leaving > kShown)
              std::fprintf(stderr, "  ... and %zu more runs (--json lists every one)\n",
                           leaving - kShown);
          }
          if (o->write_logs.empty()) return;
          std::filesystem::create_directories(o->write_logs);
          for (const auto* group : {&tuning_runs, &holdout_runs})
            for (const auto& r : *group) {
              if (r.scenario.name.empty()) continue;  // a calibration log
              std::string file = r.name;
              for (char& ch : file)
                if (ch == '/') ch = '_';
              write_output(o->write_logs + "/" + file + ".csv",
                           log_csv(r.log, r.name, r.scenario.robot.sample_time));
            }
        };
      const ObserverKind kind = observer_kind_from(o->rule.observer);
      std::vector<ObserverConfig> starts;
      for (DecisionKind k : kinds) {
        ObserverConfig c = rule_start(model, o->rule);
        start_decision(c, k, model);
        starts.push_back(std::move(c));
      }
      TuneOptions& to = so.tune;
      to.max_evals = o->max_evals;
      to.seed = static_cast<std::uint64_t>(o->seed);
      to.global_algorithm = o->global;
      to.local_algorithm = o->local;
      to.global_share = o->global_share;
      to.also_local = o->also_local;
      double last_print = 0;
      long last_tenth = 0;
      const int per_kind = o->also_local ? 2 * o->max_evals - 1 : o->max_evals;
      const int total_evals = per_kind * static_cast<int>(kinds.size());
      if (talk && total_evals > 0)
        to.progress = [&](int evals, double best) {
          const double t = elapsed();
          if (tty) {
            if (t - last_print < 0.25 && evals < total_evals) return;
            last_print = t;
            std::fprintf(stderr, "\rtune: %d/%d evaluations, best J %.5g, %.1f s   ", evals,
                         total_evals, best, t);
            std::fflush(stderr);
            return;
          }
          // A short tune gets no lines: at most one each 5 s.
          const long tenth = 10L * evals / total_evals;
          if (tenth <= last_tenth || t - last_print < 5.0) return;
          last_tenth = tenth;
          last_print = t;
          std::fprintf(stderr, "tune: %d/%d evaluations, best J %.5g, %.1f s\n", evals, total_evals,
                       best, t);
        };
      so.start_margin = Eigen::VectorXd::Constant(robot.joints, o->margin);
      const Eigen::VectorXd so_margin = so.start_margin;
      // With several kinds the progress counts on over the sessions.
      // With several kinds (one simulation, one tuning each) the count goes
      // on over the sessions: a count that falls back is the next session.
      int done = 0, last = 0;
      if (to.progress) {
        auto inner = to.progress;
        to.progress = [&done, &last, inner](int evals, double best) {
          if (evals < last) done += last;
          last = evals;
          inner(done + evals, best);
        };
      }
      // Checkpoints: the history so far, rewritten (atomically) every
      // --checkpoint seconds of the search, by rank 0.
      CheckpointClock clock(o->checkpoint);
      bool checkpoint_failed = false;
      // Only to a regular file (or one to be made): a checkpoint on standard
      // output, a device or a FIFO would be written there again and again.
      std::error_code no_file;
      const auto history_type = std::filesystem::status(o->history, no_file).type();
      const bool history_is_file =
          o->history != "-" && (history_type == std::filesystem::file_type::regular ||
                                history_type == std::filesystem::file_type::not_found);
      // Without --history there is nothing to checkpoint: the checkpoints
      // once went to '' (a warning) or, with several kinds, to '.threshold',
      // '.adaptive', ... in the working folder.
      if (root && !o->history.empty() && history_is_file && o->checkpoint > 0)
        so.checkpoint = [&](std::size_t i, const TuneResult& r) {
          if (checkpoint_failed || !clock.due()) return;
          const std::string path = kinds.size() > 1 ? kind_path(o->history, kinds[i]) : o->history;
          try {
            write_output(path, history_csv(history_of(r),
                                           "checkpoint after " + std::to_string(r.evaluations) +
                                               " of " + std::to_string(o->max_evals) +
                                               " evaluations (the tune was still running; "
                                               "--resume continues it)"));
          } catch (const std::exception& e) {
            // The search goes on; its end writes (or fails) as always.
            if (!quiet)
              std::fprintf(stderr, "\ntune: warning: no more checkpoints: %s\n", e.what());
            checkpoint_failed = true;
          }
        };
      const std::vector<TuningSessionSummary> sessions =
          run_tuning_sessions(model, set, starts, std::move(so), pool);
      if (tty && o->max_evals > 0) std::fprintf(stderr, "\n");
      // A rank that ends with a non-zero status makes mpirun abort the
      // others: after a stop, the other ranks wait until rank 0 has written.
      auto wait_for_root = [&comm, &stop_sig] {
        std::string done;
        if (stop_sig != 0 && comm.size() > 1) comm.broadcast(done);
      };
      if (stop_sig != 0 && sessions.front().result.evaluations == 0) {
        if (root)
          std::fprintf(stderr,
                       "tune: stopped by signal %d (%s) before the search began; nothing "
                       "written\n",
                       stop_sig, strsignal(stop_sig));
        wait_for_root();
        return 128 + stop_sig;
      }
      std::size_t pick = 0;
      for (std::size_t i = 1; i < sessions.size(); ++i)
        if (sessions[i].chosen_holdout().objective < sessions[pick].chosen_holdout().objective)
          pick = i;
      TunedInputs in;
      in.model = o->rule.model;
      in.scenarios = o->scenarios;
      in.set = &set;
      in.calibration = calibration;
      in.margin = o->margin;
      in.seed = static_cast<std::uint64_t>(o->seed);
      in.max_evals = o->max_evals;
      in.stop_signal = stop_sig;
      auto provenance = [&](const TuningSessionSummary& session) {
        return tuned_provenance(session, in);
      };
      const TuningSessionSummary& session = sessions[pick];
      const TuneResult& r = session.result;
      const SetScore& start_holdout = session.start_holdout;
      const SetScore& best_holdout = session.best_holdout;
      const ObserverProvenance p = provenance(session);
      const DecisionKind kind_written = kinds[pick];
      std::vector<std::string> inputs = o->calibrate;
      inputs.push_back(o->rule.model);
      inputs.push_back(o->scenarios);
      // The small outputs first: all of them are formatted before any is written.
      auto history_file = [&in](const TuneResult& r) {
        return history_csv(
            history_of(r),
            r.stopped ? "stopped " + stopped_text(in.stop_signal, r.evaluations, in.max_evals)
                      : std::string());
      };
      auto scores_of = [](const TuningSessionSummary& s) {
        std::string csv =
            "# format: hosmo-tune-scores/1\n"
            "set,stage,run,joint,onset_s,delay_ms,isolated,nrmse,false_alarms\n";
        add_score_rows(csv, "tuning", "start", s.result.start_score);
        add_score_rows(csv, "tuning", "optimum", s.result.best_score);
        add_score_rows(csv, "holdout", "start", s.start_holdout);
        add_score_rows(csv, "holdout", "optimum", s.best_holdout);
        if (s.result.has_local) {
          add_score_rows(csv, "tuning", "local", s.result.local_score);
          add_score_rows(csv, "holdout", "local", s.local_holdout);
        }
        return csv;
      };
      // Every output is formatted before the first is written.
      std::vector<std::pair<std::string, std::string>> files;
      auto add_files = [&](const TuningSessionSummary& s, DecisionKind k, bool per_kind) {
        auto at = [&](const std::string& path) { return per_kind ? kind_path(path, k) : path; };
        if (!o->history.empty()) files.emplace_back(at(o->history), history_file(s.result));
        if (!o->scores.empty()) files.emplace_back(at(o->scores), scores_of(s));
      };
      add_files(session, kind_written, false);
      if (kinds.size() > 1)
        for (std::size_t i = 0; i < sessions.size(); ++i) add_files(sessions[i], kinds[i], true);
      if (!root) {
        wait_for_root();
        return stop_sig != 0 ? 128 + stop_sig : 0;
      }
      if (kinds.size() > 1)
        for (std::size_t i = 0; i < sessions.size(); ++i)
          save_observer(kind_path(o->rule.out, kinds[i]), sessions[i].chosen(),
                        provenance(sessions[i]), inputs);
      save_observer(o->rule.out, session.chosen(), p, inputs);
      for (const auto& [path, text] : files) write_output(path, text);
      if (o->json) {
        Json j;
        j.begin_object()
            .string("format", "hosmo-tune-summary/1")
            .string("observer", observer_kind_name(kind))
            .string("decision", decision_kind_name(kind_written))
            .integer("evaluations", r.evaluations)
            .string("algorithm", r.algorithm)
            .integer("seed", o->seed)
            .string("out", o->rule.out)
            .string("chosen", p.tuning.chosen);
        if (r.stopped) j.string("stopped", p.tuning.stopped);
        j.begin_array("limit_excursions");
        for (const std::string& line : excursions) j.string(line);
        j.end_array();
        j.begin_object("tuning");
        json_score(j, "start", r.start_score);
        json_score(j, "optimum", r.best_score);
        if (r.has_local) json_score(j, "local", r.local_score);
        j.end_object().begin_object("holdout");
        json_score(j, "start", start_holdout);
        json_score(j, "optimum", best_holdout);
        if (r.has_local) json_score(j, "local", session.local_holdout);
        j.end_object();
        if (kinds.size() > 1) {
          j.begin_array("decisions");
          for (std::size_t i = 0; i < sessions.size(); ++i) {
            const SetScore& h = sessions[i].chosen_holdout();
            j.begin_object()
                .string("decision", decision_kind_name(kinds[i]))
                .string("out", kind_path(o->rule.out, kinds[i]))
                .string("chosen", sessions[i].chosen_name())
                .number("holdout_objective", h.objective)
                .number("holdout_mean_delay_s", h.mean_delay)
                .number("holdout_mean_nrmse", h.mean_nrmse)
                .integer("holdout_violations", h.violations)
                .integer("holdout_false_alarms", h.false_alarms)
                .end_object();
          }
          j.end_array();
        }
        j.end_object();
        std::printf("%s\n", j.text().c_str());
      }
      if (!quiet) {
        if (stop_sig != 0)
          std::fprintf(
              stderr, "tune: stopped %s; the summary and %s are of those (%s)\n",
              stopped_text(stop_sig, r.evaluations, o->max_evals).c_str(), o->rule.out.c_str(),
              !history_is_file || o->history.empty()
                  ? "its history is not in a file, so a rerun runs the whole search: give "
                    "--history FILE to be able to --resume"
                  : ("resume it with the same options and --resume " + o->history).c_str());
        for (std::size_t i = 0; i < resume_files.size() && i < sessions.size(); ++i) {
          const TuneResult& ri = sessions[i].result;
          // A history longer than this tune: its rows past the budget are
          // not used (a tune run with a larger --max-evals or --also-local).
          const std::string unused =
              !ri.stopped && static_cast<std::size_t>(ri.replayed) < resume_rows[i]
                  ? "; the other " + std::to_string(resume_rows[i] - ri.replayed) +
                        " are past this tune's " + std::to_string(ri.evaluations) +
                        " evaluations and not used (was it run with a larger --max-evals" +
                        (o->also_local ? "" : " or with --also-local") + "?)"
                  : std::string();
          std::fprintf(stderr,
                       "tune: resumed from %s: %d of its %zu evaluations given back, not "
                       "simulated again%s\n",
                       resume_files[i].c_str(), ri.replayed, resume_rows[i], unused.c_str());
        }
        std::fprintf(stderr,
                     "tune: %s, %d evaluations in %.1f s; tuning: %s -> %s; hold-out: %s -> %s "
                     "-> %s\n",
                     observer_kind_name(kind), r.evaluations, elapsed(),
                     summary(r.start_score).c_str(), summary(r.best_score).c_str(),
                     summary(start_holdout).c_str(), summary(best_holdout).c_str(),
                     o->rule.out.c_str());
        if (comm.size() > 1)
          std::fprintf(stderr,
                       "tune: %d MPI ranks x %d thread(s); rank 0 spent %.2f s (%.1f %%) in "
                       "collectives (messages and waiting for other ranks)\n",
                       comm.size(), pool.size(), comm.collective_seconds(),
                       100.0 * comm.collective_seconds() / std::max(1e-9, elapsed()));
        if (kinds.size() > 1) {
          std::fprintf(stderr,
                       "tune: decision kinds on the hold-out runs (the config each wrote):\n");
          for (std::size_t i = 0; i < sessions.size(); ++i)
            std::fprintf(stderr, "  %-9s %s -> %s%s\n", decision_kind_name(kinds[i]),
                         summary(sessions[i].chosen_holdout()).c_str(),
                         kind_path(o->rule.out, kinds[i]).c_str(),
                         i == pick ? "  (best: also written to --out)" : "");
        }
        if (r.has_local)
          std::fprintf(stderr,
                       "tune: --also-local: the local search from the start alone, %d "
                       "evaluations; tuning: %s; hold-out: %s\n",
                       r.local_evaluations, summary(r.local_score).c_str(),
                       summary(session.local_holdout).c_str());
        if (session.start_kept() && !r.has_local)
          std::fprintf(stderr,
                       "tune: the start is kept: the optimum scored worse than it on the hold-out "
                       "runs (J %.4g against %.4g), so %s holds the rule-based start\n",
                       best_holdout.objective, start_holdout.objective, o->rule.out.c_str());
        if (session.start_kept() && r.has_local)
          std::fprintf(stderr,
                       "tune: the start is kept: neither optimum scored below it on the hold-out "
                       "runs (J %.4g and %.4g against %.4g), so %s holds the rule-based start\n",
                       best_holdout.objective, session.local_holdout.objective,
                       start_holdout.objective, o->rule.out.c_str());
        if (session.choice == SessionChoice::local)
          std::fprintf(stderr,
                       "tune: the local search's optimum is kept: it scored below the optimum and "
                       "the start on the hold-out runs (J %.4g against %.4g and %.4g), so %s holds "
                       "it\n",
                       session.local_holdout.objective, best_holdout.objective,
                       start_holdout.objective, o->rule.out.c_str());
      }
      wait_for_root();
      return stop_sig != 0 ? 128 + stop_sig : 0;
    };
  });
}

}  // namespace hosmo::cli
