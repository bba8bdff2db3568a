/// @file
/// The optimisation driver: decision variables with bounds from theory, a
/// global NLopt phase then a local one, started from the rule-based config.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hosmo/core/model.hpp"
#include "hosmo/tune/objective.hpp"
#include "hosmo/tune/tune_replay.hpp"
#include "hosmo/tune/tuning_set.hpp"

namespace hosmo {

/// One decision variable (docs/tuning.md, Decision variables).
struct Variable {
  std::string name;  ///< e.g. "alpha2", "margin1", "debounce"
  double lower = 0, upper = 0, start = 0;
  bool log_scale = false;  ///< optimised as log(value)
};

/// Maps a decision vector to an observer config and back.
class DecisionSpace {
 public:
  /// Variables for `start`'s observer kind; `noise_acceleration` is the
  /// per-joint bound max_q (B⁻¹)_ii · 3σ_i that α must exceed (sliding needs
  /// the sign gain above the acceleration the model cannot explain).
  DecisionSpace(const ObserverConfig& start, const Eigen::VectorXd& start_margin,
                const Eigen::VectorXd& noise_acceleration, const TuningBounds& bounds);

  [[nodiscard]] const std::vector<Variable>& variables() const { return vars_; }
  [[nodiscard]] int size() const { return static_cast<int>(vars_.size()); }
  /// Optimiser coordinates (log for log-scale variables) of the start and bounds.
  [[nodiscard]] std::vector<double> start() const;
  [[nodiscard]] std::vector<double> lower() const;
  [[nodiscard]] std::vector<double> upper() const;
  /// The names of the optimiser's coordinates, in order: a variable's name,
  /// "ln_" before it for a log-scale one (tune --history's x columns).
  [[nodiscard]] std::vector<std::string> coordinate_names() const;
  /// Applies x to a copy of the start config; margins into `margin`.
  [[nodiscard]] ObserverConfig apply(const std::vector<double>& x, Eigen::VectorXd& margin) const;

 private:
  void add(const std::string& name, double lo, double hi, double start, bool log_scale);
  ObserverConfig start_;
  Eigen::VectorXd start_margin_;
  std::vector<Variable> vars_;
};

struct TuneResult;

struct TuneOptions {
  int max_evals = 800;
  double global_share = 0.6;                    ///< of max_evals for the global phase
  std::string global_algorithm = "GN_CRS2_LM";  ///< NLopt name, or "none"
  std::string local_algorithm = "LN_SBPLX";     ///< NLopt name, or "none"
  /// After the global and local phases, also run the local algorithm alone
  /// from the start (max_evals - 1 more evaluations, the search of
  /// global_algorithm "none"), kept apart as TuneResult::local: the
  /// caller chooses between the two optima on runs neither was tuned on
  /// (tune --also-local).  Needs both algorithms (InputError otherwise).
  bool also_local = false;
  std::uint64_t seed = 1;
  /// Called after every evaluation with (evaluations, best objective so far).
  std::function<void(int, double)> progress;
  /// Asked once before the search and after every evaluation (at the same
  /// points on every rank, so it may be collective): true ends the search
  /// there, and the result is the best of the evaluations made so far
  /// (TuneResult::stopped).  Empty: the search runs its whole budget.
  std::function<bool()> stop;
  /// An earlier run's evaluations to give back (null: none).  Its rows must
  /// be this tune's: the same start objective and variables (InputError
  /// naming the file's line otherwise), and every replayed row the point the
  /// search asks for (InputError at the first that is not).
  const TuneReplay* replay = nullptr;
  /// Called after every evaluation with the result so far (its history
  /// holds every evaluation made): `tune --checkpoint` writes it.
  std::function<void(const TuneResult&)> checkpoint;
};

struct TuneResult {
  ObserverConfig start, best;  ///< thresholds calibrated on the tuning set's fault-free runs
  Eigen::VectorXd start_margin, best_margin;
  SetScore start_score, best_score;  ///< on the tuning set
  int evaluations = 0;
  std::string algorithm;        ///< e.g. "GN_CRS2_LM (480) + LN_SBPLX (320)"
  std::vector<double> history;  ///< objective of every evaluation, in order
  /// The optimiser's point of every evaluation (history's order), and the
  /// names of its coordinates; start_x is the start's (history row 0).
  std::vector<std::vector<double>> history_x;
  std::vector<std::string> coordinates;
  std::vector<double> start_x;
  int replayed = 0;  ///< evaluations given back from TuneOptions::replay
  /// TuneOptions::stop ended the search before its budget: `evaluations`
  /// of max_evals were made, and `best` is the best of them.
  bool stopped = false;
  /// TuneOptions::also_local: the best of the local search from the start
  /// alone (its evaluations follow the main search's in history), with its
  /// margin and score on the tuning set; the start where it found nothing
  /// better.  It is what a tune with global_algorithm "none" returns as
  /// `best`, bit for bit.
  bool has_local = false;
  ObserverConfig local;
  Eigen::VectorXd local_margin;
  SetScore local_score;
  int local_evaluations = 0;  ///< of `evaluations`
  /// `best` (`local`) is `start` itself, bit for bit: no evaluation scored
  /// below the start (or there was none, as after a stop before that
  /// search), so a hold-out needs to score only the start.
  bool best_is_start = true;
  bool local_is_start = true;
};

/// A result's history as `tune --history` holds it (history_csv,
/// hosmo/io/tune_history.hpp): row 0 the start, then every evaluation.
inline TuneReplay history_of(const TuneResult& r) {
  TuneReplay h;
  h.variables = r.coordinates;
  h.start = r.start_score.objective;
  h.start_x = r.start_x;
  h.objective = r.history;
  h.x = r.history_x;
  return h;
}

/// Tunes `start` (rule-based, from rule_based_config) on `tuning`.  With
/// max_evals = 0 the result is the start with thresholds calibrated at
/// `start_margin`.  Deterministic for a given seed.
TuneResult tune(const ObserverConfig& start, const Eigen::VectorXd& start_margin,
                const Eigen::VectorXd& noise_acceleration, const TuningBounds& bounds,
                Evaluator& tuning, const TuneOptions& options);

/// max_q (B⁻¹)_ii · 3σ_i for a model (the sliding lower bound of α).
Eigen::VectorXd noise_acceleration(const ModelFile& model);

/// Throws InputError unless `name` is a derivative-free NLopt algorithm or
/// "none"; the message starts with `where` (an option, or a file and its
/// field), which says which of the two algorithms is wrong.
void check_algorithm(const std::string& name, const std::string& where);

/// Throws InputError when `also_local` (TuneOptions::also_local) has no
/// search beside which to run: a global and a local algorithm and
/// max_evals > 0.  The message starts with `where` (an option, or a file
/// and its field).
void check_also_local(bool also_local, const std::string& global, const std::string& local,
                      int max_evals, const std::string& where);

}  // namespace hosmo
