/// @file
/// Decision variables and the NLopt global-then-local optimisation.
#include "hosmo/tune/tuner.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "hosmo/core/error.hpp"
#include "hosmo/core/number.hpp"

namespace hosmo {

namespace {
/// σ_i of the adaptive decision's noise (the unit of its T0 ratio).
double noise_sigma(const ObserverConfig& c, long i) {
  return std::max(1e-9, std::sqrt(c.decision.noise_variance(i)));
}
}  // namespace

void DecisionSpace::add(const std::string& name, double lo, double hi, double start,
                        bool log_scale) {
  if (!(lo <= hi))
    throw InputError("tuning bound of " + name + ": lower " + format_number(lo) +
                     " is above upper " + format_number(hi));
  vars_.push_back({name, lo, hi, std::clamp(start, lo, hi), log_scale});
}

DecisionSpace::DecisionSpace(const ObserverConfig& s, const Eigen::VectorXd& margin,
                             const Eigen::VectorXd& noise_acc, const TuningBounds& b)
    : start_(s), start_margin_(margin) {
  const long n = s.robot.joints;
  const double h = s.sample_time;
  if (s.kind == ObserverKind::super_twisting) {
    // α must exceed the acceleration of the torque noise alone; a
    // gain_scale whose upper end is below that on some joint leaves no α.
    long worst = -1;
    double need = 0;
    for (long i = 0; i < n; ++i)
      if (noise_acc(i) > b.gain_scale_hi * s.alpha(i) && noise_acc(i) / s.alpha(i) > need) {
        worst = i;
        need = noise_acc(i) / s.alpha(i);
      }
    if (worst >= 0) {
      const double unit = std::pow(10.0, std::floor(std::log10(need)) - 2);  // 3 digits, up
      throw InputError(
          "the tuning set's bounds.gain_scale: its upper bound " + format_number(b.gain_scale_hi) +
          " puts joint " + std::to_string(worst + 1) + "'s alpha (at most " +
          format_significant(b.gain_scale_hi * s.alpha(worst), 4) +
          ") below the acceleration of the torque noise alone (" +
          format_significant(noise_acc(worst), 4) +
          "), which alpha must exceed for the observer to slide: give an upper bound of at "
          "least " +
          format_significant(std::ceil(need / unit) * unit, 3) + " (every joint's need)");
    }
  }
  for (long i = 0; i < n; ++i) {
    const std::string j = std::to_string(i + 1);
    switch (s.kind) {
      case ObserverKind::super_twisting: {
        // α above the acceleration the model cannot explain (noise alone);
        // λ = κ√α with κ between Levant 2003's practice (1.43) rounded down
        // and Levant 1998's sufficient condition (≈ 9.2 at α = 1.1 C).
        const double a0 = s.alpha(i);
        add("alpha" + j, std::max(noise_acc(i), b.gain_scale_lo * a0), b.gain_scale_hi * a0, a0,
            true);
        add("lambda_ratio" + j, 1.0, 10.0, s.lambda(i) / std::sqrt(a0), false);
        break;
      }
      case ObserverKind::sub_optimal: {
        const double g0 = s.gain(i);
        add("gain" + j, b.gain_scale_lo * g0, b.gain_scale_hi * g0, g0, true);
        add("alpha_star" + j, 0.1, 1.0, s.alpha_star(i), false);  // α* ∈ (0, 1]
        // β: the sliding manifold's bandwidth, well below the sample rate.
        add("beta" + j, 2.0, std::min(200.0, 0.2 / h), s.beta(i), true);
        break;
      }
      case ObserverKind::momentum:
        // K h ≤ 0.5 keeps the discrete residual well damped.
        add("momentum_gain" + j, 2.0, 0.5 / h, s.momentum_gain(i), true);
        break;
    }
    add("a" + j, b.a_lo, b.a_hi, s.a(i), false);
    // The decision's shape (docs/tuning.md); its scale is calibrated.
    switch (s.decision.kind) {
      case DecisionKind::threshold:
        break;
      case DecisionKind::adaptive:
        // T0_i = ratio · σ_i against c_i = 1: 0 is a threshold proportional
        // to the uncertainty, a large ratio the fixed threshold.
        add("t0_ratio" + j, 0.0, 20.0, s.decision.t0(i) / (s.decision.c(i) * noise_sigma(s, i)),
            false);
        break;
      case DecisionKind::motion:
        // T_i = T0_i (1 + kv_i |q̇_i| + ka_i ‖q̈‖) before scaling.
        add("kv" + j, 0.0, 5.0, s.decision.kv(i) / s.decision.t0(i), false);
        add("ka" + j, 0.0, 0.5, s.decision.ka(i) / s.decision.t0(i), false);
        break;
      case DecisionKind::cusum:
        add("drift" + j, kCusumMinDrift, kCusumMaxDrift, s.decision.drift(i), false);
        break;
    }
    // Threshold headroom above the lowest robust threshold (score_robust).
    add("threshold_extra" + j, 0.0, b.margin_hi / b.margin_lo - 1.0, 0.0, false);
  }
  // One eq. (16) time constant for every joint: z̄2 is filtered before the
  // B(q) product, and unequal lags would break the decoupling B z̄2 relies on
  // (a fault on one joint would leak into the others' estimates).
  add("p", b.p_lo, b.p_hi, s.p.mean(), false);
  add("debounce", b.debounce_lo, b.debounce_hi + 0.999, s.debounce, false);
  // The CUSUM's bias estimate: one time constant for every joint.
  if (s.decision.kind == DecisionKind::cusum && s.decision.bias_time > 0)
    add("bias_time", 0.2, 10.0, s.decision.bias_time, true);
}

std::vector<double> DecisionSpace::start() const {
  std::vector<double> x;
  for (const auto& v : vars_) x.push_back(v.log_scale ? std::log(v.start) : v.start);
  return x;
}
std::vector<double> DecisionSpace::lower() const {
  std::vector<double> x;
  for (const auto& v : vars_) x.push_back(v.log_scale ? std::log(v.lower) : v.lower);
  return x;
}
std::vector<double> DecisionSpace::upper() const {
  std::vector<double> x;
  for (const auto& v : vars_) x.push_back(v.log_scale ? std::log(v.upper) : v.upper);
  return x;
}

std::vector<std::string> DecisionSpace::coordinate_names() const {
  std::vector<std::string> names;
  for (const auto& v : vars_) names.push_back(v.log_scale ? "ln_" + v.name : v.name);
  return names;
}

ObserverConfig DecisionSpace::apply(const std::vector<double>& x, Eigen::VectorXd& margin) const {
  ObserverConfig c = start_;
  margin = Eigen::VectorXd::Zero(start_margin_.size());
  for (std::size_t k = 0; k < vars_.size(); ++k) {
    const Variable& v = vars_[k];
    const double val = std::clamp(v.log_scale ? std::exp(x[k]) : x[k], v.lower, v.upper);
    const std::string& nm = v.name;
    if (nm == "debounce") {
      c.debounce = std::max(1, static_cast<int>(std::floor(val)));
      continue;
    }
    if (nm == "p") {
      c.p.setConstant(val);
      continue;
    }
    if (nm == "bias_time") {
      c.decision.bias_time = val;
      continue;
    }
    // The joint is the trailing number of the name.
    const std::size_t cut = nm.find_last_not_of("0123456789") + 1;
    const long i = std::stol(nm.substr(cut)) - 1;
    const std::string key = nm.substr(0, cut);
    if (key == "alpha") {
      c.alpha(i) = val;
    } else if (key == "lambda_ratio") {
      c.lambda(i) = val;  // × √α below, once α is known
    } else if (key == "gain") {
      c.gain(i) = val;
    } else if (key == "alpha_star") {
      c.alpha_star(i) = val;
    } else if (key == "beta") {
      c.beta(i) = val;
    } else if (key == "momentum_gain") {
      c.momentum_gain(i) = val;
    } else if (key == "a") {
      c.a(i) = val;
    } else if (key == "threshold_extra") {
      margin(i) = val;
    } else if (key == "t0_ratio") {
      c.decision.c(i) = 1.0;
      c.decision.t0(i) = val * noise_sigma(start_, i);
    } else if (key == "kv") {
      c.decision.t0(i) = 1.0;
      c.decision.kv(i) = val;
    } else if (key == "ka") {
      c.decision.t0(i) = 1.0;
      c.decision.ka(i) = val;
    } else if (key == "drift") {
      c.decision.drift(i) = val;
    }
  }
  if (c.kind == ObserverKind::super_twisting) c.lambda = c.lambda.cwiseProduct(c.alpha.cwiseSqrt());
  return c;
}

namespace {

nlopt::algorithm algorithm_named(const std::string& name) {
  // By name against each algorithm's own: nlopt_algorithm_from_string
  // returns -1 as an nlopt_algorithm for an unknown name, a value outside
  // the enum's (undefined behaviour to load; clang's UBSan stops on it).
  for (int k = 0; k < NLOPT_NUM_ALGORITHMS; ++k) {
    const auto a = static_cast<nlopt_algorithm>(k);
    if (const char* known = nlopt_algorithm_to_string(a); known && name == known) {
      // The objective is a batch of simulations: no gradient.  NLopt would
      // call a gradient-based algorithm's objective for one, get none, and
      // stop or fail ("nlopt invalid argument") after a few evaluations.
      if (name.rfind("GD_", 0) == 0 || name.rfind("LD_", 0) == 0)
        throw InputError("NLopt algorithm '" + name +
                         "' needs gradients, and tune's objective (simulated runs) has none: "
                         "give a derivative-free one (GN_* global, LN_* local)");
      if (name.rfind("AUGLAG", 0) == 0 || name.rfind("G_MLSL", 0) == 0)
        throw InputError("NLopt algorithm '" + name +
                         "' needs a subsidiary optimizer, which tune does not set: give a "
                         "GN_* global or LN_* local algorithm");
      return static_cast<nlopt::algorithm>(a);
    }
  }
  throw InputError("unknown NLopt algorithm '" + name +
                   "' (for example GN_CRS2_LM, GN_ISRES, GN_DIRECT_L, LN_SBPLX, LN_BOBYQA, "
                   "LN_NELDERMEAD, or none)");
}

struct Search {
  const DecisionSpace* space;
  Evaluator* eval;
  const TuneOptions* options;
  TuneResult* result;
  std::vector<double> best_x;
  double best = std::numeric_limits<double>::infinity();
  double margin_lo = 1.1;
  /// A replayed row that is not the point asked for (TuneOptions::replay):
  /// the search is ended and tune() throws this.
  std::string replay_error;
  /// During the local search from the start (TuneOptions::also_local) its
  /// own best, apart from the main search's.
  bool in_local = false;
  std::vector<double> local_x{};
  double local_best = std::numeric_limits<double>::infinity();

