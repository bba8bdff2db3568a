/// @file
/// The diagnosis layer (hosmo_diagnosis, core only): running a deployable
/// observer over a whole log (for `observe`, threshold calibration and
/// tuning), scoring a diagnosis against the true faults, the rule-based
/// export and threshold calibration.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/core/model.hpp"
#include "hosmo/core/records.hpp"

namespace hosmo {

/// Replays the log through a fresh Diagnoser (started at the first sample's
/// q, zero velocity).  Precondition: config valid, log of config.robot.joints.
Diagnosis replay(const ObserverConfig& config, const JointLog& log);

/// What a replay records besides Δτ̂ for the adaptive and motion
/// decisions, so that T_i(t) follows for any T0, c, kv, ka without a second
/// replay (each n × samples or samples; empty for the other kinds).
struct DecisionTrace {
  Eigen::MatrixXd uncertainty;   ///< adaptive: sqrt(σ²_i + [Φ Cov Φᵀ]_ii) (N·m)
  Eigen::MatrixXd speed;         ///< motion: |q̇_i| of the filtered velocity estimate
  Eigen::VectorXd acceleration;  ///< motion: ‖q̈‖ of the filtered acceleration estimate
};

/// Replays the log for Δτ̂ only (thresholds play no part in it): `estimate`
/// (n × samples, resized only when its shape differs) and the samples where
/// a diverged observer was reset.  Same states, same numbers as replay().
/// With `trace`, also the inputs of config.decision's thresholds.
/// With `terms` (the tuner, which replays each log once per candidate), the
/// state-independent model terms of every step (hosmo/core/step_terms.hpp)
/// are computed on the first replay and read on the next ones: the same
/// numbers, bit for bit, in less time.  They are recomputed when the
/// observer kind, the sample time or the model's θ differ from the last
/// replay's.  One ReplayTerms belongs to one log.
class ReplayTerms;
void replay_estimates(const ObserverConfig& config, const JointLog& log, Eigen::MatrixXd& estimate,
                      std::vector<long>& resets, DecisionTrace* trace = nullptr,
                      ReplayTerms* terms = nullptr);

/// What replay_estimates keeps between replays of one log (opaque).
class ReplayTerms {
 public:
  ReplayTerms();
  ~ReplayTerms();
  ReplayTerms(ReplayTerms&&) noexcept;
  ReplayTerms& operator=(ReplayTerms&&) noexcept;
  /// The bytes the terms of `log` would take for `config`; 0 where the
  /// model keeps none (planar arms, fewer than 4 joints).
  static std::size_t bytes(const ObserverConfig& config, const JointLog& log);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  friend void replay_estimates(const ObserverConfig&, const JointLog&, Eigen::MatrixXd&,
                               std::vector<long>&, DecisionTrace*, ReplayTerms*);
};

/// T_i(t) of `config.decision` at every sample of a trace, exactly as the
/// runtime computes it (n × samples); the fixed thresholds for `threshold`
/// and `cusum`.
void decision_thresholds(const ObserverConfig& config, const DecisionTrace& trace, long samples,
                         Eigen::MatrixXd& T);

/// One fault event: a stretch where the true Δτ of a joint is non-zero
/// (gaps shorter than 50 ms merged, so a sinusoid is one event).
struct FaultEvent {
  int joint = 0;
  double onset = 0, end = 0, peak = 0;
  double detection_delay = -1;  ///< s; < 0: missed
  bool isolated = false;        ///< detected, and no joint without a fault of its own raised an
                                ///< alarm between the onset and the detection
  double nrmse = -1;  ///< RMSE of Δτ̂ − Δτ after the settling time / peak |Δτ| of the event
                      ///< (core/metrics.hpp); < 0: undefined
};

struct Evaluation {
  std::vector<FaultEvent> events;
  Eigen::VectorXi false_alarms;      ///< rising edges outside any allowed window, per joint
  Eigen::VectorXd false_alarm_time;  ///< s
  Eigen::VectorXd cross_alarm_time;  ///< s, alarms right after another joint's onset or end
  /// The diagnosis samples scored, and the truth's rows up to the last of
  /// them: fewer than the truth has for a stream that stopped early, more
  /// than the samples scored for one with samples skipped.
  long scored_samples = 0, truth_rows_covered = 0;
  [[nodiscard]] int missed() const;
  [[nodiscard]] double mean_detection_delay() const;  ///< over detected events
  [[nodiscard]] double mean_nrmse() const;            ///< over scored events
};

/// The truth log's row of each diagnosis sample.  A diagnosis of a file
/// has every sample of its log, on the same stamps; a stream's (`# log: -`)
/// may stop early and has no row for a sample `observe --on-nonfinite skip`
/// dropped, so its samples are matched to the log's by stamp.  A diagnosis
/// with no log named (a replay inside tuning) is taken as row for row.
/// Throws InputError when the diagnosis is not of this log.
std::vector<long> truth_rows(const Diagnosis& diag, const JointLog& truth);

/// Scores a diagnosis against the true faults (truth.fault must be present).
Evaluation evaluate(const Diagnosis& diag, const JointLog& truth, const EvaluationOptions& o);

/// A rising edge of a joint's alarm (eq. 19).
struct AlarmOnset {
  int joint = 0;         ///< zero-based
  double t = 0;          ///< s
  bool startup = false;  ///< within `startup` s of the first sample (the transient)
};

/// Alarm onsets counted one sample at a time, for a stream whose diagnosis is
/// never held whole: fed every sample of a diagnosis, it gives what
/// alarm_onsets() gives.  An onset is a rising edge after the first sample,
/// marked when it falls within `startup` s of the first sample.
class AlarmOnsetCounter {
 public:
  explicit AlarmOnsetCounter(double startup = kStartupTransient) : startup_(startup) {}

