/// @file
/// Log replay through the runtime, and diagnosis scoring.
#include "hosmo/diagnosis/diagnosis.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>

#include "hosmo/core/error.hpp"
#include "hosmo/core/metrics.hpp"
#include "hosmo/core/models.hpp"
#include "hosmo/core/number.hpp"

namespace hosmo {

namespace {
/// Before sample k of a log with lost samples (JointLog::steps): the
/// missing periods, q and τ interpolated linearly from sample k − 1 to k.
template <class D>
void bridge_gap(D& dg, const JointLog& log, long k) {
  if (log.steps.empty() || k == 0) return;
  using Vec = typename D::Vec;
  dg.bridge(Vec(log.q.col(k - 1)), Vec(log.tau.col(k - 1)), Vec(log.q.col(k)), Vec(log.tau.col(k)),
            log.steps[static_cast<std::size_t>(k)]);
}
}  // namespace

Diagnosis replay(const ObserverConfig& c, const JointLog& log) {
  Diagnosis d;
  const long m = log.samples();
  d.t = log.t;
  d.fault_estimate.resize(c.robot.joints, m);
  d.alarm.resize(c.robot.joints, m);
  with_model(c.robot, [&](const auto& arm) {
    using Arm = std::decay_t<decltype(arm)>;
    using Vec = typename Arm::Vec;
    DiagnoserFor<Arm> dg(c, arm);
    dg.reset(Vec(log.q.col(0)));
    for (long k = 0; k < m; ++k) {
      const Vec q = log.q.col(k), tau = log.tau.col(k);
      bridge_gap(dg, log, k);
      if (dg.step(q, tau) == ObserverStatus::diverged) {
        if (d.diverged_at < 0) d.diverged_at = k;
        dg.reset(q);
      }
      d.fault_estimate.col(k) = dg.fault_estimate();
      d.alarm.col(k) = dg.alarms().template cast<int>();
    }
  });
  return d;
}

struct ReplayTerms::Impl {
  std::shared_ptr<void> store;  ///< StepTermsStore<N>
  int joints = 0;
  ObserverKind kind = ObserverKind::super_twisting;
  double sample_time = 0;
  Eigen::VectorXd theta;
  long samples = 0;
  bool filled = false;
};

ReplayTerms::ReplayTerms() : impl_(std::make_unique<Impl>()) {}
ReplayTerms::~ReplayTerms() = default;
ReplayTerms::ReplayTerms(ReplayTerms&&) noexcept = default;
ReplayTerms& ReplayTerms::operator=(ReplayTerms&&) noexcept = default;

namespace {

/// The observer steps of a replay: one per sample and one per bridged period.
long replay_steps(const JointLog& log) {
  long steps = log.samples();
  for (std::size_t k = 1; k < log.steps.size(); ++k) steps += std::max(0, log.steps[k] - 1);
  return steps;
}

}  // namespace

std::size_t ReplayTerms::bytes(const ObserverConfig& c, const JointLog& log) {
  std::size_t b = 0;
  with_model(c.robot, [&](const auto& arm) {
    using Arm = std::decay_t<decltype(arm)>;
    constexpr int N = Arm::kJoints;
    if constexpr (DiagnoserFor<Arm>::kKeepsTerms)
      b = static_cast<std::size_t>(replay_steps(log)) *
          (c.kind == ObserverKind::momentum ? sizeof(MomentumTerms<N>) : sizeof(InertiaTerms<N>));
  });
  return b;
}

void replay_estimates(const ObserverConfig& c, const JointLog& log, Eigen::MatrixXd& est,
                      std::vector<long>& resets, DecisionTrace* trace, ReplayTerms* terms) {
  const long m = log.samples();
  const long n = c.robot.joints;
  if (est.rows() != n || est.cols() != m) est.resize(n, m);
  resets.clear();
  const DecisionKind dk = c.decision.kind;
  const bool adaptive = trace && dk == DecisionKind::adaptive;
  const bool motion = trace && dk == DecisionKind::motion;
  if (trace) {
    auto shape = [&](Eigen::MatrixXd& x, bool on) {
      if (!on)
        x.resize(0, 0);
      else if (x.rows() != n || x.cols() != m)
        x.resize(n, m);
    };
    shape(trace->uncertainty, adaptive);
    shape(trace->speed, motion);
    if (!motion)
      trace->acceleration.resize(0);
    else if (trace->acceleration.size() != m)
      trace->acceleration.resize(m);
  }
  with_model(c.robot, [&](const auto& arm) {
    using Arm = std::decay_t<decltype(arm)>;
    constexpr int N = Arm::kJoints;
    using Vec = typename Arm::Vec;
    ObserverConfig probe = c;
    probe.threshold = Eigen::VectorXd::Constant(c.robot.joints, 1e300);
    // Only the adaptive and motion thresholds need the decision's state.
    if (!adaptive && !motion) probe.decision = DecisionConfig{};
    DiagnoserFor<Arm> dg(probe, arm);
    ReplayTerms::Impl* kept = nullptr;
    if constexpr (DiagnoserFor<Arm>::kKeepsTerms) {
      if (terms) {
        kept = terms->impl_.get();
        const bool same = kept->store && kept->filled && kept->joints == N &&
                          kept->kind == c.kind && kept->sample_time == c.sample_time &&
                          kept->samples == m && kept->theta.size() == c.robot.parameters.size() &&
                          kept->theta == c.robot.parameters;
        if (!same) {
          auto store = std::make_shared<StepTermsStore<N>>();
          const auto steps = static_cast<std::size_t>(replay_steps(log));
          if (c.kind == ObserverKind::momentum)
            store->momentum.resize(steps);
          else
            store->inertia.resize(steps);
          kept->store = store;
          kept->joints = N;
          kept->kind = c.kind;
          kept->sample_time = c.sample_time;
          kept->samples = m;
          kept->theta = c.robot.parameters;
          kept->filled = false;
        }
        dg.use_terms(static_cast<StepTermsStore<N>*>(kept->store.get()), !kept->filled);
      }
    }
    dg.reset(Vec(log.q.col(0)));
    const double* q = log.q.data();
    const double* tau = log.tau.data();
    double* out = est.data();
    for (long k = 0; k < m; ++k) {
      const Eigen::Map<const Vec> qk(q + k * N), tk(tau + k * N);
      bridge_gap(dg, log, k);
      if (dg.step(qk, tk) == ObserverStatus::diverged) {
        resets.push_back(k);
        dg.reset(qk);
      }
      Eigen::Map<Vec>(out + k * N) = dg.fault_estimate();
      if (adaptive) trace->uncertainty.col(k) = dg.uncertainty();
      if (motion) {
        trace->speed.col(k) = dg.velocity().cwiseAbs();
        trace->acceleration(k) = dg.acceleration().norm();
      }
    }
    if (kept) kept->filled = true;
  });
}

void decision_thresholds(const ObserverConfig& c, const DecisionTrace& tr, long m,
                         Eigen::MatrixXd& T) {
  const long n = c.robot.joints;
  if (T.rows() != n || T.cols() != m) T.resize(n, m);
  const DecisionConfig& d = c.decision;
  for (long k = 0; k < m; ++k)
    for (long i = 0; i < n; ++i) {
      // The same expressions as DiagnoserFor::thresholds.
      if (d.kind == DecisionKind::adaptive)
        T(i, k) = d.t0(i) + d.c(i) * tr.uncertainty(i, k);
      else if (d.kind == DecisionKind::motion)
        T(i, k) = d.t0(i) + d.kv(i) * tr.speed(i, k) + d.ka(i) * tr.acceleration(k);
      else
        T(i, k) = c.threshold(i);
    }
}

int Evaluation::missed() const {
  int n = 0;
  for (const auto& e : events) n += e.detection_delay < 0;
  return n;
}

double Evaluation::mean_detection_delay() const {
  double s = 0;
  int n = 0;
  for (const auto& e : events)
    if (e.detection_delay >= 0) s += e.detection_delay, ++n;
  return n ? s / n : NAN;
}

double Evaluation::mean_nrmse() const {
  double s = 0;
  int n = 0;
  for (const auto& e : events)
    if (e.nrmse >= 0) s += e.nrmse, ++n;
  return n ? s / n : NAN;
}

std::vector<long> truth_rows(const Diagnosis& d, const JointLog& truth) {
  const long m = std::min<long>(d.t.size(), truth.samples());
  std::vector<long> rows(static_cast<std::size_t>(m));
  // A replay inside tuning (no log named) has the log's own stamps: the
  // tuner's inner loop is spared the comparison.
  if (d.log.empty()) {
    for (long k = 0; k < m; ++k) rows[static_cast<std::size_t>(k)] = k;
    return rows;
  }
  const auto another_log = [&](const std::string& why) {
    return InputError::at(truth.source, 0, "t",
                          why + ": give as the truth the log the diagnosis was observed on");
  };
  const auto same_stamp = [&](long k, long i) {
    return std::abs(d.t(k) - truth.t(i)) <= 1e-6 + 1e-9 * std::abs(truth.t(i));
  };
  // Of a file, every sample; of a stream, which may stop early and has no
  // row for a sample `--on-nonfinite skip` dropped, a subsequence.
  const bool stream = d.log == "-";
  if (d.t.size() > truth.samples() || (!stream && d.t.size() != truth.samples()))
    throw another_log("the diagnosis (of " + d.log + ") has " + std::to_string(d.t.size()) +
                      " samples, this log " + std::to_string(truth.samples()));
  long i = 0;
  for (long k = 0; k < d.t.size(); ++k, ++i) {
    if (stream)
      while (i < truth.samples() && truth.t(i) < d.t(k) && !same_stamp(k, i)) ++i;
    if (i >= truth.samples() || !same_stamp(k, i))
      throw another_log("the diagnosis's sample " + std::to_string(k + 1) +
                        " is at t = " + format_number(d.t(k)) + " s, " +
                        (i >= truth.samples()
                             ? "after this log's last stamp (" +
                                   format_number(truth.t(truth.samples() - 1)) + " s)"
                         : stream ? "which is not a stamp of this log (its next is at " +
                                        format_number(truth.t(i)) + " s)"
                                  : "this log's at " + format_number(truth.t(i)) + " s"));
    rows[static_cast<std::size_t>(k)] = i;
  }
  return rows;
}

Evaluation evaluate(const Diagnosis& d, const JointLog& truth, const EvaluationOptions& o) {
  if (!truth.fault.size())
    throw InputError::at(truth.source, 0, "fault1", "the truth log has no fault columns");
  const int n = static_cast<int>(truth.fault.rows());
  if (d.fault_estimate.rows() != n)
    throw InputError("diagnosis has " + std::to_string(d.fault_estimate.rows()) +
                     " joints, the truth log " + std::to_string(n));
  // Scored sample by sample: truth row row(k) is diagnosis sample k.  A
  // replay inside tuning (no log named) is row for row, with no map built:
  // the tuner's inner loop calls this for every run of every candidate.
  const std::vector<long> at = d.log.empty() ? std::vector<long>{} : truth_rows(d, truth);
  const long m =
      d.log.empty() ? std::min<long>(d.t.size(), truth.samples()) : static_cast<long>(at.size());
  const auto row = [&](long k) { return at.empty() ? k : at[static_cast<std::size_t>(k)]; };
  // The truth's rows up to the last diagnosed one: events of a stream that
  // stopped early are those it saw start.
  const long tm = m ? row(m - 1) + 1 : 0;
  Evaluation ev;
  ev.scored_samples = m;
  ev.truth_rows_covered = tm;
  // Events: merge non-zero stretches separated by < 50 ms.
  for (int j = 0; j < n; ++j) {
    long k = 0;
    while (k < tm) {
      while (k < tm && truth.fault(j, k) == 0.0) ++k;
      if (k >= tm) break;
      FaultEvent e;
      e.joint = j;
      e.onset = truth.t(k);
      long last = k;
      for (long i = k; i < tm; ++i) {
        if (truth.fault(j, i) != 0.0) {
          last = i;
          e.peak = std::max(e.peak, std::abs(truth.fault(j, i)));
        } else if (truth.t(i) - truth.t(last) > 0.05) {
          break;
        }
      }
      e.end = truth.t(last);
      ev.events.push_back(e);
      k = last + 1;
    }
  }
  // Is joint j inside one of its own fault windows (plus recovery) at t?
  auto own_fault = [&](int j, double t) {
    for (const auto& f : ev.events)
      if (f.joint == j && t >= f.onset && t <= f.end + o.recovery) return true;
    return false;
  };
  for (auto& e : ev.events) {
    Nrmse err;
    err.peak = e.peak;
    bool wrong_first = false;  // another, fault-free joint raised an alarm first
    for (long k = 0; k < m; ++k) {
      const double t = d.t(k);
      if (t < e.onset || t > e.end + o.recovery) continue;
      if (e.detection_delay < 0) {
        if (d.alarm(e.joint, k)) {
          e.detection_delay = t - e.onset;
        } else {
          for (int j = 0; j < n; ++j)
            if (j != e.joint && d.alarm(j, k) && (k == 0 || !d.alarm(j, k - 1)) && !own_fault(j, t))
              wrong_first = true;
        }
      }
      if (t >= e.onset + o.settle && t <= e.end) {
        err.add_error(d.fault_estimate(e.joint, k), truth.fault(e.joint, row(k)));
      }
    }
    e.isolated = e.detection_delay >= 0 && !wrong_first;
    // NaN (a window too short, a subnormal peak): no NRMSE, recorded as −1.
    if (const double v = err.value(); std::isfinite(v)) e.nrmse = v;
  }
  ev.false_alarms = Eigen::VectorXi::Zero(n);
  ev.false_alarm_time = Eigen::VectorXd::Zero(n);
  ev.cross_alarm_time = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    bool prev = false;
    for (long k = 0; k < m; ++k) {
      const double t = d.t(k), dt = k + 1 < m ? d.t(k + 1) - t : 0.0;
      const bool on = d.alarm(j, k) != 0;
      bool own = false, cross = false;
      for (const auto& e : ev.events) {
        if (e.joint == j && t >= e.onset && t <= e.end + o.recovery) own = true;
        if (e.joint != j && ((t >= e.onset && t <= e.onset + o.cross_window) ||
                             (t >= e.end && t <= e.end + o.cross_window)))
          cross = true;
      }
      // The warm-up is counted from the first sample, as the tuner and
      // observe's summary count it (a log with absolute stamps, t0 = 1000 s,
      // once had its start-up transient scored as false alarms).
      const bool scored = t - d.t(0) >= o.warmup;
      if (on && scored && !own) {
        if (cross) {
          ev.cross_alarm_time(j) += dt;
        } else {
          ev.false_alarm_time(j) += dt;
          if (!prev) ++ev.false_alarms(j);
        }
      }
      prev = on && scored && !own && !cross;
    }
  }
  return ev;
}

