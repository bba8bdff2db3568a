/// @file
/// One tuning as a library call: what `hosmo tune` does between reading its
/// files and writing its outputs.  Expands the set's tuning and hold-out
/// groups around the model, simulates them, appends measured calibration
/// logs, tunes from the rule-based start and scores start and optimum on the
/// hold-out runs.  A campaign runs many of these (docs/tuning.md).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

#include "hosmo/core/model.hpp"
#include "hosmo/core/records.hpp"
#include "hosmo/tune/communicator.hpp"
#include "hosmo/tune/objective.hpp"
#include "hosmo/tune/run_set.hpp"
#include "hosmo/tune/thread_pool.hpp"
#include "hosmo/tune/tuner.hpp"
#include "hosmo/tune/tuning_set.hpp"

namespace hosmo {

struct TuningSessionOptions {
  TuneOptions tune;              ///< evaluations, algorithms, seed, progress
  Eigen::VectorXd start_margin;  ///< thresholds of the start = margin × peak fault-free |Δτ̂|
  /// Measured fault-free logs (named) appended to the tuning runs for the
  /// thresholds; they are not simulated.
  std::vector<TuningRun> calibration;
  /// Called before the simulation with (simulated tuning runs, hold-out runs).
  std::function<void(std::size_t, std::size_t)> before_simulation;
  /// Called once every run is simulated (for example to write their logs).
  std::function<void(const std::vector<TuningRun>&, const std::vector<TuningRun>&)>
      after_simulation;
  /// The ranks the runs are divided among (communicator.hpp); null: this
  /// process alone.  Every rank calls the session with the same arguments.
  Communicator* comm = nullptr;
  /// With several ranks, simulate every run on every rank (not only the
  /// rank's own), for an after_simulation that needs them all.
  bool simulate_all = false;
  /// An earlier run's evaluations per start (tune --resume), in the starts'
  /// order; fewer than the starts: the others have none.  tune.replay is
  /// set from it for each start.
  std::vector<TuneReplay> replays;
  /// tune.checkpoint with the index of the start it is tuning.
  std::function<void(std::size_t, const TuneResult&)> checkpoint;
};

/// Which config a session returns (TuningSessionSummary::choice).
enum class SessionChoice { optimum, start, local };

/// "optimum", "start" or "local" (the provenance's and --json's `chosen`).
const char* session_choice_name(SessionChoice c);

struct TuningSessionSummary {
  TuneResult result;                     ///< start and optimum, scored on the tuning runs
  SetScore start_holdout, best_holdout;  ///< the same configs on the hold-out runs
  SetScore local_holdout;                ///< result.local's, when result.has_local
  /// The config with the lowest objective on the hold-out runs: the
  /// optimum, or the start when the optimum scored worse (tuning never
  /// returns a config worse than its start where it is checked on runs it
  /// was not tuned on), or the local search's optimum (tune --also-local)
  /// when it scored below both.  Ties go to the optimum, then the start.
  SessionChoice choice = SessionChoice::optimum;
  [[nodiscard]] bool start_kept() const { return choice == SessionChoice::start; }
  [[nodiscard]] const ObserverConfig& chosen() const {
    return choice == SessionChoice::start   ? result.start
           : choice == SessionChoice::local ? result.local
                                            : result.best;
  }
  [[nodiscard]] const SetScore& chosen_holdout() const {
    return choice == SessionChoice::start   ? start_holdout
           : choice == SessionChoice::local ? local_holdout
                                            : best_holdout;
  }
  /// The choice as the provenance names it: "start" also when no
  /// evaluation ran (the optimum is then the start).
  [[nodiscard]] const char* chosen_name() const {
    return result.evaluations == 0 ? "start" : session_choice_name(choice);
  }
  std::size_t tuning_runs = 0, holdout_runs = 0;  ///< tuning_runs includes calibration logs
  /// Simulated runs (both groups) whose motion leaves the robot's joint
  /// ranges or speeds (TuningRun::limit_excursions): the same on every rank.
  std::size_t runs_over_limits = 0;
};

/// Tunes `start` (rule_based_config of `model`) on `set`.  Throws InputError
/// when the model was not identified for the set's robot or when no
/// fault-free run calibrates the thresholds.  Deterministic for a seed, for
/// any thread count of `pool`.
TuningSessionSummary run_tuning_session(const ModelFile& model, const TuningSet& set,
                                        const ObserverConfig& start, TuningSessionOptions options,
                                        ThreadPool& pool);

/// The same for several starts (for example one per decision kind) on the
/// same simulated runs: one summary per start, in order.
std::vector<TuningSessionSummary> run_tuning_sessions(const ModelFile& model, const TuningSet& set,
                                                      const std::vector<ObserverConfig>& starts,
                                                      TuningSessionOptions options,
                                                      ThreadPool& pool);

}  // namespace hosmo
