/// @file
/// The tuner's objective: replay, alarms from the estimate, scoring.
#include "hosmo/tune/objective.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <type_traits>

namespace hosmo {

namespace {

/// The bytes of run scores between ranks: the values as they are in memory
/// (every rank is the same program on the same machine type), so a score
/// crosses ranks bit for bit.
class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes.append(p, sizeof v);
  }
  void put(const std::string& v) {
    put(static_cast<std::uint64_t>(v.size()));
    bytes += v;
  }
  template <class V>
  void put_vector(const V& v) {
    put(static_cast<std::int64_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) put(v(i));
  }
  std::string bytes;
};

class Reader {
 public:
  explicit Reader(const std::string& b) : bytes_(b) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    if (at_ + sizeof(T) > bytes_.size()) throw std::runtime_error("short run-score message");
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string get_string() {
    const auto n = static_cast<std::size_t>(get<std::uint64_t>());
    if (at_ + n > bytes_.size()) throw std::runtime_error("short run-score message");
    std::string v = bytes_.substr(at_, n);
    at_ += n;
    return v;
  }
  template <class V>
  void get_vector(V& v) {
    v.resize(get<std::int64_t>());
    for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = get<typename V::Scalar>();
  }
  [[nodiscard]] bool done() const { return at_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  std::size_t at_ = 0;
};

void put_score(Writer& w, const RunScore& s) {
  w.put(s.name);
  w.put(static_cast<char>(s.fault_free));
  w.put(static_cast<char>(s.diverged));
  w.put(static_cast<std::uint64_t>(s.evaluation.events.size()));
  for (const FaultEvent& e : s.evaluation.events) {
    w.put(e.joint);
    w.put(e.onset);
    w.put(e.end);
    w.put(e.peak);
    w.put(e.detection_delay);
    w.put(static_cast<char>(e.isolated));
    w.put(e.nrmse);
  }
  w.put_vector(s.evaluation.false_alarms);
  w.put_vector(s.evaluation.false_alarm_time);
  w.put_vector(s.evaluation.cross_alarm_time);
  w.put(s.false_alarms);
  w.put(s.false_alarm_time);
  w.put(s.missed);
  w.put(s.not_isolated);
  w.put(s.quiet_ratio);
  w.put_vector(s.quiet_peak);
}

void get_score(Reader& r, RunScore& s) {
  s.name = r.get_string();
  s.fault_free = r.get<char>() != 0;
  s.diverged = r.get<char>() != 0;
  s.evaluation.events.resize(static_cast<std::size_t>(r.get<std::uint64_t>()));
  for (FaultEvent& e : s.evaluation.events) {
    e.joint = r.get<int>();
    e.onset = r.get<double>();
    e.end = r.get<double>();
    e.peak = r.get<double>();
    e.detection_delay = r.get<double>();
    e.isolated = r.get<char>() != 0;
    e.nrmse = r.get<double>();
  }
  r.get_vector(s.evaluation.false_alarms);
  r.get_vector(s.evaluation.false_alarm_time);
  r.get_vector(s.evaluation.cross_alarm_time);
  s.false_alarms = r.get<int>();
  s.false_alarm_time = r.get<double>();
  s.missed = r.get<int>();
  s.not_isolated = r.get<int>();
  s.quiet_ratio = r.get<double>();
  r.get_vector(s.quiet_peak);
}
}  // namespace

void alarms_from_estimate(const Eigen::MatrixXd& est, const Eigen::VectorXd& T, int debounce,
                          int hold, const std::vector<long>& resets, Eigen::MatrixXi& alarm) {
  ObserverConfig c;
  c.threshold = T;
  c.debounce = debounce;
  c.hold = hold;
  alarms_from_estimate(est, c, nullptr, resets, alarm);
}

