/// @file
/// The identification pipeline (see identify.hpp).  Moved out of the CLI
/// unchanged: the same calls in the same order give the same bytes.
#include "hosmo/ident/identify.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

#include "hosmo/core/error.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/core/number.hpp"
#include "hosmo/core/spatial_model.hpp"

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

EstimateOptions estimate_options(const RobotDescription& robot, const RegressorExtras& extras,
                                 const std::vector<std::string>& names,
                                 const std::vector<PreprocessedLog>& logs,
                                 const IdentifyOptions& o) {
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
  if (o.preprocess.period_s > 0) {
    // Noise of the averaged torques from the spread between periods: σ²/M per log, pooled.
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(robot.joints);
    for (const auto& l : logs) inv += (l.noise_variance / l.periods).cwiseInverse();
    eo.known_noise_variance = inv.cwiseInverse() * static_cast<double>(logs.size());
  }
  return eo;
}

}  // namespace

std::string extras_name(const RegressorExtras& e) {
  std::string s;
  for (auto [on, name] : {std::pair{e.coulomb, "coulomb"}, std::pair{e.armature, "armature"},
                          std::pair{e.offset, "offset"}})
    if (on) s += (s.empty() ? "" : ",") + std::string(name);
  return s.empty() ? "none" : s;
}

namespace {

double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd x = a.array() - a.mean(), y = b.array() - b.mean();
  const double d = std::sqrt(x.squaredNorm() * y.squaredNorm());
  return d > 0 ? x.dot(y) / d : 0.0;
}

}  // namespace

ResidualDiagnostic residual_diagnostic(const Regression& reg, const Eigen::VectorXd& theta,
                                       const std::vector<PreprocessedLog>& logs) {
  const int n = reg.joints;
  const long m = reg.samples();
  const Eigen::VectorXd r = reg.y - reg.A * theta;
  ResidualDiagnostic d;
  d.sign_velocity.resize(n);
  d.acceleration.resize(n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd ri(m), sv(m), ac(m);
    long k = 0;
    for (const auto& l : logs)
      for (long j = 0; j < l.samples(); ++j, ++k) {
        ri(k) = r(k * n + i);
        sv(k) = l.dq(i, j) > 0 ? 1.0 : (l.dq(i, j) < 0 ? -1.0 : 0.0);
        ac(k) = l.ddq(i, j);
      }
    d.sign_velocity(i) = correlation(ri, sv);
    d.acceleration(i) = correlation(ri, ac);
  }
  return d;
}

ExtrasSelection select_extras(const RobotDescription& robot,
                              const std::vector<PreprocessedLog>& logs, const IdentifyOptions& o) {
  if (o.method == Method::eiv)
    throw InputError(
        "--extras auto (the default) needs --method ml, wls or ols (the selection refits every "
        "candidate); with eiv give --extras none or a list such as coulomb (an ml fit's "
        "'--extras auto' prints the one it picks)");
  ExtrasSelection sel;
  for (int mask : {0, 1, 2, 4, 3, 5, 6, 7}) {  // none, c, a, o, ca, co, ao, cao
    ExtrasCandidate c;
    c.extras.coulomb = (mask & 1) != 0;
    c.extras.armature = (mask & 2) != 0;
    c.extras.offset = (mask & 4) != 0;
    const std::vector<std::string> names =
        with_model(robot, Eigen::VectorXd(), c.extras,
                   [](const auto& model) { return model.parameter_names(); });
    c.parameters = static_cast<int>(names.size());
    const Regression reg = build_regression(robot, c.extras, logs);
    try {
      const Estimate est = estimate(reg, names, estimate_options(robot, c.extras, names, logs, o));
      const int n = reg.joints;
      const long m = reg.samples();
      const Eigen::VectorXd r = reg.y - reg.A * est.theta;
      c.residual_variance.resize(n);
      for (int i = 0; i < n; ++i) {
        double ss = 0;
        for (long k = 0; k < m; ++k) ss += r(k * n + i) * r(k * n + i);
        c.residual_variance(i) = ss / static_cast<double>(m);
      }
      c.correlation_lag = est.correlation_lag;
      c.identifiable = true;
    } catch (const InputError& e) {
      c.note = e.what();
    }
    sel.candidates.push_back(std::move(c));
  }
  // The filtered, decimated residual is correlated over `lag` samples, so
  // the log holds about m / lag independent samples: BIC with m (the
  // textbook form) would reward a term that only fits that correlation.
  // The lag is the richest identifiable candidate's (its residual is the
  // closest to the noise alone), one m_eff for every candidate.
  long m = 0;  // samples of every log (the rows of each candidate's regression / n)
  for (const auto& l : logs) m += l.samples();
  const int n = robot.joints;
  int lag = 1;
  for (auto it = sel.candidates.rbegin(); it != sel.candidates.rend(); ++it)
    if (it->identifiable) {
      lag = std::max(1, it->correlation_lag);
      break;
    }
  sel.effective_samples = static_cast<double>(m) / lag;
  for (ExtrasCandidate& c : sel.candidates) {
    if (!c.identifiable) continue;
    double fit = 0;
    for (int i = 0; i < n; ++i)
      fit += sel.effective_samples * std::log(std::max(c.residual_variance(i), 1e-300));
    c.bic = fit + c.parameters * std::log(sel.effective_samples * n);
  }
  for (std::size_t i = 0; i < sel.candidates.size(); ++i)
    if (sel.candidates[i].identifiable &&
        (sel.chosen < 0 ||
         sel.candidates[i].bic < sel.candidates[static_cast<std::size_t>(sel.chosen)].bic))
      sel.chosen = static_cast<int>(i);
  if (sel.chosen < 0)
    throw InputError(
        "--extras auto: no candidate model is identifiable from these logs (the paper's base set "
        "is not either): " +
        sel.candidates.front().note);
  const ExtrasCandidate& best = sel.candidates[static_cast<std::size_t>(sel.chosen)];
  const ExtrasCandidate& none = sel.candidates.front();
  // The runner-up, to say by how much the choice won.
  double second = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < sel.candidates.size(); ++i)
    if (static_cast<int>(i) != sel.chosen && sel.candidates[i].identifiable)
      second = std::min(second, sel.candidates[i].bic);
  sel.reason = "chose '" + extras_name(best.extras) + "' (" + std::to_string(best.parameters) +
               " parameters): the least BIC";
  if (std::isfinite(second))
    sel.reason += ", " + format_significant(second - best.bic) + " below the next candidate";
  if (sel.chosen != 0 && none.identifiable)
    sel.reason += "; its residual variance is " +
                  format_significant(
                      100 * (1 - best.residual_variance.sum() / none.residual_variance.sum())) +
                  " % below the base set's";
  else if (sel.chosen == 0)
    sel.reason += ": no extra term lowers the residual enough to pay for its parameters";
  return sel;
}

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

