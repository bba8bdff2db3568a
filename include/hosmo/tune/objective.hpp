/// @file
/// Scoring an observer config on a set of runs: the tuner's objective
/// (docs/tuning.md).  A fault estimate does not depend on the thresholds,
/// debounce or hold, so a score replays each run once and derives the
/// alarms of eq. (19) from the recorded estimate, exactly as the runtime
/// does (a test checks this against replay()).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "hosmo/diagnosis/diagnosis.hpp"
#include "hosmo/tune/communicator.hpp"
#include "hosmo/tune/run_set.hpp"
#include "hosmo/tune/thread_pool.hpp"
#include "hosmo/tune/tuning_set.hpp"

namespace hosmo {

/// Scores of one run.
struct RunScore {
  std::string name;
  bool fault_free = false;
  bool diverged = false;
  Evaluation evaluation;
  int false_alarms = 0;  ///< rising edges over all joints
  double false_alarm_time = 0;
  int missed = 0, not_isolated = 0;  ///< not_isolated: detected, but another joint alarmed first
  /// max over joints of Q_i / T_i, Q_i the largest |Δτ̂_i| held for
  /// `debounce` samples in a row after the warm-up outside every fault window
  /// (onset to end + recovery + cross window): below 1 means no false alarm.
  double quiet_ratio = 0;
  Eigen::VectorXd quiet_peak;  ///< Q_i of this run
};

/// Scores of a set of runs and the objective J.
struct SetScore {
  /// J = P·V + P·lateness + 10·P·clearance excess + false-alarm ms + (1 − w)·mean(s_e) +
  /// w·tail mean(s_e)
  double objective = 0;
  int runs = 0, events = 0;
  int violations = 0;  ///< V = false alarms + missed + not isolated + diverged runs
  int false_alarms = 0, missed = 0, not_isolated = 0, diverged = 0;
  double mean_delay = 0;        ///< s, over detected events
  double max_delay = 0;         ///< s
  double mean_nrmse = 0;        ///< over scored events
  double tail_score = 0;        ///< mean of the worst tail_fraction of event scores (ms)
  double quiet_ratio = 0;       ///< worst RunScore::quiet_ratio
  double clearance_excess = 0;  ///< Σ over runs of max(0, quiet_ratio − clearance)
  bool deadlines = false;       ///< some run has a detection deadline (TuningRun::deadline)
  int late = 0;                 ///< events detected after their run's deadline
  double lateness = 0;          ///< Σ over late events of min(1, (delay − deadline)/deadline)
  Eigen::VectorXd thresholds;
  std::vector<RunScore> per_run;
};

/// Alarms of eq. (19) with debounce and hold from a recorded Δτ̂, the same
/// rule as FaultEstimator; at each index in `resets` the state is cleared
/// after the sample, as replay() does when it resets a diverged observer.
void alarms_from_estimate(const Eigen::MatrixXd& estimate, const Eigen::VectorXd& threshold,
                          int debounce, int hold, const std::vector<long>& resets,
                          Eigen::MatrixXi& alarm);

/// The same for any decision kind of `c` (decision.hpp): with `T` the
/// per-sample thresholds of decision_thresholds() (adaptive, motion), or
/// nullptr for c.threshold; CUSUM from c.decision.  The runtime's rule.
void alarms_from_estimate(const Eigen::MatrixXd& estimate, const ObserverConfig& c,
                          const Eigen::MatrixXd* T, const std::vector<long>& resets,
                          Eigen::MatrixXi& alarm);

/// Largest value held for `d` consecutive samples: max over k of
/// min(x_k .. x_{k+d-1}), over the samples where `use` is true (runs of
/// usable samples are windowed separately).  0 when no window fits.
double sustained_peak(const Eigen::Ref<const Eigen::VectorXd>& x, const std::vector<char>& use,
                      int d);

/// Event score s_e in ms: the detection delay (the whole window if missed)
/// plus nrmse_weight ms per % of NRMSE.
double event_score(const FaultEvent& e, const ObjectiveWeights& w, const EvaluationOptions& o);

class Evaluator {
 public:
  /// `runs` must outlive the evaluator.  With a communicator of several
  /// ranks, this rank replays and scores only the runs owned_runs() gives it
  /// (only those need a log) and the ranks exchange peaks and run scores:
  /// every score is the same, to the bit, on every rank and for any rank
  /// count.  Every rank must call the same scoring functions in the same
  /// order.
  Evaluator(const std::vector<TuningRun>& runs, const ObjectiveWeights& weights,
            const EvaluationOptions& scoring, ThreadPool& pool,
            Communicator& comm = local_communicator());

