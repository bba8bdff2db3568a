/// @file
/// From a tuning set and an identified model to the closed-loop runs the
/// tuner scores: scenarios expanded per seed, fault shape, joint and onset,
/// simulated once and kept in memory (the observer does not change the
/// plant's motion, so every evaluation is a replay of the same logs).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hosmo/core/model.hpp"
#include "hosmo/core/records.hpp"
#include "hosmo/tune/communicator.hpp"
#include "hosmo/tune/thread_pool.hpp"
#include "hosmo/tune/tuning_set.hpp"

namespace hosmo {

/// One run of a set: its scenario and, after simulate_runs, its log.
struct TuningRun {
  std::string name;  ///< e.g. "tuning/s1/abrupt/j2"
  Scenario scenario;
  bool fault_free = false;
  double deadline = 0;  ///< s, its fault template's detection deadline; 0: none
  JointLog log;         ///< t, q, τ and the true Δτ
  /// Where the run's true motion leaves the robot's joint ranges or speeds,
  /// one line per joint (limit_excursions of simulator.hpp; spatial robot
  /// files only, empty otherwise).  The simulator does not stop there.
  std::vector<std::string> limit_excursions;
};

/// Checks that `model` was identified for the set's robot (name, joints,
/// link lengths, torque limits); throws InputError naming the set file.
void check_model_matches(const TuningSet& set, const ModelFile& model);

/// Expands one group ("tuning" or "holdout") into scenarios around the
/// identified model: the controller and the plant start from θ̂, the plant
/// draws θ ~ N(θ̂, scale² Cov θ̂) with the group seed (one physical robot per
/// seed), each run has its own noise seed; signs of additive faults
/// alternate from run to run.  Logs are not simulated yet.
std::vector<TuningRun> expand_group(const TuningSet& set, const RunGroup& group,
                                    const std::string& group_name, const ModelFile& model);

/// Simulates every run (in parallel; the result does not depend on the
/// thread count).  `progress(done, total)` is called from the caller's thread.
/// With `only`, just the runs of those indices (a rank's own runs).
void simulate_runs(std::vector<TuningRun>& runs, ThreadPool& pool,
                   const std::vector<long>* only = nullptr);

/// Collective: every rank passes the indices of the runs it simulated (its
/// `only`); afterwards every rank holds every run's limit_excursions, as one
/// process would have them.
void share_limit_excursions(std::vector<TuningRun>& runs, const std::vector<long>& simulated,
                            Communicator& comm);

/// How many of the runs leave the robot's joint limits (limit_excursions).
std::size_t runs_over_limits(const std::vector<TuningRun>& runs);

/// The runs' limit excursions, one line per run and joint, in run order:
/// "<run name>: joint <i>: <what>".  Empty when no run leaves the limits.
std::vector<std::string> limit_excursion_lines(const std::vector<TuningRun>& runs);

/// The cost of each run for dividing runs among ranks: its samples, known
/// before the simulation (the scenario's duration over its sample time; a
/// measured log's own length).
std::vector<long> run_costs(const std::vector<TuningRun>& runs);

/// A calibration log (measured, fault-free) as a run.
TuningRun calibration_run(const std::string& name, JointLog log);

}  // namespace hosmo
