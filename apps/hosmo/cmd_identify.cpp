/// @file
/// `hosmo identify` and `hosmo predict`: the identification stage.
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "hosmo/core/dispatch.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/ident/estimate.hpp"
#include "hosmo/ident/preprocess.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/model.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/robot.hpp"
#include "hosmo/io/scenario.hpp"
#include "hosmo/sim/simulator.hpp"

namespace hosmo::cli {

namespace {

struct IdentifyOptions {
  std::string robot, out, method = "ml", extras;
  std::vector<std::string> logs, validate;
  PreprocessOptions pre;
  bool no_filter_torque = false;
  bool quiet = false, json = false;
  int monte_carlo = 0;
  std::vector<double> position_noise;
  std::string scenario;
  long seed = 1;
};

PreprocessedLog load_and_preprocess(const std::string& path, const RobotDescription& robot,
                                    const PreprocessOptions& pre) {
  return preprocess(read_log(path, robot, 16), pre);
}

ValidationRecord record(const std::string& path, const PreprocessedLog& log, const Validation& v) {
  ValidationRecord r;
  r.file = {path, sha256_file(path), log.samples()};
  r.relative_error = v.relative_error;
  r.relative_error_total = v.relative_error_total;
  r.nrmse = v.nrmse;
  return r;
}

void add_preprocess_options(CLI::App* sub, PreprocessOptions& pre) {
  sub->add_option("--cutoff", pre.cutoff_hz, "Butterworth cut-off (Hz); default min(5 Hz, fs/10)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--order", pre.order, "Butterworth order, applied forward and backward")
      ->capture_default_str()
      ->check(CLI::Range(1, 12));
  sub->add_option("--decimate", pre.decimate,
                  "keep every k-th sample; default: rate about 10x cut-off")
      ->check(CLI::PositiveNumber);
  sub->add_option("--trim", pre.trim_s, "seconds dropped at each end; default 3/cut-off")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--use-logged-velocity", pre.use_logged_velocity,
                "differentiate the log's dq columns instead of q");
  sub->add_option(
         "--period", pre.period_s,
         "periodic excitation: average whole periods of this length (s) and weight the fit "
         "with the noise estimated from their spread (Swevers)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--skip-periods", pre.skip_periods, "with --period: periods dropped at the start")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--torque-sampled{false}", pre.torque_held,
                "the torques are sampled measurements, not commands held over each period "
                "(default: held, re-centred by half a sample)");
}

}  // namespace