Eigen::VectorXd worst_inverse_inertia(const RobotDescription& r) {
  return with_model(r, [&](const auto& arm) -> Eigen::VectorXd {
    constexpr int N = std::decay_t<decltype(arm)>::kJoints;
    Eigen::Matrix<double, N, 1> q = Eigen::Matrix<double, N, 1>::Zero(), worst = q;
    for (int s = 0; s <= 256; ++s) {
      for (int j = 1; j < N; ++j) q(j) = configuration_sample(s, j);
      worst = worst.cwiseMax(Eigen::Matrix<double, N, N>(arm.inertia(q).inverse()).diagonal());
    }
    return worst;
  });
}

ObserverConfig rule_based_config(const ModelFile& model, ObserverKind kind, Discretization d,
                                 double fault_fraction) {
  ObserverConfig c;
  c.robot = model.identified_robot();
  c.kind = kind;
  c.discretization = d;
  c.sample_time = c.robot.sample_time;
  const long n = c.robot.joints;
  const Eigen::VectorXd sigma = model.noise_variance.cwiseSqrt();
  Eigen::VectorXd tmax = c.robot.torque_limits;
  for (long i = 0; i < n; ++i)
    if (!std::isfinite(tmax(i))) tmax(i) = 10.0 * sigma(i) / std::max(fault_fraction, 1e-3);
  // L bounds the unknown acceleration B⁻¹(Δτ − η): a fault of fault_fraction
  // of the torque limit plus three noise deviations, through the worst B⁻¹.
  const Eigen::VectorXd L =
      worst_inverse_inertia(c.robot).cwiseProduct(fault_fraction * tmax + 3.0 * sigma);
  c.lambda = 1.5 * L.cwiseSqrt();  // Levant 2003
  c.alpha = 1.1 * L;
  c.gain = 100.0 * L;  // full scale in about 10 ms
  c.alpha_star = Eigen::VectorXd::Constant(n, 0.6);
  c.beta = Eigen::VectorXd::Constant(n, 30.0);
  c.differentiator_bound = 5.0 * L;
  c.momentum_gain = Eigen::VectorXd::Constant(n, 50.0);
  c.p = Eigen::VectorXd::Constant(n, kind == ObserverKind::momentum ? 0.0 : 0.02);
  c.a = Eigen::VectorXd::Constant(n, 0.15);
  c.threshold = (6.0 * sigma + 0.02 * tmax).cwiseMax(1e-6);
  return c;
}

