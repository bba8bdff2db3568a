/// @file
/// Tuning runs: expansion of a set and cached simulation.
#include "hosmo/tune/run_set.hpp"

#include <cmath>

#include "hosmo/core/error.hpp"
#include "hosmo/sim/simulator.hpp"

namespace hosmo {

namespace {

const char* kind_name(FaultSpec::Kind k) {
  switch (k) {
    case FaultSpec::Kind::abrupt:
      return "abrupt";
    case FaultSpec::Kind::sinusoidal:
      return "sinusoidal";
    case FaultSpec::Kind::ramp:
      return "ramp";
    case FaultSpec::Kind::intermittent:
      return "intermittent";
    case FaultSpec::Kind::loss_of_effectiveness:
      return "loss_of_effectiveness";
    case FaultSpec::Kind::stuck:
      return "stuck";
  }
  return "?";
}

}  // namespace

void check_model_matches(const TuningSet& set, const ModelFile& model) {
  const RobotDescription& a = set.tuning.base.robot;
  const RobotDescription& b = model.robot;
  std::string why;
  if (a.joints != b.joints)
    why =
        std::to_string(b.joints) + " joints, the scenarios' robot has " + std::to_string(a.joints);
  else if (a.name != b.name)
    why = "robot '" + b.name + "', the scenarios' robot is '" + a.name + "'";
  else if (!a.lengths.isApprox(b.lengths, 1e-9))
    why = "other link lengths than the scenarios' robot";
  else if (!(a.torque_limits.array() == b.torque_limits.array()).all())
    why = "other torque limits than the scenarios' robot";
  if (!why.empty())
    throw InputError::at(set.tuning.scenario_file, 1, "robot",
                         "the model was identified for another robot: it has " + why);
}

std::vector<TuningRun> expand_group(const TuningSet& set, const RunGroup& g,
                                    const std::string& group_name, const ModelFile& model) {
  std::vector<TuningRun> runs;
  const RobotDescription identified = model.identified_robot();
  const long n = identified.joints;
  long index = 0;  // run index within the group: picks the onset, the sign and the noise seed
  for (const std::uint64_t seed : g.seeds) {
    auto around_model = [&](Scenario sc) {
      const double h = sc.robot.sample_time;
      sc.robot = identified;
      sc.robot.sample_time = h;
      sc.plant.relative_std = 0.0;
      sc.plant.sample_variance = false;
      sc.plant.covariance = set.covariance_scale * set.covariance_scale * model.covariance;
      sc.plant.seed = seed;
      // The scenario's unmodelled Coulomb friction is a guess for a model
      // without it; a model with Coulomb columns (identify's --extras auto
      // finds them) carries its own in θ̂, drawn with the rest: adding the
      // guess would double the friction of every tuning run.
      if (model.extras.coulomb) sc.plant.coulomb = Eigen::VectorXd();
      // The group's mismatch: plant terms the model has no part of.
      sc.plant.payload += g.mismatch_payload;
      if (g.mismatch_coulomb.size() == n)
        sc.plant.coulomb = sc.plant.coulomb.size() == n
                               ? Eigen::VectorXd(sc.plant.coulomb + g.mismatch_coulomb)
                               : g.mismatch_coulomb;
      sc.faults.clear();
      return sc;
    };
    const Scenario base = around_model(g.base), calibration = around_model(g.calibration);
    auto add = [&](const std::string& what, const std::vector<FaultSpec>& faults) {
      TuningRun r;
      r.name = group_name + "/s" + std::to_string(seed) + "/" + what;
      r.scenario = faults.empty() ? calibration : base;
      r.scenario.name = r.name;
      r.scenario.seed = seed * 1000003ULL + static_cast<std::uint64_t>(index) + 1;
      r.scenario.faults = faults;
      r.fault_free = faults.empty();
      r.scenario.log.velocities = r.scenario.log.accelerations = false;
      runs.push_back(std::move(r));
      ++index;
    };
    for (int k = 0; k < g.fault_free; ++k) add("fault_free" + std::to_string(k + 1), {});
    for (const FaultTemplate& t : set.faults) {
      for (int j : t.joints) {
        FaultSpec f;
        f.kind = t.kind;
        f.joint = j;
        f.start = g.onsets[static_cast<std::size_t>(index) % g.onsets.size()];
        f.end = f.start + set.fault_duration;
        const double sign = index % 2 == 0 ? -1.0 : 1.0;
        double limit = identified.torque_limits(j);
        if (!std::isfinite(limit)) limit = 1.0;
        if (t.kind == FaultSpec::Kind::loss_of_effectiveness)
          f.magnitude = t.magnitude(j);
        else
          f.magnitude = sign * t.magnitude(j) * limit;
        f.frequency = t.frequency;
        f.phase = t.phase;
        f.ramp_time = t.ramp_time;
        f.period = t.period;
        f.duty = t.duty;
        (void)n;
        add(std::string(kind_name(t.kind)) + "/j" + std::to_string(j + 1), {f});
        runs.back().deadline = t.deadline;
      }
    }
  }
  return runs;
}

void simulate_runs(std::vector<TuningRun>& runs, ThreadPool& pool, const std::vector<long>* only) {
  const long count = only ? static_cast<long>(only->size()) : static_cast<long>(runs.size());
  pool.parallel_for(count, [&](long i) {
    TuningRun& r = runs[static_cast<std::size_t>(only ? (*only)[static_cast<std::size_t>(i)] : i)];
    const SimulationResult s = simulate(r.scenario);
    r.log.source = r.name;
    r.limit_excursions = limit_excursions(r.scenario, s);
    // The run's log is what `simulate` writes for its scenario: every
    // sample on k·h, or, for a scenario that records as a real controller
    // does, its lost packets and jittered stamps, with the periods each
    // sample closes (JointLog::steps) as observe's stamp grid finds them, so
    // that the replay bridges the gaps as observe does.
    const LoggedSamples kept = logged_samples(s, r.scenario.log, r.scenario.seed);
    const long m = static_cast<long>(kept.rows.size());
    r.log.t.resize(m);
    r.log.q.resize(s.q.rows(), m);
    r.log.tau.resize(s.tau.rows(), m);
    r.log.fault.resize(s.fault.rows(), m);
    std::vector<int> steps(static_cast<std::size_t>(m), 0);
    bool gaps = false;
    for (long k = 0; k < m; ++k) {
      const long row = kept.rows[static_cast<std::size_t>(k)];
      r.log.t(k) = kept.stamps[static_cast<std::size_t>(k)];
      r.log.q.col(k) = s.q.col(row);
      r.log.tau.col(k) = s.tau.col(row);
      r.log.fault.col(k) = s.fault.col(row);
      if (k > 0) {
        steps[static_cast<std::size_t>(k)] =
            static_cast<int>(row - kept.rows[static_cast<std::size_t>(k - 1)]);
        gaps = gaps || steps[static_cast<std::size_t>(k)] > 1;
      }
    }
    r.log.steps.clear();
    if (gaps) r.log.steps = std::move(steps);
  });
}

std::size_t runs_over_limits(const std::vector<TuningRun>& runs) {
  std::size_t n = 0;
  for (const TuningRun& r : runs) n += r.limit_excursions.empty() ? 0 : 1;
  return n;
}

void share_limit_excursions(std::vector<TuningRun>& runs, const std::vector<long>& simulated,
                            Communicator& comm) {
  // "<index>\t<line>\n" for each line of this rank's runs; a line never
  // holds a tab or a newline (limit_excursions formats numbers and words).
  std::string mine;
  for (long i : simulated)
    for (const std::string& line : runs[static_cast<std::size_t>(i)].limit_excursions)
      mine += std::to_string(i) + '\t' + line + '\n';
  const std::vector<std::string> all = comm.all_gather(mine);
  for (int rank = 0; rank < static_cast<int>(all.size()); ++rank) {
    if (rank == comm.rank()) continue;
    const std::string& b = all[static_cast<std::size_t>(rank)];
    for (std::size_t at = 0; at < b.size();) {
      const std::size_t tab = b.find('\t', at), end = b.find('\n', at);
      const long i = std::stol(b.substr(at, tab - at));
      runs.at(static_cast<std::size_t>(i))
          .limit_excursions.push_back(b.substr(tab + 1, end - tab - 1));
      at = end + 1;
    }
  }
}

std::vector<std::string> limit_excursion_lines(const std::vector<TuningRun>& runs) {
  std::vector<std::string> out;
  for (const TuningRun& r : runs)
    for (const std::string& line : r.limit_excursions) out.push_back(r.name + ": " + line);
  return out;
}

std::vector<long> run_costs(const std::vector<TuningRun>& runs) {
  std::vector<long> c;
  c.reserve(runs.size());
  for (const TuningRun& r : runs)
    c.push_back(r.scenario.name.empty()
                    ? r.log.samples()
                    : std::lround(r.scenario.duration / r.scenario.robot.sample_time) + 1);
  return c;
}

TuningRun calibration_run(const std::string& name, JointLog log) {
  TuningRun r;
  r.name = name;
  r.fault_free = true;
  r.log = std::move(log);
  r.log.fault = Eigen::MatrixXd::Zero(r.log.q.rows(), r.log.samples());
  return r;
}

}  // namespace hosmo