void add_identify(CLI::App& app, Action& action) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* sub = app.add_subcommand(
      "identify",
      "Fits θ of τ = Φ(q, q̇, q̈)θ and its covariance from fault-free logs (paper §V-B).\n"
      "Example: hosmo identify --robot configs/robots/comau_smart3.yaml --out model.yaml "
      "datasets/comau/excitation.csv");
  sub->add_option("--robot", o->robot, "robot file (hosmo-robot/1)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out,-o", o->out, "model file to write (hosmo-model/1)")->required();
  sub->add_option("--method", o->method,
                  "ols | wls | ml | eiv (errors-in-variables ML: noise on the positions too)")
      ->capture_default_str()
      ->check(CLI::IsMember({"ols", "wls", "ml", "eiv"}));
  sub->add_option("--position-noise", o->position_noise,
                  "eiv: variance of the noise on each logged position (rad^2); default: from the "
                  "spread between periods (--period)");
  sub->add_option("--extras", o->extras, "extra regressor columns: any of coulomb,armature,offset");
  sub->add_option("--validate", o->validate, "held-out logs to report prediction errors on")
      ->check(CLI::ExistingFile);
  add_preprocess_options(sub, o->pre);
  sub->add_flag("--no-filter-torque", o->no_filter_torque, "do not low-pass the torques");
  sub->add_option("--monte-carlo", o->monte_carlo,
                  "repeat the fit N times and report E[θ], Var[θ] (Table II): new noise seeds of "
                  "--scenario, or a block bootstrap of the logs without it")
      ->check(CLI::Range(2, 100000));
  sub->add_option("--scenario", o->scenario, "scenario to re-simulate for --monte-carlo")
      ->check(CLI::ExistingFile);
  sub->add_option("--seed", o->seed, "seed of the Monte Carlo runs")->capture_default_str();
  sub->add_flag("--quiet,-q", o->quiet, "no summary on stderr");
  sub->add_flag("--json", o->json, "print the result as JSON on stdout");
  sub->add_option("logs", o->logs, "fault-free logs (CSV)")->required()->check(CLI::ExistingFile);
  sub->callback([&action, o] {
    action = [o]() -> int {
      OutputPlan plan;
      plan.input(o->robot);
      plan.input(o->scenario);
      for (const auto& f : o->logs) plan.input(f);
      for (const auto& f : o->validate) plan.input(f);
      plan.output(o->out, "--out");
      plan.check();
      const RobotDescription robot = load_robot(o->robot);
      const RegressorExtras extras = parse_extras(split_commas(o->extras), "--extras");
      o->pre.filter_torque = !o->no_filter_torque;
      std::vector<PreprocessedLog> logs;
      for (const auto& p : o->logs) logs.push_back(load_and_preprocess(p, robot, o->pre));
      const auto names = parameter_names(robot.joints, extras);
      const Regression reg = build_regression(robot, extras, logs);
      EstimateOptions eo;
      eo.method = o->method == "ols"   ? Method::ols
                  : o->method == "wls" ? Method::wls
                  : o->method == "eiv" ? Method::eiv
                                       : Method::ml;
      if (o->pre.period_s > 0) {
        // Noise of the averaged torques from the spread between periods: σ²/M per log, pooled.
        Eigen::VectorXd inv = Eigen::VectorXd::Zero(robot.joints);
        for (const auto& l : logs) inv += (l.noise_variance / l.periods).cwiseInverse();
        eo.known_noise_variance = inv.cwiseInverse() * static_cast<double>(logs.size());
      }
      Eigen::VectorXd position_noise;
      if (eo.method == Method::eiv) {
        if (!o->position_noise.empty()) {
          if (static_cast<int>(o->position_noise.size()) != robot.joints)
            throw InputError("--position-noise: expected " + std::to_string(robot.joints) +
                             " variances (one per joint)");
          position_noise =
              Eigen::Map<const Eigen::VectorXd>(o->position_noise.data(), robot.joints);
        } else if (o->pre.period_s > 0) {
          position_noise = Eigen::VectorXd::Zero(robot.joints);
          for (const auto& l : logs)
            position_noise += l.position_noise_variance / static_cast<double>(logs.size());
        } else {
          throw InputError(
              "--method eiv needs the position noise: give --position-noise or --period");
        }
      }
      const Estimate est =
          eo.method == Method::eiv
              ? estimate_errors_in_variables(robot, extras, logs, names, eo, position_noise)
              : estimate(reg, names, eo);

      ModelFile m;
      m.robot = robot;
      m.extras = extras;
      m.names = names;
      m.values = est.theta;
      m.covariance = est.covariance;
      m.noise_variance = est.noise_variance;
      if (o->pre.period_s > 0) {
        Eigen::VectorXd v = Eigen::VectorXd::Zero(robot.joints);
        for (const auto& l : logs) v += l.noise_variance / static_cast<double>(logs.size());
        m.noise_variance = v;  // per-sample torque noise from the periods, not the fit residual
        m.warnings.clear();
      }
      m.method = method_name(est.method);
      m.samples = reg.samples();
      m.condition_number = est.identifiability.condition_number;
      m.rank = est.identifiability.rank;
      m.correlation_lag = est.correlation_lag;
      m.cutoff_hz = logs.front().cutoff_hz;
      m.filter_order = o->pre.order;
      m.decimate = logs.front().decimate;
      m.tool_version = HOSMO_VERSION;
      RobotDescription ident = m.identified_robot();
      m.min_inertia_eigenvalue = min_inertia_eigenvalue(ident, est.theta);
      if (!(m.min_inertia_eigenvalue > 0))
        m.warnings.push_back(
            "identified B(q) is not positive definite somewhere (smallest eigenvalue " +
            std::to_string(m.min_inertia_eigenvalue) + "): excite the inertias better");
      for (int i = 0; i < robot.joints; ++i)
        if (est.theta(2 * robot.joints + i) < 0)
          m.warnings.push_back(names[static_cast<std::size_t>(2 * robot.joints + i)] +
                               " (viscous friction) is negative");
      if (est.identifiability.condition_number > 1e4)
        m.warnings.push_back("condition number " +
                             std::to_string(est.identifiability.condition_number) +
                             " is high: the excitation is poor");
      for (std::size_t i = 0; i < logs.size(); ++i) {
        const Regression r1 = build_regression(robot, extras, {logs[i]});
        m.inputs.push_back({o->logs[i], sha256_file(o->logs[i]), logs[i].samples()});
        m.fit.push_back(record(o->logs[i], logs[i], validate(r1, est.theta)));
      }
      for (const auto& p : o->validate) {
        PreprocessOptions pv = o->pre;
        pv.cutoff_hz = m.cutoff_hz;
        const PreprocessedLog l = load_and_preprocess(p, robot, pv);
        m.validation.push_back(
            record(p, l, validate(build_regression(robot, extras, {l}), est.theta)));
      }
      if (o->monte_carlo > 0) {
        Eigen::MatrixXd runs(est.theta.size(), o->monte_carlo);
        const bool tty = stderr_is_terminal() && !o->quiet;
        if (!o->scenario.empty()) {
          Scenario sc = load_scenario(o->scenario);
          if (sc.robot.joints != robot.joints)
            throw InputError(o->scenario + ": scenario robot has " +
                             std::to_string(sc.robot.joints) + " joints, the robot file " +
                             std::to_string(robot.joints));
          for (int r = 0; r < o->monte_carlo; ++r) {
            sc.seed = static_cast<std::uint64_t>(o->seed) + static_cast<std::uint64_t>(r);
            const SimulationResult sim = simulate(sc);
            JointLog jl;
            jl.source = o->scenario;
            jl.t = sim.t, jl.q = sim.q, jl.tau = sim.tau;
            const PreprocessedLog pl = preprocess(jl, o->pre);
            runs.col(r) =
                eo.method == Method::eiv
                    ? estimate_errors_in_variables(robot, extras, {pl}, names, eo, position_noise)
                          .theta
                    : hosmo::estimate(build_regression(robot, extras, {pl}), names, eo).theta;
            if (tty) std::fprintf(stderr, "\rmonte carlo: %d/%d", r + 1, o->monte_carlo);
          }
          m.monte_carlo_kind = "simulation";
        } else {
          if (eo.method == Method::eiv)
            throw InputError(
                "--monte-carlo with --method eiv needs --scenario (no bootstrap for eiv)");
          runs = bootstrap(reg, names, eo, o->monte_carlo,
                           std::max<long>(50, 4L * est.correlation_lag),
                           static_cast<std::uint64_t>(o->seed));
          m.monte_carlo_kind = "bootstrap";
        }
        if (tty) std::fprintf(stderr, "\n");
        m.monte_carlo_runs = o->monte_carlo;
        m.monte_carlo_mean = runs.rowwise().mean();
        m.monte_carlo_variance =
            ((runs.colwise() - m.monte_carlo_mean).array().square().rowwise().sum() /
             (o->monte_carlo - 1))
                .matrix();
        {  // the Table II report is data: stdout, also with --quiet
          std::printf("Monte Carlo (%s, %d runs): E and Var of the estimates\n",
                      m.monte_carlo_kind.c_str(), o->monte_carlo);
          std::printf("%-10s", "theta");
          for (const auto& nm : names) std::printf(" %11s", nm.c_str());
          std::printf("\n%-10s", "E[theta]");
          for (long i = 0; i < runs.rows(); ++i) std::printf(" %11.5g", m.monte_carlo_mean(i));
          std::printf("\n%-10s", "Var[theta]");
          for (long i = 0; i < runs.rows(); ++i) std::printf(" %11.3g", m.monte_carlo_variance(i));
          std::printf("\n");
        }
      }
      std::vector<std::string> inputs = o->logs;
      inputs.insert(inputs.end(), o->validate.begin(), o->validate.end());
      inputs.push_back(o->robot);
      save_model(o->out, m, inputs);

      if (o->json) {
        std::printf(
            "{\"method\": \"%s\", \"samples\": %ld, \"condition_number\": %.6g, \"parameters\": {",
            m.method.c_str(), m.samples, m.condition_number);
        for (std::size_t i = 0; i < names.size(); ++i)
          std::printf("%s\"%s\": {\"value\": %.17g, \"std\": %.6g}", i ? ", " : "",
                      names[i].c_str(), m.values(static_cast<long>(i)),
                      std::sqrt(m.covariance(static_cast<long>(i), static_cast<long>(i))));
        std::printf("}, \"noise_variance\": [");
        for (long i = 0; i < m.noise_variance.size(); ++i)
          std::printf("%s%.6g", i ? ", " : "", m.noise_variance(i));
        std::printf("], \"validation\": [");
        for (std::size_t i = 0; i < m.validation.size(); ++i)
          std::printf("%s{\"file\": \"%s\", \"relative_error_total\": %.6g}", i ? ", " : "",
                      m.validation[i].file.path.c_str(), m.validation[i].relative_error_total);
        std::printf("]}\n");
      }
      if (!o->quiet) {
        std::fprintf(stderr,
                     "identify: %s, %ld samples from %zu log(s), cond(Φ) = %.3g, cut-off %.3g Hz\n",
                     m.method.c_str(), m.samples, logs.size(), m.condition_number, m.cutoff_hz);
        std::fprintf(stderr, "  %-8s %14s %12s\n", "param", "value", "std");
        for (std::size_t i = 0; i < names.size(); ++i)
          std::fprintf(stderr, "  %-8s %14.6g %12.3g\n", names[i].c_str(),
                       m.values(static_cast<long>(i)),
                       std::sqrt(m.covariance(static_cast<long>(i), static_cast<long>(i))));
        for (const auto& v : m.validation)
          std::fprintf(stderr, "  validation %s: relative torque error %.4f\n", v.file.path.c_str(),
                       v.relative_error_total);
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
    bool quiet = false;
  };
  auto o = std::make_shared<PredictOptions>();
  CLI::App* sub = app.add_subcommand(
      "predict",
      "Inverse dynamics of a model along a log's motion: writes t, tau1..n (the log's torques "
      "after "
      "the same preprocessing) and tau_pred1..n.\n"
      "Example: hosmo predict --model model.yaml --out pred.csv datasets/comau/paper_exp.csv");
  auto* model =
      sub->add_option("--model", o->model, "model file (hosmo-model/1)")->check(CLI::ExistingFile);
  auto* robot =
      sub->add_option("--robot", o->robot,
                      "use a robot file's nominal parameters instead of a model (to compare "
                      "with published parameters)")
          ->check(CLI::ExistingFile);
  model->excludes(robot);
  sub->add_option("--out,-o", o->out, "output CSV; '-' for standard output")->required();
  sub->add_flag("--quiet,-q", o->quiet, "no summary on stderr");
  sub->add_option("log", o->log, "log (CSV)")->required()->check(CLI::ExistingFile);
  add_preprocess_options(sub, o->pre);
  sub->callback([&action, o] {
    action = [o]() -> int {
      if (o->model.empty() == o->robot.empty())
        throw InputError("predict: give exactly one of --model or --robot");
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
      if (pre.cutoff_hz <= 0) pre.cutoff_hz = m.cutoff_hz;
      if (pre.decimate <= 0) pre.decimate = 1;
      const PreprocessedLog l = load_and_preprocess(o->log, robot, pre);
      const Regression reg = build_regression(robot, m.extras, {l});
      const Eigen::VectorXd pred = reg.A * m.values;
      CsvTable t;
      t.comments = {"format: hosmo-prediction/1", "model: " + o->model, "log: " + o->log};
      t.add("t", std::vector<double>(l.t.data(), l.t.data() + l.t.size()));
      const int n = robot.joints;
      for (int i = 0; i < n; ++i) {
        std::vector<double> c(static_cast<std::size_t>(l.samples()));
        for (long k = 0; k < l.samples(); ++k) c[static_cast<std::size_t>(k)] = reg.y(k * n + i);
        t.add("tau" + std::to_string(i + 1), c);
      }
      for (int i = 0; i < n; ++i) {
        std::vector<double> c(static_cast<std::size_t>(l.samples()));
        for (long k = 0; k < l.samples(); ++k) c[static_cast<std::size_t>(k)] = pred(k * n + i);
        t.add("tau_pred" + std::to_string(i + 1), c);
      }
      write_output(o->out, format_csv(t));
      if (o->quiet) return 0;
      const Validation v = validate(reg, m.values);
      std::fprintf(stderr,
                   "predict: %ld samples, relative torque error %.4f (per joint:", l.samples(),
                   v.relative_error_total);
      for (long i = 0; i < v.relative_error.size(); ++i)
        std::fprintf(stderr, " %.4f", v.relative_error(i));
      std::fprintf(stderr, ") -> %s\n", o->out.c_str());
      return 0;
    };
  });
}

}  // namespace hosmo::cli