Eigen::VectorXd cusum_drift(const std::vector<const Eigen::MatrixXd*>& est,
                            const std::vector<long>& first, const Eigen::VectorXd& T, long window,
                            double bias_gain) {
  const long n = T.size();
  window = std::max(1L, window);
  Eigen::VectorXd top = Eigen::VectorXd::Zero(n);
  for (std::size_t r = 0; r < est.size(); ++r) {
    const Eigen::MatrixXd& e = *est[r];
    const long m = e.cols(), k0 = first[r];
    if (m - k0 < window) continue;
    for (long i = 0; i < n; ++i) {
      // r = u − b, b the CUSUM's bias estimate (0 at first[r]).
      std::vector<double> res(static_cast<std::size_t>(m));
      AlarmCounter a;  // its bias rule
      for (long k = k0; k < m; ++k) {
        const double u = e(i, k) / T(i);
        res[static_cast<std::size_t>(k)] = u - a.bias;
        (void)a.cusum(u, 0.0, INFINITY, bias_gain);  // never over: b learns every sample
      }
      double sum = 0;
      for (long k = k0; k < m; ++k) {
        sum += res[static_cast<std::size_t>(k)];
        if (k - k0 >= window) sum -= res[static_cast<std::size_t>(k - window)];
        if (k - k0 + 1 >= window)
          top(i) = std::max(top(i), std::abs(sum) / static_cast<double>(window));
      }
    }
  }
  return top.cwiseMax(kCusumMinDrift).cwiseMin(kCusumMaxDrift);
}