void alarms_from_estimate(const Eigen::MatrixXd& est, const ObserverConfig& c,
                          const Eigen::MatrixXd* T, const std::vector<long>& resets,
                          Eigen::MatrixXi& alarm) {
  const long n = est.rows(), m = est.cols();
  if (alarm.rows() != n || alarm.cols() != m) alarm.resize(n, m);
  const bool cusum = c.decision.kind == DecisionKind::cusum;
  const double bias_gain = cusum_bias_gain(c.decision.bias_time, c.sample_time);
  for (long i = 0; i < n; ++i) {
    AlarmCounter a;
    std::size_t next_reset = 0;
    for (long k = 0; k < m; ++k) {
      // FaultEstimator::evaluate, eq. (19) with debounce and hold.
      const double Ti = T ? (*T)(i, k) : c.threshold(i);
      const bool over =
          cusum ? a.cusum(est(i, k) / Ti, c.decision.drift(i), c.decision.limit(i), bias_gain)
                : std::abs(est(i, k)) > Ti;
      bool on = a.step(over, c.debounce, c.hold);
      if (next_reset < resets.size() && resets[next_reset] == k) {
        a.clear();
        on = false;
        ++next_reset;
      }
      alarm(i, k) = on ? 1 : 0;
    }
  }
}

double sustained_peak(const Eigen::Ref<const Eigen::VectorXd>& x, const std::vector<char>& use,
                      int d) {
  // Monotonic deque of indices with increasing values: the window minimum
  // is at the front.  O(samples).
  const long m = x.size();
  std::vector<long> dq(static_cast<std::size_t>(m));
  long head = 0, tail = 0, run_start = 0;
  double best = 0;
  for (long k = 0; k < m; ++k) {
    if (!use[static_cast<std::size_t>(k)]) {
      head = tail = 0;
      run_start = k + 1;
      continue;
    }
    while (tail > head && x(dq[static_cast<std::size_t>(tail - 1)]) >= x(k)) --tail;
    dq[static_cast<std::size_t>(tail++)] = k;
    while (dq[static_cast<std::size_t>(head)] <= k - d) ++head;
    if (k - run_start + 1 >= d) best = std::max(best, x(dq[static_cast<std::size_t>(head)]));
  }
  return best;
}

double event_score(const FaultEvent& e, const ObjectiveWeights& w, const EvaluationOptions& o) {
  const double delay = e.detection_delay >= 0 ? e.detection_delay : e.end - e.onset + o.recovery;
  const double nrmse = e.nrmse >= 0 ? e.nrmse : 0.0;
  return 1000.0 * delay + w.nrmse_weight * 100.0 * nrmse;
}

Evaluator::Evaluator(const std::vector<TuningRun>& runs, const ObjectiveWeights& weights,
                     const EvaluationOptions& scoring, ThreadPool& pool, Communicator& comm)
    : runs_(runs),
      weights_(weights),
      scoring_(scoring),
      pool_(pool),
      comm_(comm),
      costs_(run_costs(runs)),
      mine_(owned_runs(costs_, comm.rank(), comm.size())),
      diag_(runs.size()),
      resets_(runs.size()),
      scores_(runs.size()),
      traces_(runs.size()),
      series_(runs.size()),
      thresholds_t_(runs.size()) {
  // The quiet samples depend on the true faults only: after the warm-up and
  // outside every fault event's window (onset to end + recovery + cross).
  quiet_.resize(runs.size());
  const double after = scoring_.recovery + scoring_.cross_window;
  for (const long owned : mine_) {
    const auto i = static_cast<std::size_t>(owned);
    Diagnosis& d = diag_[i];
    d.t = runs[i].log.t;
    const long n = runs[i].log.q.rows(), m = d.t.size();
    d.fault_estimate = Eigen::MatrixXd::Zero(n, m);
    d.alarm = Eigen::MatrixXi::Zero(n, m);
    const Evaluation events = evaluate(d, runs[i].log, scoring_);
    quiet_[i].assign(static_cast<std::size_t>(m), 0);
    for (long k = 0; k < m; ++k) {
      const double t = d.t(k);
      bool q = t - d.t(0) >= scoring_.warmup;
      for (const auto& e : events.events)
        if (t >= e.onset && t <= e.end + after) q = false;
      quiet_[i][static_cast<std::size_t>(k)] = q ? 1 : 0;
    }
  }
}