  [[nodiscard]] int replay_rows() const {
    return options->replay ? static_cast<int>(options->replay->objective.size()) : 0;
  }
  /// Whether replayed row k (evaluation k + 1, history row k + 1) is the
  /// point x; if not, replay_error says where they part.
  bool check_replayed(int k, const std::vector<double>& x) {
    const TuneReplay& r = *options->replay;
    const auto& held = r.x[static_cast<std::size_t>(k)];
    for (std::size_t c = 0; c < x.size(); ++c)
      if (held[c] != x[c]) {
        replay_error =
            InputError::at(r.source, r.first_line + k + 1, r.variables[c],
                           "evaluation " + std::to_string(k + 1) + " of this tune is at " +
                               format_number(x[c]) + ", the history's at " +
                               format_number(held[c]) +
                               ": the history is of another tune (give --resume the "
                               "--history of a tune with the same inputs and "
                               "options: --seed, --max-evals, --global-share, "
                               "--global, --local, --also-local, the observer and decision)")
                .what();
        return false;
      }
    return true;
  }

  /// One evaluation at x: the replay's row when it holds this one (and it is
  /// x), else the objective on the tuning runs; recorded in the history, the
  /// best so far, the progress and the checkpoint.  False (nothing
  /// recorded) when the replay's row is another point: see replay_error.
  bool evaluate(const std::vector<double>& x, double& J) {
    if (const int k = result->evaluations; k < replay_rows()) {
      if (!check_replayed(k, x)) return false;
      J = options->replay->objective[static_cast<std::size_t>(k)];
      ++result->replayed;
    } else {
      Eigen::VectorXd margin;
      ObserverConfig c = space->apply(x, margin);
      J = eval->score_robust(c, margin, margin_lo).objective;
    }
    ++result->evaluations;
    result->history.push_back(J);
    result->history_x.push_back(x);
    if (in_local) {
      if (J < local_best) {
        local_best = J;
        local_x = x;
      }
    } else if (J < best) {
      best = J;
      best_x = x;
    }
    if (options->progress) options->progress(result->evaluations, std::min(best, local_best));
    if (options->checkpoint) options->checkpoint(*result);
    return true;
  }