long cusum_drift_window(double sample_time) { return std::lround(kCusumDriftWindow / sample_time); }

void cusum_statistic(const Eigen::MatrixXd& est, const ObserverConfig& c,
                     const std::vector<char>& use, long bias_from, Eigen::MatrixXd& y) {
  const long n = est.rows(), m = est.cols();
  if (y.rows() != n || y.cols() != m) y.resize(n, m);
  const double kappa = cusum_bias_gain(c.decision.bias_time, c.sample_time);
  for (long j = 0; j < n; ++j) {
    AlarmCounter a;
    for (long k = 0; k < m; ++k) {
      if (!use[static_cast<std::size_t>(k)]) {
        a.g = a.g_neg = 0;
        if (k < bias_from) a.bias = 0;
        y(j, k) = 0;
        continue;
      }
      (void)a.cusum(est(j, k) / c.threshold(j), c.decision.drift(j), INFINITY, kappa);
      y(j, k) = a.statistic();
    }
  }
}

Eigen::VectorXd scale_decision(ObserverConfig& c, const Eigen::VectorXd& kappa) {
  DecisionConfig& d = c.decision;
  switch (d.kind) {
    case DecisionKind::threshold:
      c.threshold = kappa.cwiseMax(1e-6);
      return c.threshold;
    case DecisionKind::adaptive:
      d.t0 = d.t0.cwiseProduct(kappa);
      d.c = d.c.cwiseProduct(kappa);
      return kappa;
    case DecisionKind::motion:
      d.t0 = d.t0.cwiseProduct(kappa).cwiseMax(1e-6);
      d.kv = d.kv.cwiseProduct(kappa);
      d.ka = d.ka.cwiseProduct(kappa);
      return kappa;
    case DecisionKind::cusum:
      // A limit below kCusumMinLimit would alarm on one sample a hair over the drift.
      d.limit = kappa.cwiseMax(kCusumMinLimit);
      return d.limit;
  }
  return kappa;
}