namespace {
/// A log against its robot file (check_log_rate, and check_log_positions for
/// a spatial arm's limits): throws on a unit error, appends the warnings.
void check_log(const JointLog& log, const RobotDescription& robot,
               std::vector<std::string>& warnings) {
  if (std::string w = check_log_rate(log, robot.sample_time); !w.empty())
    warnings.push_back(std::move(w));
  if (robot.is_spatial())
    for (auto& w :
         check_log_positions(log, robot.spatial->position_min, robot.spatial->position_max))
      warnings.push_back(std::move(w));
}
}  // namespace

IdentifySummary identify(const RobotDescription& robot, const std::vector<LogInput>& inputs,
                         const std::vector<LogInput>& validation, const IdentifyOptions& o) {
  if (inputs.empty()) throw InputError("identify: no log to fit");
  const PreprocessOptions& pre = o.preprocess;
  // A unit error in the stamps fails here, before any work; stamps or angles
  // that look wrong are warnings.
  std::vector<std::string> log_warnings;
  for (const auto* group : {&inputs, &validation})
    for (const auto& in : *group) check_log(in.log, robot, log_warnings);
  std::vector<PreprocessedLog> logs;
  for (const auto& in : inputs) logs.push_back(preprocess(in.log, pre));
  std::optional<ExtrasSelection> selection;
  if (o.select_extras) selection = select_extras(robot, logs, o);
  const RegressorExtras extras =
      selection ? selection->candidates[static_cast<std::size_t>(selection->chosen)].extras
                : o.extras;
  const std::vector<std::string> names = with_model(
      robot, Eigen::VectorXd(), extras, [](const auto& model) { return model.parameter_names(); });
  const Regression reg = build_regression(robot, extras, logs);
  const EstimateOptions eo = estimate_options(robot, extras, names, logs, o);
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
  s.selection = std::move(selection);
  s.logs = static_cast<int>(logs.size());
  s.estimate = eo.method == Method::eiv
                   ? estimate_errors_in_variables(robot, extras, logs, names, eo, position_noise)
                   : estimate(reg, names, eo);
  if (o.physical) {
    if (!robot.is_spatial())
      throw InputError(robot.source +
                       ": --physical needs a spatial arm (a URDF or DH robot file): a planar arm's "
                       "parameters are not per-link inertias; use --prior");
    if (o.monte_carlo > 0)
      throw InputError(
          "--physical with --monte-carlo: not supported (the runs would be fitted "
          "without the constraint); run them without --physical");
    PhysicalOptions po;
    po.prior_mean = select_standard(robot.joints, robot.spatial->standard, extras);
    po.prior_variance = Eigen::VectorXd::Zero(po.prior_mean.size());
    if (o.physical_prior_weight > 0)
      po.prior_variance = select_standard(robot.joints, robot.spatial->standard_variance, extras) /
                          o.physical_prior_weight;
    s.unconstrained_theta = s.estimate.theta;
    s.physical = physical_fit(reg, *base_for(robot, extras), s.estimate.noise_variance,
                              s.estimate.theta, extras, robot.joints, po);
    s.estimate.theta = s.physical->beta;
  }
  const Estimate& est = s.estimate;
  s.residuals = residual_diagnostic(reg, est.theta, logs);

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
  if (s.physical) {
    m.method += "+physical";
    if (!s.physical->converged)
      m.warnings.push_back(
          "--physical: the fit stopped at its iteration limit (" +
          std::to_string(s.physical->iterations) +
          " over two starts): every link is a rigid body, but the optimum may lie further; its "
          "data cost is " +
          format_significant(s.physical->data_cost) + " against " +
          format_significant(s.physical->unconstrained_data_cost) + " unconstrained");
    if (!s.physical->infeasible_links.empty()) {
      std::string list;
      for (int l : s.physical->infeasible_links)
        list += (list.empty() ? "" : ", ") + std::to_string(l);
      m.warnings.push_back(
          "--physical: without the constraint, the standard set nearest the nominal one is not a "
          "rigid body for link(s) " +
          list + "; the physically consistent fit raises the data cost by " +
          format_significant(100 * (s.physical->data_cost - s.physical->unconstrained_data_cost) /
                             std::max(s.physical->unconstrained_data_cost, 1e-300)) +
          " %");
    }
  }
  m.warnings.insert(m.warnings.begin(), log_warnings.begin(), log_warnings.end());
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
  Prediction p;
  check_log(log, robot, p.warnings);
  const PreprocessedLog l = preprocess(log, pre);
  const Regression reg = build_regression(robot, m.extras, {l});
  const Eigen::VectorXd pred = reg.A * m.values;
  const int n = robot.joints;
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