  /// The next sample: its time and its alarms, any vector with size() and
  /// (i) (a diagnosis column, the Diagnoser's alarms()).  Every sample has
  /// the same number of joints.
  template <class Alarms>
  void add(double t, const Alarms& alarm) {
    const auto n = static_cast<std::size_t>(alarm.size());
    if (samples_ == 0) {
      t0_ = t;
      last_.assign(n, false);
    }
    if (n != last_.size())
      throw std::invalid_argument("AlarmOnsetCounter: a sample with another number of joints");
    for (std::size_t i = 0; i < n; ++i) {
      const bool on = alarm(static_cast<Eigen::Index>(i)) != 0;
      if (on && !last_[i] && samples_ > 0)
        onsets_.push_back({static_cast<int>(i), t, t - t0_ < startup_});
      last_[i] = on;
    }
    ++samples_;
  }

  [[nodiscard]] const std::vector<AlarmOnset>& onsets() const { return onsets_; }
  [[nodiscard]] long samples() const { return samples_; }
  [[nodiscard]] double first_time() const { return t0_; }  ///< 0 before the first sample

 private:
  double startup_;
  double t0_ = 0;
  long samples_ = 0;
  std::vector<bool> last_;
  std::vector<AlarmOnset> onsets_;
};

/// Every alarm onset of a diagnosis, in time order, each marked when it falls
/// in the start-up transient.
std::vector<AlarmOnset> alarm_onsets(const Diagnosis& d, double startup = kStartupTransient);

/// max over configurations of (B(q)⁻¹)_ii: how much acceleration a torque
/// buys (configuration_sample() sweep of q2..qn).
Eigen::VectorXd worst_inverse_inertia(const RobotDescription& robot);

/// Rule-based observer config from an identified model (docs/observers.md):
/// L_i = max_q (B⁻¹)_ii · (fault_fraction·τ_max,i + 3σ_i) bounds the unknown
/// acceleration; Super-Twisting λ = 1.5√L, α = 1.1L (Levant); Sub-Optimal
/// α'W_MAX = 100 L, α* = 0.6, β = 30, differentiator bound 5L; momentum
/// K = 50; p = 20 ms (0 for momentum), a = 0.15; thresholds 6σ_i + 2% τ_max,i.
ObserverConfig rule_based_config(const ModelFile& model, ObserverKind kind, Discretization d,
                                 double fault_fraction);

/// The CUSUM drift calibration sets: the largest |mean| of u − b (u = Δτ̂_i/T_i,
/// b the CUSUM's bias estimate of gain `bias_gain`) over any `window`
/// consecutive samples from `first[r]` on in the fault-free estimates
/// `est[r]`, within [kCusumMinDrift, kCusumMaxDrift].  A drift below the
/// residual's own slow excursions under model error would let them
/// accumulate.
Eigen::VectorXd cusum_drift(const std::vector<const Eigen::MatrixXd*>& est,
                            const std::vector<long>& first, const Eigen::VectorXd& T, long window,
                            double bias_gain);
inline constexpr double kCusumMinDrift = 0.05, kCusumMaxDrift = 1.5;
/// CUSUM's drift window: 50 ms.
inline constexpr double kCusumDriftWindow = 0.05;
/// The drift window in samples at `sample_time`.
long cusum_drift_window(double sample_time);

/// The uncapped CUSUM statistic (decision.hpp's recursion with limit ∞) of
/// u = est(i, k) / c.threshold(i), with c.decision's drift and bias time, at
/// the samples where `use[k]`.  Elsewhere y = 0 and the statistic restarts;
/// the bias estimate restarts at 0 before sample `bias_from` and holds after
/// it.  What noise and model error alone accumulate: the series
/// calibration and the tuner set the limit from.
void cusum_statistic(const Eigen::MatrixXd& est, const ObserverConfig& c,
                     const std::vector<char>& use, long bias_from, Eigen::MatrixXd& y);

/// Scales c's decision by κ per joint, as calibration and the tuner do: the
/// fixed thresholds T = κ (threshold kind), adaptive T0 and c, motion T0, kv
/// and ka, or the CUSUM limit h = κ (at least kCusumMinLimit).  Returns the
/// scale of the decision's series (what a quiet peak is divided by).
Eigen::VectorXd scale_decision(ObserverConfig& c, const Eigen::VectorXd& kappa);
/// The least limit calibration sets at `margin`: (margin − 1)·ν_i·W, the sum
/// that z held `margin` times its calibrated window mean for one window W
/// (samples) gathers.  Without it, a drift at the largest window mean leaves
/// a limit of a few hundredths that another plant or motion crosses.
Eigen::VectorXd cusum_limit_floor(double margin, const Eigen::VectorXd& drift, long window);

/// Sets `c.decision` to the start shape of `kind` (docs/observers.md,
/// "Decision kinds"), before calibrate_thresholds scales it: adaptive
/// c = 1, T0 = 3σ_i with the model's noise variances and covariance;
/// motion T0 = 1, kv = 0.5 s/rad, ka = 0.02 s²/rad; cusum ν = 0.25 (which
/// calibration replaces), h = 1 and a bias time of 1 s.
void start_decision(ObserverConfig& c, DecisionKind kind, const ModelFile& model);

/// Thresholds = margin × peak |Δτ̂| over fault-free logs after the warm-up
/// (paper §IV-E: "slightly overcome" the noise amplitude).  For the other
/// decision kinds, c.decision is scaled by margin × the peak of |Δτ̂_i|/T_i(t)
/// (adaptive, motion), or its limit set to margin × the peak CUSUM statistic
/// (cusum, normalised by thresholds at margin 1).
void calibrate_thresholds(ObserverConfig& c, const std::vector<JointLog>& logs, double margin,
                          double warmup);

}  // namespace hosmo