Eigen::VectorXd cusum_limit_floor(double margin, const Eigen::VectorXd& drift, long window) {
  return ((margin - 1.0) * static_cast<double>(std::max(1L, window)) * drift)
      .cwiseMax(kCusumMinLimit);
}

void start_decision(ObserverConfig& c, DecisionKind kind, const ModelFile& model) {
  const long n = c.robot.joints;
  DecisionConfig d;
  d.kind = kind;
  switch (kind) {
    case DecisionKind::threshold:
      break;
    case DecisionKind::adaptive:
      d.c = Eigen::VectorXd::Ones(n);
      d.noise_variance = model.noise_variance;
      d.t0 = 3.0 * model.noise_variance.cwiseSqrt();
      d.covariance = model.covariance;
      break;
    case DecisionKind::motion:
      d.t0 = Eigen::VectorXd::Ones(n);
      d.kv = Eigen::VectorXd::Constant(n, 0.5);
      d.ka = Eigen::VectorXd::Constant(n, 0.02);
      break;
    case DecisionKind::cusum:
      d.drift = Eigen::VectorXd::Constant(n, 0.25);
      d.limit = Eigen::VectorXd::Ones(n);
      d.bias_time = 1.0;
      break;
  }
  c.decision = d;
}

void calibrate_thresholds(ObserverConfig& c, const std::vector<JointLog>& logs, double margin,
                          double warmup) {
  const long n = c.robot.joints;
  const DecisionKind kind = c.decision.kind;
  std::vector<Eigen::MatrixXd> est(logs.size());
  std::vector<DecisionTrace> trace(logs.size());
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(n);
  std::vector<long> resets;
  auto after_warmup = [&](const JointLog& l, long k) { return l.t(k) - l.t(0) >= warmup; };
  for (std::size_t r = 0; r < logs.size(); ++r) {
    replay_estimates(c, logs[r], est[r], resets, &trace[r]);
    for (long k = 0; k < est[r].cols(); ++k)
      if (after_warmup(logs[r], k)) peak = peak.cwiseMax(est[r].col(k).cwiseAbs());
  }
  // The fixed thresholds: the paper's rule (and CUSUM's normalisation, at
  // margin 1 so that z = |Δτ̂|/T ≤ 1 on the calibration logs).
  c.threshold = ((kind == DecisionKind::cusum ? 1.0 : margin) * peak).cwiseMax(1e-6);
  if (kind == DecisionKind::threshold) return;
  std::vector<long> first;  // the first sample after the warm-up, per log
  for (std::size_t r = 0; r < logs.size(); ++r) {
    long k = 0;
    while (k < est[r].cols() && !after_warmup(logs[r], k)) ++k;
    first.push_back(k);
  }
  if (kind == DecisionKind::cusum) {
    std::vector<const Eigen::MatrixXd*> e;
    for (const auto& x : est) e.push_back(&x);
    c.decision.drift = cusum_drift(e, first, c.threshold, cusum_drift_window(c.sample_time),
                                   cusum_bias_gain(c.decision.bias_time, c.sample_time));
  }
  // The decision as a shape: the margin over the peak of |Δτ̂|/U(t), or
  // of the (uncapped) CUSUM statistic from the warm-up on.
  Eigen::VectorXd top = Eigen::VectorXd::Zero(n);
  for (std::size_t r = 0; r < logs.size(); ++r) {
    const long m = est[r].cols();
    Eigen::MatrixXd y;
    if (kind == DecisionKind::cusum) {
      std::vector<char> use(static_cast<std::size_t>(m), 0);
      for (long k = first[r]; k < m; ++k) use[static_cast<std::size_t>(k)] = 1;
      cusum_statistic(est[r], c, use, first[r], y);
    } else {
      Eigen::MatrixXd U;
      decision_thresholds(c, trace[r], m, U);
      y = est[r].cwiseAbs().cwiseQuotient(U);
    }
    for (long k = first[r]; k < m; ++k) top = top.cwiseMax(y.col(k));
  }
  Eigen::VectorXd kappa = margin * top;
  if (kind == DecisionKind::cusum)
    kappa = kappa.cwiseMax(
        cusum_limit_floor(margin, c.decision.drift, cusum_drift_window(c.sample_time)));
  (void)scale_decision(c, kappa);
}

std::vector<AlarmOnset> alarm_onsets(const Diagnosis& d, double startup) {
  AlarmOnsetCounter count(startup);
  for (long k = 0; k < d.alarm.cols(); ++k) count.add(d.t(k), d.alarm.col(k));
  return count.onsets();
}

}  // namespace hosmo