void Evaluator::quiet_peaks(const ObserverConfig& c) {
  for_owned([&](std::size_t u) {
    const Eigen::MatrixXd& est = diag_[u].fault_estimate;
    RunScore& s = scores_[u];
    s.quiet_peak.resize(est.rows());
    const bool plain = c.decision.kind == DecisionKind::threshold;
    for (long j = 0; j < est.rows(); ++j) {
      const Eigen::VectorXd x = plain ? Eigen::VectorXd(est.row(j).transpose().cwiseAbs())
                                      : Eigen::VectorXd(series_[u].row(j).transpose());
      s.quiet_peak(j) = sustained_peak(x, quiet_[u], std::max(1, c.debounce));
    }
  });
}

void Evaluator::decision_series(const ObserverConfig& c) {
  const DecisionKind kind = c.decision.kind;
  if (kind == DecisionKind::threshold) return;
  for_owned([&](std::size_t u) {
    const Eigen::MatrixXd& est = diag_[u].fault_estimate;
    const long n = est.rows(), m = est.cols();
    Eigen::MatrixXd& y = series_[u];
    if (y.rows() != n || y.cols() != m) y.resize(n, m);
    if (kind == DecisionKind::cusum) {
      // The statistic restarted at 0 where each quiet stretch begins and
      // uncapped (limit ∞): what noise and model error alone accumulate
      // (the runtime caps it at 2h).  The bias estimate starts at 0 after
      // the warm-up and holds outside the quiet stretches, as the runtime's
      // holds while an alarm is up.
      const Eigen::VectorXd& t = diag_[u].t;
      long first = 0;
      while (first < m && t(first) - t(0) < scoring_.warmup) ++first;
      cusum_statistic(est, c, quiet_[u], first, y);
      return;
    }
    Eigen::MatrixXd& U = thresholds_t_[u];
    decision_thresholds(c, traces_[u], m, U);
    y = est.cwiseAbs().cwiseQuotient(U);
  });
}

Eigen::VectorXd Evaluator::series_fault_free_peak(long joints) const {
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(joints);
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    if (!runs_[r].fault_free) continue;
    const Diagnosis& d = diag_[r];
    for (long k = 0; k < d.t.size(); ++k)
      if (d.t(k) - d.t(0) >= scoring_.warmup) peak = peak.cwiseMax(series_[r].col(k));
  }
  comm_.max(peak);  // runs of other ranks: their diagnoses are empty here
  return peak;
}

bool Evaluator::has_fault_free() const {
  return std::any_of(runs_.begin(), runs_.end(), [](const TuningRun& r) { return r.fault_free; });
}

long Evaluator::samples() const {
  long s = 0;
  for (const long c : costs_) s += c;
  return s;
}

void Evaluator::for_owned(const std::function<void(std::size_t)>& f) {
  const auto each = [&](long i) {
    f(static_cast<std::size_t>(mine_[static_cast<std::size_t>(i)]));
  };
  if (comm_.size() == 1) {
    pool_.parallel_for(static_cast<long>(mine_.size()), each);
    return;
  }
  std::string error;
  try {
    pool_.parallel_for(static_cast<long>(mine_.size()), each);
  } catch (const std::exception& e) {
    error = e.what();
  }
  comm_.check(error);
}

void Evaluator::gather_scores() {
  if (comm_.size() == 1) return;
  Writer w;
  for (const long u : mine_) {
    w.put(static_cast<std::int64_t>(u));
    put_score(w, scores_[static_cast<std::size_t>(u)]);
  }
  for (const std::string& bytes : comm_.all_gather(w.bytes)) {
    Reader r(bytes);
    while (!r.done()) {
      const auto u = r.get<std::int64_t>();
      if (u < 0 || u >= static_cast<std::int64_t>(scores_.size()))
        throw std::runtime_error("run-score message names no run");
      get_score(r, scores_[static_cast<std::size_t>(u)]);
    }
  }
}

