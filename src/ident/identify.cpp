/// @file
/// The identification pipeline (see identify.hpp).  Moved out of the CLI
/// unchanged: the same calls in the same order give the same bytes.
#include "hosmo/ident/identify.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>

#include "hosmo/core/error.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/core/number.hpp"

namespace hosmo {

namespace {

ValidationRecord record(const LogInput& in, const PreprocessedLog& log, const Validation& v) {
  ValidationRecord r;
  r.file = {in.path, in.sha256, log.samples()};
  r.relative_error = v.relative_error;
  r.relative_error_total = v.relative_error_total;
  r.nrmse = v.nrmse;
  return r;
}

}  // namespace

void nominal_prior(const RobotDescription& robot, const RegressorExtras& extras,
                   const std::vector<std::string>& names, Eigen::VectorXd& mean,
                   Eigen::VectorXd& variance) {
  RobotDescription nominal = robot;
  if (robot.is_spatial() && !(robot.extras == extras)) {
    nominal.extras = extras;
    set_nominal_base_parameters(nominal);
  }
  const long p = static_cast<long>(names.size());
  mean = Eigen::VectorXd::Zero(p);
  variance = Eigen::VectorXd::Zero(p);
  for (long j = 0; j < p; ++j) {
    const auto& pn = nominal.parameter_names;
    const auto it = std::find(pn.begin(), pn.end(), names[static_cast<std::size_t>(j)]);
    if (it == pn.end()) continue;
    const long k = it - pn.begin();
    mean(j) = nominal.parameters(k);
    variance(j) = k < nominal.variances.size() ? nominal.variances(k) : 0.0;
  }
}

IdentifySummary identify(const RobotDescription& robot, const std::vector<LogInput>& inputs,
                         const std::vector<LogInput>& validation, const IdentifyOptions& o) {
  if (inputs.empty()) throw InputError("identify: no log to fit");
  const RegressorExtras& extras = o.extras;
  const PreprocessOptions& pre = o.preprocess;
  std::vector<PreprocessedLog> logs;
  for (const auto& in : inputs) logs.push_back(preprocess(in.log, pre));
  const std::vector<std::string> names = with_model(
      robot, Eigen::VectorXd(), extras, [](const auto& model) { return model.parameter_names(); });
  const Regression reg = build_regression(robot, extras, logs);
  EstimateOptions eo;
  eo.method = o.method;
  if (o.prior_weight > 0) {
    nominal_prior(robot, extras, names, eo.prior_mean, eo.prior_variance);
    if (!(eo.prior_variance.array() > 0).any())
      throw InputError(robot.source +
                       ": --prior needs nominal variances (parameters.variances, or "
                       "nominal_relative_variance for a spatial arm); none is given");
    eo.prior_variance /= o.prior_weight;
  }
  if (pre.period_s > 0) {
    // Noise of the averaged torques from the spread between periods: σ²/M per log, pooled.
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(robot.joints);
    for (const auto& l : logs) inv += (l.noise_variance / l.periods).cwiseInverse();
    eo.known_noise_variance = inv.cwiseInverse() * static_cast<double>(logs.size());
  }
  Eigen::VectorXd position_noise;
  if (eo.method == Method::eiv) {
    if (o.position_noise.size() > 0) {
      if (o.position_noise.size() != robot.joints)
        throw InputError("--position-noise: expected " + std::to_string(robot.joints) +
                         " variances (one per joint)");
      position_noise = o.position_noise;
    } else if (pre.period_s > 0) {
      position_noise = Eigen::VectorXd::Zero(robot.joints);
      for (const auto& l : logs)
        position_noise += l.position_noise_variance / static_cast<double>(logs.size());
    } else {
      throw InputError("--method eiv needs the position noise: give --position-noise or --period");
    }
  }
  IdentifySummary s;
  s.logs = static_cast<int>(logs.size());
  s.estimate = eo.method == Method::eiv
                   ? estimate_errors_in_variables(robot, extras, logs, names, eo, position_noise)
                   : estimate(reg, names, eo);
  const Estimate& est = s.estimate;

  ModelFile& m = s.model;
  m.robot = robot;
  m.extras = extras;
  m.names = names;
  m.base = base_for(robot, extras);
  m.values = est.theta;
  m.covariance = est.covariance;
  m.noise_variance = est.noise_variance;
  if (pre.period_s > 0) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(robot.joints);
    for (const auto& l : logs) v += l.noise_variance / static_cast<double>(logs.size());
    m.noise_variance = v;  // per-sample torque noise from the periods, not the fit residual
    m.warnings.clear();
  }
  m.method = o.prior_weight > 0 ? "map" : method_name(est.method);
  m.samples = reg.samples();
  m.condition_number = est.identifiability.condition_number;
  m.rank = est.identifiability.rank;
  m.correlation_lag = est.correlation_lag;
  m.cutoff_hz = logs.front().cutoff_hz;
  m.filter_order = pre.order;
  m.decimate = logs.front().decimate;
  m.tool_version = o.tool_version;
  const RobotDescription ident = m.identified_robot();
  m.min_inertia_eigenvalue = min_inertia_eigenvalue(ident, est.theta);
  if (!(m.min_inertia_eigenvalue > 0))
    m.warnings.push_back(
        "identified B(q) is not positive definite somewhere (smallest eigenvalue " +
        format_significant(m.min_inertia_eigenvalue) + "): excite the inertias better");
  for (std::size_t i = 0; i < names.size(); ++i) {
    // planar: γ_{2n+1..3n}; spatial: fv_i (a base parameter of its own)
    const bool viscous = robot.is_spatial() ? names[i].rfind("fv", 0) == 0
                                            : i >= 2 * static_cast<std::size_t>(robot.joints) &&
                                                  i < 3 * static_cast<std::size_t>(robot.joints);
    if (viscous && est.theta(static_cast<long>(i)) < 0)
      m.warnings.push_back(names[i] + " (viscous friction) is negative");
  }
  if (!est.identifiability.held_by_prior.empty()) {
    std::string list;
    for (const auto& h : est.identifiability.held_by_prior) list += (list.empty() ? "" : ", ") + h;
    m.warnings.push_back("not excited by these logs, held by the robot file's prior: " + list +
                         ". To excite them: " + est.identifiability.advice);
  }
  if (est.identifiability.condition_number > 1e4)
    m.warnings.push_back("condition number " +
                         format_significant(est.identifiability.condition_number) +
                         " is high: the excitation is poor");
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const Regression r1 = build_regression(robot, extras, {logs[i]});
    m.inputs.push_back({inputs[i].path, inputs[i].sha256, logs[i].samples()});
    m.fit.push_back(record(inputs[i], logs[i], validate(r1, est.theta)));
  }
  for (const auto& in : validation) {
    PreprocessOptions pv = pre;
    pv.cutoff_hz = m.cutoff_hz;
    const PreprocessedLog l = preprocess(in.log, pv);
    m.validation.push_back(
        record(in, l, validate(build_regression(robot, extras, {l}), est.theta)));
  }
  if (o.monte_carlo > 0) {
    if (o.monte_carlo < 2) throw InputError("--monte-carlo: needs at least 2 runs");
    Eigen::MatrixXd runs(est.theta.size(), o.monte_carlo);
    if (o.simulate) {
      std::mutex progress_mutex;
      int done = 0;
      auto run = [&](long r) {
        const PreprocessedLog pl =
            preprocess(o.simulate(o.seed + static_cast<std::uint64_t>(r)), pre);
        runs.col(r) =  // each run its own column
            eo.method == Method::eiv
                ? estimate_errors_in_variables(robot, extras, {pl}, names, eo, position_noise).theta
                : hosmo::estimate(build_regression(robot, extras, {pl}), names, eo).theta;
        const std::lock_guard<std::mutex> lock(progress_mutex);
        ++done;
        if (o.progress) o.progress(done, o.monte_carlo);
      };
      if (o.parallel_for)
        o.parallel_for(o.monte_carlo, run);
      else
        for (long r = 0; r < o.monte_carlo; ++r) run(r);
      m.monte_carlo_kind = "simulation";
    } else {
      if (eo.method == Method::eiv)
        throw InputError("--monte-carlo with --method eiv needs --scenario (no bootstrap for eiv)");
      runs = bootstrap(reg, names, eo, o.monte_carlo, std::max<long>(50, 4L * est.correlation_lag),
                       o.seed, o.parallel_for);
      m.monte_carlo_kind = "bootstrap";
    }
    m.monte_carlo_runs = o.monte_carlo;
    m.monte_carlo_mean = runs.rowwise().mean();
    m.monte_carlo_variance =
        ((runs.colwise() - m.monte_carlo_mean).array().square().rowwise().sum() /
         (o.monte_carlo - 1))
            .matrix();
    s.runs = std::move(runs);
  }
  return s;
}

Prediction predict(const ModelFile& m, const JointLog& log, PreprocessOptions pre) {
  const RobotDescription robot = m.identified_robot();
  if (pre.cutoff_hz <= 0) pre.cutoff_hz = m.cutoff_hz;
  if (pre.decimate <= 0) pre.decimate = 1;
  const PreprocessedLog l = preprocess(log, pre);
  const Regression reg = build_regression(robot, m.extras, {l});
  const Eigen::VectorXd pred = reg.A * m.values;
  const int n = robot.joints;
  Prediction p;
  p.t = l.t;
  p.tau.resize(l.samples(), n);
  p.tau_pred.resize(l.samples(), n);
  for (long k = 0; k < l.samples(); ++k)
    for (int i = 0; i < n; ++i) {
      p.tau(k, i) = reg.y(k * n + i);
      p.tau_pred(k, i) = pred(k * n + i);
    }
  p.validation = validate(reg, m.values);
  return p;
}

}  // namespace hosmo