  /// Replays every run with `c` and scores it with thresholds
  /// margin_i × peak |Δτ̂_i| over the fault-free runs after the warm-up
  /// (the rule of calibrate_thresholds); writes them into c.threshold.
  /// For the other decision kinds the same rule applies to the ratio of
  /// |Δτ̂_i| to the decision's profile (c.decision as a shape, scaled), or to
  /// the CUSUM statistic (the limit), as calibrate_thresholds does.
  /// Precondition: at least one fault-free run.
  SetScore score_calibrated(ObserverConfig& c, const Eigen::VectorXd& margin);

  /// Replays every run with `c` and scores it with the robust thresholds
  ///   T_i = (1 + extra_i) · max(margin_lo · P_i, Q_i / clearance),
  /// P_i the peak fault-free |Δτ̂_i| (calibrate_thresholds' peak), Q_i the
  /// largest |Δτ̂_i| held for c.debounce samples in a row outside every fault
  /// window of every run (the largest threshold a false alarm could cross).
  /// With extra = 0 these are the lowest thresholds that keep the clearance
  /// on every run; writes them into c.threshold.  For the other decision
  /// kinds, the same rule on the decision's ratio or statistic (docs/tuning.md).
  SetScore score_robust(ObserverConfig& c, const Eigen::VectorXd& extra, double margin_lo);

  /// Replays every run and scores it with c's own thresholds.
  SetScore score(const ObserverConfig& c);

  [[nodiscard]] bool has_fault_free() const;
  [[nodiscard]] long samples() const;  ///< over all runs (of every rank)
  [[nodiscard]] const std::vector<long>& owned() const { return mine_; }

 private:
  void replay_all(const ObserverConfig& c);
  [[nodiscard]] Eigen::VectorXd fault_free_peak(long joints) const;
  /// The series the calibration works on (y_): |Δτ̂|/U for the adaptive and
  /// motion kinds (U the profile of c.decision), the restarted CUSUM
  /// statistic for cusum; their fault-free peak and quiet peaks.
  void decision_series(const ObserverConfig& c);
  [[nodiscard]] Eigen::VectorXd series_fault_free_peak(long joints) const;
  SetScore finish(const ObserverConfig& c);
  const std::vector<TuningRun>& runs_;
  ObjectiveWeights weights_;
  EvaluationOptions scoring_;
  ThreadPool& pool_;
  Communicator& comm_;
  std::vector<long> costs_, mine_;  ///< samples per run; the runs of this rank
  /// f(u) for every owned run u, on the pool; with several ranks, an error
  /// on any rank is thrown on every rank (Communicator::check).
  void for_owned(const std::function<void(std::size_t)>& f);
  /// Every rank's scores_ of its runs, on every rank.
  void gather_scores();
  std::vector<Diagnosis> diag_;
  std::vector<std::vector<long>> resets_;
  std::vector<std::vector<char>>
      quiet_;  ///< per run: after the warm-up, outside every fault window
  void quiet_peaks(const ObserverConfig& c);
  std::vector<RunScore> scores_;
  std::vector<DecisionTrace> traces_;
  std::vector<Eigen::MatrixXd> series_, thresholds_t_;
  Eigen::VectorXd quiet_scale_;  ///< quiet_ratio = quiet_peak / quiet_scale_ (scale_decision's)
  /// The model terms each owned run keeps between replays (spatial arms),
  /// while their sum stays within kTermsBudget bytes: the runs beyond it
  /// are replayed without (the same numbers, slower).
  std::vector<ReplayTerms> terms_;
  std::vector<char> keep_terms_;
  ObserverKind terms_kind_ = ObserverKind::super_twisting;
};

/// The memory the kept replay terms of one Evaluator may take (bytes).
inline constexpr std::size_t kTermsBudget = std::size_t{1} << 30;

}  // namespace hosmo
