/// @file
/// One tuning session (see session.hpp), moved out of `hosmo tune` unchanged.
#include "hosmo/tune/session.hpp"

#include <utility>

#include "hosmo/core/error.hpp"

namespace hosmo {

const char* session_choice_name(SessionChoice c) {
  switch (c) {
    case SessionChoice::start:
      return "start";
    case SessionChoice::local:
      return "local";
    case SessionChoice::optimum:
      break;
  }
  return "optimum";
}

TuningSessionSummary run_tuning_session(const ModelFile& model, const TuningSet& set,
                                        const ObserverConfig& start, TuningSessionOptions options,
                                        ThreadPool& pool) {
  return std::move(run_tuning_sessions(model, set, {start}, std::move(options), pool).front());
}

std::vector<TuningSessionSummary> run_tuning_sessions(const ModelFile& model, const TuningSet& set,
                                                      const std::vector<ObserverConfig>& starts,
                                                      TuningSessionOptions options,
                                                      ThreadPool& pool) {
  check_model_matches(set, model);
  std::vector<TuningRun> tuning_runs = expand_group(set, set.tuning, "tuning", model);
  std::vector<TuningRun> holdout_runs = expand_group(set, set.holdout, "holdout", model);
  const std::size_t measured = options.calibration.size();
  for (auto& r : options.calibration) tuning_runs.push_back(std::move(r));
  bool fault_free = false;
  for (const auto& r : tuning_runs) fault_free = fault_free || r.fault_free;
  if (!fault_free)
    throw InputError::at(set.source, 1, "sets.tuning.fault_free",
                         "the tuning set has no fault-free run, so thresholds cannot be "
                         "calibrated: set fault_free ≥ 1 or give --calibrate LOG.csv");
  if (options.before_simulation)
    options.before_simulation(tuning_runs.size() - measured, holdout_runs.size());
  Communicator& comm = options.comm ? *options.comm : local_communicator();
  {
    // Each rank simulates the runs it will replay (owned_runs, the
    // Evaluator's split); calibration logs are measured, not simulated.
    const bool all = comm.size() == 1 || options.simulate_all;
    auto simulate = [&](std::vector<TuningRun>& runs) {
      std::vector<long> only;
      for (long i : owned_runs(run_costs(runs), all ? 0 : comm.rank(), all ? 1 : comm.size()))
        if (!runs[static_cast<std::size_t>(i)].scenario.name.empty()) only.push_back(i);
      std::string error;
      try {
        simulate_runs(runs, pool, &only);
      } catch (const std::exception& e) {
        if (comm.size() == 1) throw;
        error = e.what();
      }
      comm.check(error);
      if (!all) share_limit_excursions(runs, only, comm);
    };
    simulate(holdout_runs);
    simulate(tuning_runs);
  }
  if (options.after_simulation) options.after_simulation(tuning_runs, holdout_runs);
  const std::size_t over_limits = runs_over_limits(tuning_runs) + runs_over_limits(holdout_runs);
  Evaluator tuning(tuning_runs, set.objective, set.scoring, pool, comm);
  Evaluator holdout(holdout_runs, set.objective, set.scoring, pool, comm);
  std::vector<TuningSessionSummary> out;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    TuningSessionSummary s;
    s.tuning_runs = tuning_runs.size();
    s.holdout_runs = holdout_runs.size();
    s.runs_over_limits = over_limits;
    TuneOptions to = options.tune;
    to.replay = i < options.replays.size() ? &options.replays[i] : nullptr;
    if (options.checkpoint)
      to.checkpoint = [&options, i](const TuneResult& r) { options.checkpoint(i, r); };
    s.result =
        tune(starts[i], options.start_margin, noise_acceleration(model), set.bounds, tuning, to);
    s.start_holdout = holdout.score(s.result.start);
    // An optimum that is the start (--max-evals 0, a stop before the
    // search, or a search that found nothing below it) scores as the start,
    // bit for bit: it is not simulated again.
    s.best_holdout = s.result.best_is_start ? s.start_holdout : holdout.score(s.result.best);
    if (s.best_holdout.objective > s.start_holdout.objective) s.choice = SessionChoice::start;
    if (s.result.has_local) {
      s.local_holdout = s.result.local_is_start ? s.start_holdout : holdout.score(s.result.local);
      if (s.local_holdout.objective < s.chosen_holdout().objective) s.choice = SessionChoice::local;
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace hosmo