void Evaluator::replay_all(const ObserverConfig& c) {
  if (terms_.size() != runs_.size() || c.kind != terms_kind_) {
    // Which runs keep their terms: the owned runs in order, within the
    // budget (the observer kind decides their size).
    terms_.clear();
    terms_.resize(runs_.size());
    terms_kind_ = c.kind;
    keep_terms_.assign(runs_.size(), 0);
    std::size_t used = 0;
    for (const long owned : mine_) {
      const auto u = static_cast<std::size_t>(owned);
      const std::size_t b = ReplayTerms::bytes(c, runs_[u].log);
      if (b > 0 && used + b <= kTermsBudget) {
        keep_terms_[u] = 1;
        used += b;
      }
    }
  }
  for_owned([&](std::size_t u) {
    replay_estimates(c, runs_[u].log, diag_[u].fault_estimate, resets_[u], &traces_[u],
                     keep_terms_[u] ? &terms_[u] : nullptr);
    diag_[u].diverged_at = resets_[u].empty() ? -1 : resets_[u].front();
  });
}

Eigen::VectorXd Evaluator::fault_free_peak(long joints) const {
  // calibrate_thresholds' peak: after the warm-up of each fault-free log.
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(joints);
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    if (!runs_[r].fault_free) continue;
    const Diagnosis& d = diag_[r];
    for (long k = 0; k < d.t.size(); ++k)
      if (d.t(k) - d.t(0) >= scoring_.warmup)
        peak = peak.cwiseMax(d.fault_estimate.col(k).cwiseAbs());
  }
  comm_.max(peak);
  return peak;
}

SetScore Evaluator::score_calibrated(ObserverConfig& c, const Eigen::VectorXd& margin) {
  replay_all(c);
  const long n = c.robot.joints;
  const Eigen::VectorXd peak = fault_free_peak(n);
  if (c.decision.kind == DecisionKind::threshold) {
    quiet_scale_ = scale_decision(c, margin.cwiseProduct(peak));
  } else {
    // The fixed thresholds stay calibrated (the baseline; CUSUM's
    // normalisation at margin 1, so that z ≤ 1 on the fault-free runs).
    c.threshold =
        (c.decision.kind == DecisionKind::cusum ? peak : margin.cwiseProduct(peak)).cwiseMax(1e-6);
    decision_series(c);
    Eigen::VectorXd kappa = margin.cwiseProduct(series_fault_free_peak(n));
    if (c.decision.kind == DecisionKind::cusum)
      kappa = kappa.cwiseMax(cusum_limit_floor(margin.maxCoeff(), c.decision.drift,
                                               cusum_drift_window(c.sample_time)));
    quiet_scale_ = scale_decision(c, kappa);
  }
  quiet_peaks(c);
  return finish(c);
}

SetScore Evaluator::score_robust(ObserverConfig& c, const Eigen::VectorXd& extra,
                                 double margin_lo) {
  replay_all(c);
  const long n = c.robot.joints;
  if (c.decision.kind == DecisionKind::cusum)
    c.threshold = fault_free_peak(n).cwiseMax(1e-6);
  else if (c.decision.kind != DecisionKind::threshold)
    c.threshold = (margin_lo * fault_free_peak(n)).cwiseMax(1e-6);
  decision_series(c);
  quiet_peaks(c);
  Eigen::VectorXd quiet = Eigen::VectorXd::Zero(n);
  for (const long u : mine_)
    quiet = quiet.cwiseMax(scores_[static_cast<std::size_t>(u)].quiet_peak);
  comm_.max(quiet);
  const Eigen::VectorXd peak =
      c.decision.kind == DecisionKind::threshold ? fault_free_peak(n) : series_fault_free_peak(n);
  const Eigen::VectorXd base = (margin_lo * peak).cwiseMax(quiet / weights_.clearance);
  Eigen::VectorXd kappa = (extra.array().max(0.0) + 1.0).matrix().cwiseProduct(base);
  if (c.decision.kind == DecisionKind::cusum)
    kappa = kappa.cwiseMax(
        cusum_limit_floor(margin_lo, c.decision.drift, cusum_drift_window(c.sample_time)));
  quiet_scale_ = scale_decision(c, kappa);
  return finish(c);
}

SetScore Evaluator::score(const ObserverConfig& c) {
  replay_all(c);
  decision_series(c);  // |Δτ̂|/T(t), or the CUSUM statistic: the ratio to c's own scale
  quiet_peaks(c);
  const long n = c.robot.joints;
  quiet_scale_ = c.decision.kind == DecisionKind::threshold ? c.threshold
                 : c.decision.kind == DecisionKind::cusum   ? c.decision.limit
                                                            : Eigen::VectorXd::Ones(n);
  return finish(c);
}