  /// Asks TuneOptions::stop (after an evaluation): true ends the search.
  bool asked_to_stop() {
    if (!result->stopped && options->stop && options->stop()) result->stopped = true;
    return result->stopped;
  }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;  // derivative-free algorithms only
  auto& s = *static_cast<Search*>(data);
  // After a stop: force_stop() is not checked everywhere (GN_CRS2_LM's
  // initial population goes on calling), so the calls left are refused
  // here, neither evaluated nor counted.
  if (s.result->stopped || !s.replay_error.empty()) return std::numeric_limits<double>::infinity();
  double J = 0;
  if (!s.evaluate(std::vector<double>(x, x + n), J)) throw nlopt::forced_stop();
  // NLopt's C++ wrapper turns this into force_stop(); optimize() rethrows it.
  if (s.asked_to_stop()) throw nlopt::forced_stop();
  return J;
}

/// A replay's row 0 and columns against this tune's start (TuneReplay).
void check_replay_start(const TuneReplay& h, const TuneResult& r) {
  if (h.variables != r.coordinates) {
    std::string mine, theirs;
    for (const auto& v : r.coordinates) mine += (mine.empty() ? "" : ",") + v;
    for (const auto& v : h.variables) theirs += (theirs.empty() ? "" : ",") + v;
    throw InputError::at(h.source, h.first_line - 1, "",
                         "the history's decision variables (" + theirs + ") are not this tune's (" +
                             mine +
                             "): it is of another observer kind, decision or robot (give "
                             "--resume the --history of the same tune)");
  }
  // (A reader builds rows of the header's width; a caller may not.)
  bool widths = h.start_x.size() == h.variables.size() && h.x.size() == h.objective.size();
  for (const auto& x : h.x) widths = widths && x.size() == h.variables.size();
  if (!widths)
    throw InputError::at(h.source, 0, "", "a replay's rows must have one x per variable");
  for (std::size_t c = 0; c < r.start_x.size(); ++c)
    if (h.start_x[c] != r.start_x[c])
      throw InputError::at(h.source, h.first_line, h.variables[c],
                           "row 0 (the rule-based start) is at " + format_number(h.start_x[c]) +
                               ", this tune's start at " + format_number(r.start_x[c]) +
                               ": the history is of a tune with other inputs (the model, the "
                               "tuning set, the --calibrate logs or the rule options differ)");
  if (h.start != r.start_score.objective)
    throw InputError::at(
        h.source, h.first_line, "objective",
        "row 0 (the rule-based start) has J " + format_number(h.start) + ", this tune's start " +
            format_number(r.start_score.objective) +
            ": the history is of a tune with other inputs (the model, the tuning set, the "
            "--calibrate logs, --margin or the rule options differ)");
}

int run_phase(Search& s, const std::string& name, std::vector<double> x0, int evals) {
  if (name == "none" || evals <= 0 || s.result->stopped) return 0;
  const nlopt::algorithm a = algorithm_named(name);
  const int before = s.result->evaluations;
  nlopt::opt opt(a, static_cast<unsigned>(s.space->size()));
  const auto lo = s.space->lower(), hi = s.space->upper();
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(objective, &s);
  opt.set_maxeval(evals);
  opt.set_xtol_rel(1e-6);
  std::vector<double> step(lo.size());
  for (std::size_t k = 0; k < lo.size(); ++k) step[k] = 0.1 * (hi[k] - lo[k]);
  if (std::string(name).rfind("LN_", 0) == 0) opt.set_initial_step(step);
  double f = 0;
  try {
    (void)opt.optimize(x0, f);
  } catch (const nlopt::roundoff_limited&) {
    // the best point so far stands
  } catch (const nlopt::forced_stop&) {
  }
  if (!s.replay_error.empty()) throw InputError(s.replay_error);
  return s.result->evaluations - before;
}

}  // namespace

TuneResult tune(const ObserverConfig& start, const Eigen::VectorXd& start_margin,
                const Eigen::VectorXd& noise_acc, const TuningBounds& bounds, Evaluator& tuning,
                const TuneOptions& o) {
  if (!tuning.has_fault_free())
    throw InputError(
        "the tuning set has no fault-free run: thresholds cannot be calibrated (give "
        "fault_free > 0 in the set, or --calibrate LOG.csv)");
  TuneResult r;
  r.start = start;
  r.start_margin = start_margin;
  r.start_score = tuning.score_calibrated(r.start, start_margin);
  r.best = r.start;
  r.best_margin = start_margin;
  r.best_score = r.start_score;
  r.algorithm = "none (rule-based start)";
  // From the calibrated start: the decision's shape (a CUSUM's drift) is
  // what calibration found; every other variable is as `start` had it.
  // (Not built for --max-evals 0, which has no search: a start whose
  // bounds are empty is still written.)
  check_also_local(o.also_local, o.global_algorithm, o.local_algorithm, o.max_evals,
                   "--also-local");
  if (o.max_evals <= 0) return r;
  const DecisionSpace space(r.start, start_margin, noise_acc, bounds);
  r.coordinates = space.coordinate_names();
  r.start_x = space.start();
  if (o.replay) check_replay_start(*o.replay, r);

  Search s{&space, &tuning, &o, &r, space.start(), r.start_score.objective, bounds.margin_lo, {}};
  if (s.asked_to_stop()) return r;  // e.g. a signal during the simulation: the start
  // The start again with robust thresholds: the first point of the search.
  {
    double J = 0;
    if (!s.evaluate(space.start(), J)) throw InputError(s.replay_error);
    (void)s.asked_to_stop();  // the phases below then make no evaluation
  }
  nlopt::srand(o.seed);
  const int global_evals =
      o.local_algorithm == "none"
          ? o.max_evals
          : (o.global_algorithm == "none"
                 ? 0
                 : static_cast<int>(std::lround(o.global_share * o.max_evals)));
  const int g = run_phase(s, o.global_algorithm, space.start(),
                          std::min(global_evals, o.max_evals - r.evaluations));
  const int l = run_phase(s, o.local_algorithm, s.best_x, o.max_evals - r.evaluations);
  r.algorithm = o.global_algorithm + " (" + std::to_string(g) + ") + " + o.local_algorithm + " (" +
                std::to_string(l) + ")";
  // When a search's best beats the start: that point's config with robust
  // thresholds, its score, its margin over the fault-free peak (as `export`
  // defines the margin), and the flag that it is not the start.
  auto settle = [&](double best, const std::vector<double>& x, ObserverConfig& c, SetScore& score,
                    Eigen::VectorXd& margin, bool& is_start) {
    if (!(best < r.start_score.objective)) return;
    Eigen::VectorXd extra;
    c = space.apply(x, extra);
    score = tuning.score_robust(c, extra, bounds.margin_lo);
    ObserverConfig probe = c;
    (void)tuning.score_calibrated(probe, Eigen::VectorXd::Ones(c.robot.joints));
    margin = c.threshold.cwiseQuotient(probe.threshold);
    is_start = false;
  };
  settle(s.best, s.best_x, r.best, r.best_score, r.best_margin, r.best_is_start);
  if (o.also_local) {
    // The search of global_algorithm "none": its best starts as the main
    // search's did, with the start's robust evaluation (history row 1),
    // and its phase asks for the evaluations that search's phase asked for.
    r.has_local = true;
    r.local = r.start;
    r.local_margin = start_margin;
    r.local_score = r.start_score;
    s.in_local = true;
    s.local_x = space.start();
    s.local_best = std::min(r.start_score.objective, r.history.front());
    r.local_evaluations = run_phase(s, o.local_algorithm, space.start(), o.max_evals - 1);
    r.algorithm +=
        "; " + o.local_algorithm + " from the start (" + std::to_string(r.local_evaluations) + ")";
    settle(s.local_best, s.local_x, r.local, r.local_score, r.local_margin, r.local_is_start);
  }
  return r;
}

void check_also_local(bool also_local, const std::string& global, const std::string& local,
                      int max_evals, const std::string& where) {
  if (also_local && (global == "none" || local == "none" || max_evals <= 0))
    throw InputError(where +
                     " runs the local algorithm alone beside the global-then-local search, so it "
                     "needs a global and a local algorithm and more than 0 evaluations (with "
                     "--global none the search is already the local one alone)");
}

void check_algorithm(const std::string& name, const std::string& where) {
  if (name == "none") return;
  try {
    (void)algorithm_named(name);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
}

Eigen::VectorXd noise_acceleration(const ModelFile& model) {
  return worst_inverse_inertia(model.identified_robot())
      .cwiseProduct(3.0 * model.noise_variance.cwiseSqrt());
}

}  // namespace hosmo
