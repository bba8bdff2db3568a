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
  /// Applies x to a copy of the start config; margins into `margin`.
  [[nodiscard]] ObserverConfig apply(const std::vector<double>& x, Eigen::VectorXd& margin) const;

 private:
  void add(const std::string& name, double lo, double hi, double start, bool log_scale);
  ObserverConfig start_;
  Eigen::VectorXd start_margin_;
  std::vector<Variable> vars_;
};

struct TuneOptions {
  int max_evals = 800;
  double global_share = 0.6;                    ///< of max_evals for the global phase
  std::string global_algorithm = "GN_CRS2_LM";  ///< NLopt name, or "none"
  std::string local_algorithm = "LN_SBPLX";     ///< NLopt name, or "none"
  std::uint64_t seed = 1;
  /// Called after every evaluation with (evaluations, best objective so far).
  std::function<void(int, double)> progress;
  /// Asked once before the search and after every evaluation (at the same
  /// points on every rank, so it may be collective): true ends the search
  /// there, and the result is the best of the evaluations made so far
  /// (TuneResult::stopped).  Empty: the search runs its whole budget.
  std::function<bool()> stop;
};

struct TuneResult {
  ObserverConfig start, best;  ///< thresholds calibrated on the tuning set's fault-free runs
  Eigen::VectorXd start_margin, best_margin;
  SetScore start_score, best_score;  ///< on the tuning set
  int evaluations = 0;
  std::string algorithm;        ///< e.g. "GN_CRS2_LM (480) + LN_SBPLX (320)"
  std::vector<double> history;  ///< objective of every evaluation, in order
  /// TuneOptions::stop ended the search before its budget: `evaluations`
  /// of max_evals were made, and `best` is the best of them.
  bool stopped = false;
};

/// Tunes `start` (rule-based, from rule_based_config) on `tuning`.  With
/// max_evals = 0 the result is the start with thresholds calibrated at
/// `start_margin`.  Deterministic for a given seed.
TuneResult tune(const ObserverConfig& start, const Eigen::VectorXd& start_margin,
                const Eigen::VectorXd& noise_acceleration, const TuningBounds& bounds,
                Evaluator& tuning, const TuneOptions& options);

/// max_q (B⁻¹)_ii · 3σ_i for a model (the sliding lower bound of α).
Eigen::VectorXd noise_acceleration(const ModelFile& model);

/// Throws InputError unless `name` is an NLopt algorithm or "none".
void check_algorithm(const std::string& name);

}  // namespace hosmo