SetScore Evaluator::finish(const ObserverConfig& c) {
  for_owned([&](std::size_t u) {
    Diagnosis& d = diag_[u];
    const bool profile =
        c.decision.kind == DecisionKind::adaptive || c.decision.kind == DecisionKind::motion;
    if (profile) decision_thresholds(c, traces_[u], d.fault_estimate.cols(), thresholds_t_[u]);
    alarms_from_estimate(d.fault_estimate, c, profile ? &thresholds_t_[u] : nullptr, resets_[u],
                         d.alarm);
    RunScore& s = scores_[u];
    s.name = runs_[u].name;
    s.fault_free = runs_[u].fault_free;
    s.diverged = d.diverged_at >= 0;
    s.evaluation = evaluate(d, runs_[u].log, scoring_);
    s.false_alarms = s.evaluation.false_alarms.sum();
    s.false_alarm_time = s.evaluation.false_alarm_time.sum();
    s.missed = s.evaluation.missed();
    s.not_isolated = 0;
    for (const auto& e : s.evaluation.events)
      if (e.detection_delay >= 0 && !e.isolated) ++s.not_isolated;
    s.quiet_ratio = s.quiet_peak.cwiseQuotient(quiet_scale_).maxCoeff();
  });
  gather_scores();
  // Aggregation in run order: the same numbers whatever the thread count.
  SetScore out;
  out.runs = static_cast<int>(runs_.size());
  out.thresholds = c.threshold;
  std::vector<double> event_scores;
  double delay_sum = 0, nrmse_sum = 0, fa_time = 0;
  int detected = 0, scored = 0;
  for (std::size_t u = 0; u < scores_.size(); ++u) {
    const RunScore& s = scores_[u];
    const double deadline = runs_[u].deadline;
    if (deadline > 0) out.deadlines = true;
    out.false_alarms += s.false_alarms;
    out.missed += s.missed;
    out.not_isolated += s.not_isolated;
    out.diverged += s.diverged ? 1 : 0;
    fa_time += s.false_alarm_time;
    out.quiet_ratio = std::max(out.quiet_ratio, s.quiet_ratio);
    out.clearance_excess += std::max(0.0, s.quiet_ratio - weights_.clearance);
    for (const auto& e : s.evaluation.events) {
      ++out.events;
      event_scores.push_back(event_score(e, weights_, scoring_));
      if (e.detection_delay >= 0) {
        if (deadline > 0 && e.detection_delay > deadline) {
          ++out.late;
          out.lateness += std::min(1.0, (e.detection_delay - deadline) / deadline);
        }
        delay_sum += e.detection_delay;
        out.max_delay = std::max(out.max_delay, e.detection_delay);
        ++detected;
      }
      if (e.nrmse >= 0) nrmse_sum += e.nrmse, ++scored;
    }
  }
  out.violations = out.false_alarms + out.missed + out.not_isolated + out.diverged;
  out.mean_delay = detected ? delay_sum / detected : NAN;
  out.mean_nrmse = scored ? nrmse_sum / scored : NAN;
  double mean = 0;
  if (!event_scores.empty()) {
    for (double v : event_scores) mean += v;
    mean /= static_cast<double>(event_scores.size());
    std::sort(event_scores.begin(), event_scores.end(), std::greater<>());
    const auto tail = std::max<std::size_t>(
        1, static_cast<std::size_t>(
               std::ceil(weights_.tail_fraction * static_cast<double>(event_scores.size()))));
    for (std::size_t i = 0; i < tail; ++i) out.tail_score += event_scores[i];
    out.tail_score /= static_cast<double>(tail);
  }
  out.objective = weights_.penalty * out.violations + weights_.penalty * out.lateness +
                  10.0 * weights_.penalty * out.clearance_excess + 1000.0 * fa_time +
                  (1.0 - weights_.tail_weight) * mean + weights_.tail_weight * out.tail_score;
  out.per_run = scores_;
  return out;
}

}  // namespace hosmo
