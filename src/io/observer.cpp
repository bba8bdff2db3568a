/// @file
/// `hosmo-observer/1` reader and writer.
#include "hosmo/io/observer.hpp"

#include <algorithm>
#include <cmath>

#include "hosmo/core/error.hpp"
#include "hosmo/io/csv.hpp"
#include "yaml_reader.hpp"

namespace hosmo {

using detail::emit_number;
using detail::emit_numbers;

void save_observer(const std::string& path, const ObserverConfig& c, const ObserverProvenance& p,
                   const std::vector<std::string>& inputs) {
  std::string err;
  if (!c.is_valid(&err)) throw InputError(path + ": refusing to write an invalid config: " + err);
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << "hosmo-observer/1";
  e << YAML::Key << "model" << YAML::Value << YAML::BeginMap << YAML::Key << "robot" << YAML::Value;
  detail::emit_robot(e, c.robot);
  e << YAML::EndMap;
  e << YAML::Key << "observer" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "kind" << YAML::Value << observer_kind_name(c.kind);
  e << YAML::Key << "sample_time" << YAML::Value, emit_number(e, c.sample_time);
  switch (c.kind) {
    case ObserverKind::super_twisting:
      e << YAML::Key << "discretization" << YAML::Value
        << (c.discretization == Discretization::implicit ? "implicit" : "explicit");
      e << YAML::Key << "lambda" << YAML::Value, emit_numbers(e, c.lambda);
      e << YAML::Key << "alpha" << YAML::Value, emit_numbers(e, c.alpha);
      break;
    case ObserverKind::sub_optimal:
      e << YAML::Key << "gain" << YAML::Value, emit_numbers(e, c.gain);
      e << YAML::Key << "alpha_star" << YAML::Value, emit_numbers(e, c.alpha_star);
      e << YAML::Key << "beta" << YAML::Value, emit_numbers(e, c.beta);
      e << YAML::Key << "differentiator_bound" << YAML::Value,
          emit_numbers(e, c.differentiator_bound);
      break;
    case ObserverKind::momentum:
      e << YAML::Key << "momentum_gain" << YAML::Value, emit_numbers(e, c.momentum_gain);
      break;
  }
  e << YAML::Key << "filter" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "p" << YAML::Value, emit_numbers(e, c.p);
  e << YAML::Key << "a" << YAML::Value, emit_numbers(e, c.a);
  // One stage is the paper's eq. (16) and writes no key (earlier files stay
  // byte-identical).
  if (c.filter_stages != 1) e << YAML::Key << "stages" << YAML::Value << c.filter_stages;
  e << YAML::EndMap;
  e << YAML::Key << "thresholds" << YAML::Value, emit_numbers(e, c.threshold);
  e << YAML::Key << "debounce" << YAML::Value << c.debounce;
  e << YAML::Key << "hold" << YAML::Value << c.hold;
  e << YAML::Key << "divergence_bound" << YAML::Value, emit_number(e, c.divergence_bound);
  // The paper's fixed thresholds write no decision section (the files of
  // earlier versions stay byte-identical).
  if (c.decision.kind != DecisionKind::threshold) {
    const DecisionConfig& d = c.decision;
    e << YAML::Key << "decision" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "kind" << YAML::Value << decision_kind_name(d.kind);
    switch (d.kind) {
      case DecisionKind::threshold:
        break;
      case DecisionKind::adaptive:
        e << YAML::Key << "t0" << YAML::Value, emit_numbers(e, d.t0);
        e << YAML::Key << "c" << YAML::Value, emit_numbers(e, d.c);
        e << YAML::Key << "noise_variance" << YAML::Value, emit_numbers(e, d.noise_variance);
        e << YAML::Key << "covariance" << YAML::Value << YAML::BeginSeq;
        for (long i = 0; i < d.covariance.rows(); ++i)
          emit_numbers(e, d.covariance.row(i).transpose());
        e << YAML::EndSeq;
        break;
      case DecisionKind::motion:
        e << YAML::Key << "t0" << YAML::Value, emit_numbers(e, d.t0);
        e << YAML::Key << "kv" << YAML::Value, emit_numbers(e, d.kv);
        e << YAML::Key << "ka" << YAML::Value, emit_numbers(e, d.ka);
        break;
      case DecisionKind::cusum:
        e << YAML::Key << "drift" << YAML::Value, emit_numbers(e, d.drift);
        e << YAML::Key << "limit" << YAML::Value, emit_numbers(e, d.limit);
        e << YAML::Key << "bias_time" << YAML::Value, emit_number(e, d.bias_time);
        break;
    }
    if (d.kind == DecisionKind::adaptive || d.kind == DecisionKind::motion)
      e << YAML::Key << "state_filter" << YAML::Value, emit_number(e, d.state_filter);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  e << YAML::Key << "provenance" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "tool_version" << YAML::Value << p.tool_version;
  e << YAML::Key << "model_file" << YAML::Value << p.model_file;
  e << YAML::Key << "model_sha256" << YAML::Value << p.model_sha256;
  e << YAML::Key << "rule" << YAML::Value << p.rule;
  e << YAML::Key << "threshold_margin" << YAML::Value, emit_number(e, p.threshold_margin);
  e << YAML::Key << "calibration" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : p.calibration)
    e << YAML::BeginMap << YAML::Key << "file" << YAML::Value << f.path << YAML::Key << "sha256"
      << YAML::Value << f.sha256 << YAML::Key << "samples" << YAML::Value << f.samples
      << YAML::EndMap;
  e << YAML::EndSeq;
  if (p.tuning.present) {
    const TuningProvenance& t = p.tuning;
    auto metrics = [&](const char* key, const TuningMetrics& m) {
      e << YAML::Key << key << YAML::Value << YAML::BeginMap;
      e << YAML::Key << "objective" << YAML::Value, emit_number(e, m.objective);
      e << YAML::Key << "runs" << YAML::Value << m.runs;
      e << YAML::Key << "events" << YAML::Value << m.events;
      e << YAML::Key << "false_alarms" << YAML::Value << m.false_alarms;
      e << YAML::Key << "missed" << YAML::Value << m.missed;
      e << YAML::Key << "not_isolated" << YAML::Value << m.not_isolated;
      e << YAML::Key << "diverged" << YAML::Value << m.diverged;
      if (m.late >= 0) e << YAML::Key << "late" << YAML::Value << m.late;
      // A mean over no event (every event missed, none scored) is undefined:
      // null, on purpose, never a silent NaN.
      auto maybe = [&](double v) {
        if (std::isnan(v))
          e << YAML::Null;
        else
          emit_number(e, v);
      };
      e << YAML::Key << "mean_delay_s" << YAML::Value, maybe(m.mean_delay);
      e << YAML::Key << "max_delay_s" << YAML::Value, maybe(m.max_delay);
      e << YAML::Key << "mean_nrmse" << YAML::Value, maybe(m.mean_nrmse);
      e << YAML::EndMap;
    };
    e << YAML::Key << "tuning" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "scenario_set" << YAML::Value << t.scenario_set;
    e << YAML::Key << "scenario_set_sha256" << YAML::Value << t.scenario_set_sha256;
    e << YAML::Key << "set_name" << YAML::Value << t.set_name;
    e << YAML::Key << "scenario_files" << YAML::Value << YAML::BeginSeq;
    for (const auto& f : t.scenario_files)
      e << YAML::BeginMap << YAML::Key << "file" << YAML::Value << f.path << YAML::Key << "sha256"
        << YAML::Value << f.sha256 << YAML::EndMap;
    e << YAML::EndSeq;
    e << YAML::Key << "seed" << YAML::Value << t.seed;
    e << YAML::Key << "algorithm" << YAML::Value << t.algorithm;
    e << YAML::Key << "evaluations" << YAML::Value << t.evaluations;
    e << YAML::Key << "threshold_margin" << YAML::Value, emit_numbers(e, t.threshold_margin);
    e << YAML::Key << "chosen" << YAML::Value << t.chosen;
    if (!t.stopped.empty()) e << YAML::Key << "stopped" << YAML::Value << t.stopped;
    metrics("start_tuning", t.start_tuning);
    metrics("optimum_tuning", t.best_tuning);
    metrics("start_holdout", t.start_holdout);
    metrics("optimum_holdout", t.best_holdout);
    if (t.has_local) {
      metrics("local_tuning", t.local_tuning);
      metrics("local_holdout", t.local_holdout);
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap << YAML::EndMap;
  write_file_atomic(path, std::string("# hosmo deployable observer config\n") + e.c_str() + "\n",
                    inputs);
}

ObserverConfig load_observer(const std::string& path) {
  detail::YamlMap top = detail::load_yaml_file(path);
  const std::string format = top.string("format");
  if (format != "hosmo-observer/1")
    throw top.error("format", "expected 'hosmo-observer/1', got '" + format + "'");
  ObserverConfig c;
  {
    auto m = top.map("model");
    auto r = m.map("robot");
    c.robot = detail::parse_robot(r);
    m.finish();
  }
  const long n = c.robot.joints;
  auto o = top.map("observer");
  const std::string kind = o.string("kind");
  if (kind == "super_twisting")
    c.kind = ObserverKind::super_twisting;
  else if (kind == "sub_optimal")
    c.kind = ObserverKind::sub_optimal;
  else if (kind == "momentum")
    c.kind = ObserverKind::momentum;
  else
    throw o.error("kind",
                  "unknown observer '" + kind + "' (valid: super_twisting, sub_optimal, momentum)");
  c.sample_time = o.number("sample_time");
  auto vec = [&](const char* key) { return detail::sized(o, key, n); };
  switch (c.kind) {
    case ObserverKind::super_twisting: {
      const std::string d = o.string("discretization", "implicit");
      if (d != "implicit" && d != "explicit")
        throw o.error("discretization", "must be 'implicit' or 'explicit'");
      c.discretization =
          d == "implicit" ? Discretization::implicit : Discretization::explicit_euler;
      c.lambda = vec("lambda");
      c.alpha = vec("alpha");
      break;
    }
    case ObserverKind::sub_optimal:
      c.gain = vec("gain");
      c.alpha_star = vec("alpha_star");
      c.beta = vec("beta");
      c.differentiator_bound = vec("differentiator_bound");
      break;
    case ObserverKind::momentum:
      c.momentum_gain = vec("momentum_gain");
      break;
  }
  {
    auto f = o.map("filter");
    c.p = detail::sized(f, "p", n);
    c.a = detail::sized(f, "a", n);
    c.filter_stages = f.small_integer("stages", 1);  // 1 or 2: is_valid() below
    f.finish();
  }
  c.threshold = vec("thresholds");
  c.debounce = o.small_integer("debounce", 1);
  c.hold = o.small_integer("hold", 0);
  c.divergence_bound = o.number("divergence_bound", 1.0);
  if (o.has("decision")) {
    auto d = o.map("decision");
    const std::string k = d.one_of(
        "kind",
        {{"threshold", "|dtau_i| > T_i, the paper's eq. (19)"},
         {"adaptive", "T0_i + c_i sqrt(noise_variance_i + [Phi Cov Phi^T]_ii)"},
         {"motion", "T0_i + kv_i |dq_i| + ka_i |ddq|"},
         {"cusum", "two-sided CUSUM on dtau_i/T_i less a bias estimate, with drift and limit"}});
    DecisionConfig& dc = c.decision;
    dc.kind = k == "adaptive" ? DecisionKind::adaptive
              : k == "motion" ? DecisionKind::motion
              : k == "cusum"  ? DecisionKind::cusum
                              : DecisionKind::threshold;
    if (dc.kind == DecisionKind::adaptive || dc.kind == DecisionKind::motion) {
      dc.t0 = detail::sized(d, "t0", n);
      dc.state_filter = d.number("state_filter", 0.01);
    }
    if (dc.kind == DecisionKind::adaptive) {
      dc.c = detail::sized(d, "c", n);
      dc.noise_variance = detail::sized(d, "noise_variance", n);
      const auto rows = d.matrix("covariance");
      const long P = c.robot.parameters.size();
      const std::string shape = "must be " + std::to_string(P) + " x " + std::to_string(P) +
                                " (one row and column per model parameter)";
      if (static_cast<long>(rows.size()) != P) throw d.error("covariance", shape);
      dc.covariance.resize(P, P);
      for (long i = 0; i < P; ++i) {
        if (static_cast<long>(rows[static_cast<std::size_t>(i)].size()) != P)
          throw d.error("covariance", shape);
        for (long j = 0; j < P; ++j)
          dc.covariance(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      }
    }
    if (dc.kind == DecisionKind::motion) {
      dc.kv = detail::sized(d, "kv", n);
      dc.ka = detail::sized(d, "ka", n);
    }
    if (dc.kind == DecisionKind::cusum) {
      dc.drift = detail::sized(d, "drift", n);
      dc.limit = detail::sized(d, "limit", n);
      dc.bias_time = d.number("bias_time", 0.0);
    }
    d.finish();
  }
  std::string err;
  std::string bad_field;
  if (!c.is_valid(&err, &bad_field)) {
    // The message cites the line of the field that breaks the rule.
    throw InputError::at(path, top.line_of_path(bad_field), "", err);
  }
  o.finish();
  if (top.has("provenance")) (void)top.raw("provenance");  // informational
  top.finish();
  return c;
}

}  // namespace hosmo
