/// @file
/// `hosmo campaign`: a grid of tunings (hosmo-campaign/1), spread over MPI
/// ranks, each finished item written atomically to the output folder so that
/// a killed campaign resumes where it stopped (docs/campaigns.md).
#include <dirent.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/number.hpp"
#include "hosmo/io/campaign.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/json.hpp"
#include "hosmo/io/log.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/tune_history.hpp"
#include "hosmo/io/tuning_set.hpp"
#include "hosmo/tune/run_set.hpp"
#include "hosmo/tune/session.hpp"
#include "hosmo/tune/tuner.hpp"
#include "parallel.hpp"

namespace hosmo::cli {

namespace {

/// The columns of the comparison table, in order: a Row's indices.
enum Column : std::size_t {
  kItem,
  kModel,
  kObserver,
  kDecision,
  kTuningSet,
  kSeed,
  kStatus,
  kChosen,
  kEvaluations,
  kHoldoutObjective,  // the hold-out metrics of the chosen config: kHoldoutObjective..kMeanNrmse
  kViolations,
  kFalseAlarms,
  kMissed,
  kNotIsolated,
  kDiverged,
  kMeanDelay,
  kMaxDelay,
  kMeanNrmse,
  kStartObjective,
  kError,
  kOverLimits,  // the item's simulated runs that leave the robot's joint ranges or speeds: last,
                // so that the columns of the tables before it keep their places
  kColumnCount
};

/// The columns' names (campaign.csv's header and the JSON keys).
const std::array<const char*, kColumnCount> kColumns = {"item",
                                                        "model",
                                                        "observer",
                                                        "decision",
                                                        "tuning_set",
                                                        "seed",
                                                        "status",
                                                        "chosen",
                                                        "evaluations",
                                                        "holdout_objective",
                                                        "violations",
                                                        "false_alarms",
                                                        "missed",
                                                        "not_isolated",
                                                        "diverged",
                                                        "mean_delay_ms",
                                                        "max_delay_ms",
                                                        "mean_nrmse",
                                                        "start_objective",
                                                        "error",
                                                        "runs_over_limits"};

/// One item's row: the values of kColumns as text ("" for none).
using Row = std::vector<std::string>;

/// A numeric field of a checked row (damage() has passed it).
double value(const std::string& field) {
  double v = 0;
  (void)parse_number(field, v);
  return v;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  std::string s;
  append_number(s, v);
  return s;
}

/// A row's fields as they are stored in an item's row.tsv: tabs and
/// newlines of an error message become spaces.
std::string clean(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return s;
}

std::string row_tsv(const Row& r) {
  std::string s;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (i) s += '\t';
    s += clean(r[i]);
  }
  return s + "\n";
}

Row parse_row(const std::string& line) {
  Row r;
  std::string f;
  std::istringstream in(line);
  while (std::getline(in, f, '\t')) r.push_back(f);
  while (r.size() < kColumns.size()) r.emplace_back();
  return r;
}

bool is_file(const std::string& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

/// The item's identity: what it computes from (the grid entry, the shared
/// options, every input's SHA-256, the tool version).  A finished item whose
/// key differs (an input changed) is computed again.
/// `digest(path)` is the file's SHA-256 (each file hashed once per campaign).
std::string item_key(const Campaign& c, const CampaignItem& it, const TuningSet& set,
                     const std::function<const std::string&(const std::string&)>& digest) {
  std::string k = "hosmo-campaign-item/1\ntool " HOSMO_VERSION "\n";
  k += "model " + digest(it.model) + "\nobserver " + it.observer + "\ndecision " + it.decision +
       "\nset " + digest(it.tuning_set) + "\nseed " + std::to_string(it.seed);
  for (const std::string& f : {set.tuning.scenario_file, set.tuning.calibration_file,
                               set.holdout.scenario_file, set.holdout.calibration_file})
    k += "\nscenario " + digest(f);
  for (const auto& f : c.calibrate) k += "\ncalibrate " + digest(f);
  const CampaignTuneOptions& o = c.tune;
  k += "\nmax_evals " + std::to_string(o.max_evals) + "\nmargin " + num(o.margin) + "\nglobal " +
       o.global_algorithm + "\nlocal " + o.local_algorithm + "\nglobal_share " +
       num(o.global_share) + "\ndiscretization " + o.discretization + "\nfault_fraction " +
       num(o.fault_fraction) + "\n";
  // Written only when not the default, so the keys of earlier campaigns hold.
  if (o.filter_stages != 1) k += "filter_stages " + std::to_string(o.filter_stages) + "\n";
  if (o.also_local) k += "also_local 1\n";
  return sha256_text(k);
}

struct ItemResult {
  Row row;
  std::string json;  ///< item.json
  bool ok = false;
  int replayed = 0;             ///< evaluations given back from the item's history (a resumed item)
  std::size_t over_limits = 0;  ///< its simulated runs that leave the joint limits
};

Row base_row(const CampaignItem& it) {
  Row r(kColumns.size());
  r[kItem] = it.id;
  r[kModel] = it.model;
  r[kObserver] = it.observer;
  r[kDecision] = it.decision;
  r[kTuningSet] = it.tuning_set;
  r[kSeed] = std::to_string(it.seed);
  return r;
}

std::string item_json(const CampaignItem& it, const std::string& key, const Row& row,
                      const std::string& error) {
  Json j;
  j.begin_object()
      .string("format", "hosmo-campaign-item/1")
      .string("key", key)
      .string("item", it.id)
      .integer("index", it.index)
      .string("tool_version", HOSMO_VERSION)
      .string("model", it.model)
      .string("observer", it.observer)
      .string("decision", it.decision)
      .string("tuning_set", it.tuning_set)
      .integer("seed", static_cast<long>(it.seed))
      .string("status", error.empty() ? "ok" : "failed");
  if (!error.empty()) {
    j.string("error", error);
  } else {
    j.string("observer_config", "observer.yaml").string("chosen", row[kChosen]);
    j.begin_object("holdout");
    for (std::size_t c = kHoldoutObjective; c <= kMeanNrmse; ++c)
      j.raw(kColumns[c], row[c].empty() ? "null" : row[c]);
    j.end_object();
    j.raw("start_holdout_objective", row[kStartObjective].empty() ? "null" : row[kStartObjective]);
    j.integer("evaluations", std::stol(row[kEvaluations]));
    j.raw("runs_over_limits", row[kOverLimits].empty() ? "null" : row[kOverLimits]);
  }
  j.end_object();
  return j.text() + "\n";
}

/// Tunes one item on `comm` (its ranks share the tuning's runs); the leader
/// (rank 0 of comm) writes the observer config.  Every rank returns the row.
ItemResult run_item(const Campaign& c, const CampaignItem& it, const ModelFile& model,
                    const TuningSet& set, const std::string& dir, const std::string& key,
                    Communicator& comm, ThreadPool& pool, double checkpoint) {
  ItemResult res;
  res.row = base_row(it);
  const RobotDescription robot = model.identified_robot();
  RuleOptions rule;
  rule.model = it.model;
  rule.observer = it.observer;
  rule.decision = it.decision;
  rule.discretization = c.tune.discretization;
  rule.fault_fraction = c.tune.fault_fraction;
  rule.filter_stages = c.tune.filter_stages;
  ObserverConfig start = rule_start(model, rule);
  TuningSessionOptions so;
  const std::vector<FileDigest> calibration = read_calibration_logs(c.calibrate, robot, so);
  so.comm = &comm;
  so.start_margin = Eigen::VectorXd::Constant(robot.joints, c.tune.margin);
  so.tune.max_evals = c.tune.max_evals;
  so.tune.seed = it.seed;
  so.tune.global_algorithm = c.tune.global_algorithm;
  so.tune.local_algorithm = c.tune.local_algorithm;
  so.tune.global_share = c.tune.global_share;
  so.tune.also_local = c.tune.also_local;
  // The item's history (items/ITEM/history.csv): rewritten by the leader
  // every `checkpoint` seconds of the search, and given back to the search
  // of a rerun (a campaign killed during this item) when it is this item's:
  // its "campaign item KEY" line holds the key.  The leader reads it and
  // every rank of the group parses the same bytes.
  const std::string history = dir + "/history.csv";
  const std::string mark = "campaign item " + key;
  std::string held;
  if (comm.rank() == 0 && is_file(history)) {
    try {
      held = read_text(history);
    } catch (const std::exception&) {
      held.clear();  // unreadable: tuned from the start
    }
  }
  comm.broadcast(held);
  if (!held.empty()) {
    try {
      const CsvTable t = parse_csv(held, history);
      bool ours = false;
      for (const auto& line : t.comments) ours = ours || line.rfind(mark, 0) == 0;
      if (ours) so.replays.push_back(tune_history_from(t));
    } catch (const InputError&) {
      // a cut or foreign file: tuned from the start
    }
  }
  CheckpointClock clock(checkpoint);
  if (comm.rank() == 0 && checkpoint > 0)
    so.checkpoint = [&](std::size_t, const TuneResult& r) {
      if (!clock.due()) return;
      try {
        write_output(history,
                     history_csv(history_of(r), mark + ": checkpoint after " +
                                                    std::to_string(r.evaluations) + " of " +
                                                    std::to_string(c.tune.max_evals) +
                                                    " evaluations (the item was still running)"));
      } catch (const std::exception&) {
        // the item's end writes it again, or reports the failure
      }
    };
  const bool resumed = !so.replays.empty();
  TuningSessionSummary s;
  try {
    s = run_tuning_session(model, set, start, so, pool);
  } catch (const InputError&) {
    // A history of the same key that parts from this search (another
    // hosmo build): tuned again from the start.
    if (!resumed) throw;
    so.replays.clear();
    s = run_tuning_session(model, set, start, std::move(so), pool);
  }
  const SetScore& h = s.chosen_holdout();
  const std::string chosen = s.chosen_name();
  Row& r = res.row;
  r[kStatus] = "ok";
  r[kChosen] = chosen;
  r[kEvaluations] = std::to_string(s.result.evaluations);
  r[kHoldoutObjective] = num(h.objective);
  r[kViolations] = std::to_string(h.violations);
  r[kFalseAlarms] = std::to_string(h.false_alarms);
  r[kMissed] = std::to_string(h.missed);
  r[kNotIsolated] = std::to_string(h.not_isolated);
  r[kDiverged] = std::to_string(h.diverged);
  r[kMeanDelay] = num(1000.0 * h.mean_delay);
  r[kMaxDelay] = num(1000.0 * h.max_delay);
  r[kMeanNrmse] = num(h.mean_nrmse);
  r[kStartObjective] = num(s.start_holdout.objective);
  r[kOverLimits] = std::to_string(s.runs_over_limits);
  if (comm.rank() == 0) {
    TunedInputs in;
    in.model = it.model;
    in.scenarios = it.tuning_set;
    in.set = &set;
    in.calibration = calibration;
    in.margin = c.tune.margin;
    in.seed = it.seed;
    in.max_evals = c.tune.max_evals;
    std::vector<std::string> inputs = c.calibrate;
    inputs.push_back(it.model);
    inputs.push_back(it.tuning_set);
    save_observer(dir + "/observer.yaml", s.chosen(), tuned_provenance(s, in), inputs);
    write_output(history, history_csv(history_of(s.result), mark));
  }
  res.json = item_json(it, key, r, "");
  res.ok = true;
  res.replayed = s.result.replayed;
  res.over_limits = s.runs_over_limits;
  return res;
}

/// The finished items in DIR: item.json present with this key.
/// Why the files of item `id`, written as finished, cannot be tabled (""
/// when they can): a row.tsv cut short or changed by hand (a copy of DIR
/// that stopped halfway, an editor), or the config of an item that is ok.
std::string damage(const std::string& dir, const std::string& id, Row& r) {
  const std::string f = dir + "/row.tsv";
  if (!is_file(f)) return "its row.tsv is missing or not a file";
  std::string line = read_text(f);
  if (line.empty() || line.back() != '\n') return "its row.tsv is cut short (no line end)";
  line.pop_back();
  if (line.find('\n') != std::string::npos) return "its row.tsv has more than one line";
  const auto fields = static_cast<std::size_t>(std::count(line.begin(), line.end(), '\t')) + 1;
  if (fields != kColumnCount && fields != kColumnCount - 1)
    return "its row.tsv has " + std::to_string(fields) + " fields, not " +
           std::to_string(kColumnCount);
  // A row of the layout before runs_over_limits (one field fewer) is kept,
  // with the count unknown (parse_row leaves it empty), instead of tuning
  // the item again.
  r = parse_row(line);
  if (r[kItem] != id) return "its row.tsv is of item '" + r[kItem] + "'";
  // The numbers go into the tables and campaign.json as they stand.
  for (std::size_t c = kEvaluations; c <= kStartObjective; ++c) {
    double v = 0;
    if (const NumberError e = parse_number(r[c], v);
        e != NumberError::none && e != NumberError::empty)
      return "its row.tsv's " + std::string(kColumns[c]) + ": " + number_rule(e, r[c]);
  }
  if (r[kStatus] != "ok" && r[kStatus] != "failed")
    return "its row.tsv has status '" + r[kStatus] + "', not ok or failed";
  // A count (empty for a failed item): 1e30 or 2.5 went into the tables as
  // they stood.
  const auto is_count = [](const std::string& f) {
    return f.size() <= 18 &&
           std::all_of(f.begin(), f.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  };
  if ((r[kStatus] == "ok" && r[kEvaluations].empty()) || !is_count(r[kEvaluations]))
    return "its row.tsv's evaluations: '" + r[kEvaluations] + "' is not a count of evaluations";
  if (!is_count(r[kOverLimits]))
    return "its row.tsv's runs_over_limits: '" + r[kOverLimits] + "' is not a count of runs";
  if (r[kStatus] == "ok" && !is_file(dir + "/observer.yaml"))
    return "its observer.yaml is missing or not a file";
  return "";
}

/// Has item `id` (in `dir`) been finished for `key`, with files that can be
/// tabled?  `why`, when given, gets the damage of an item whose item.json
/// says it is finished but whose files cannot be used; `row`, when given,
/// the row read (row.tsv is read once).
bool finished(const std::string& dir, const std::string& id, const std::string& key,
              std::string* why = nullptr, Row* row = nullptr) {
  const std::string f = dir + "/item.json";
  if (!is_file(f)) return false;
  if (read_text(f).find("\"key\": \"" + key + "\"") == std::string::npos) return false;
  Row r;
  const std::string d = damage(dir, id, r);
  if (why) *why = d;
  if (row) *row = std::move(r);
  return d.empty();
}

struct Tally {
  /// Per item: 0 not yet seen finished, 1 finished, 2 finished and failed.
  /// A finished item stays so while the campaign runs, so each call reads
  /// the files of the items not yet seen finished only (the calls were
  /// O(items) file reads each, O(items²) over a campaign).
  std::vector<signed char> seen;
  [[nodiscard]] int done() const {
    return static_cast<int>(seen.size()) -
           static_cast<int>(std::count(seen.begin(), seen.end(), 0));
  }
  [[nodiscard]] int failed() const {
    return static_cast<int>(std::count(seen.begin(), seen.end(), 2));
  }
};

/// Items finished on disk (any rank's), for the progress line.
void tally(const std::string& items_dir, const std::vector<CampaignItem>& items,
           const std::vector<std::string>& keys, Tally& t) {
  t.seen.resize(items.size(), 0);
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (t.seen[i] != 0) continue;
    const std::string d = items_dir + "/" + items[i].id;
    Row r;
    if (!finished(d, items[i].id, keys[i], nullptr, &r)) continue;
    t.seen[i] = r[kStatus] == "failed" ? 2 : 1;
  }
}

std::string markdown(const Campaign& c, const std::vector<Row>& rows) {
  std::string md =
      "# Campaign " + c.name +
      "\n\nEach item's chosen config on its tuning set's hold-out runs (`hosmo "
      "campaign`, docs/campaigns.md). Delays in ms. Over limits: the item's simulated runs "
      "that leave the robot's joint ranges or speeds (`hosmo tune --json` on its "
      "inputs lists them).\n\n";
  md +=
      "| item | observer | decision | set | seed | status | chosen | hold-out J | violations | "
      "false alarms | missed | mean delay | max delay | NRMSE | over limits |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto fixed = [](const std::string& v, const char* fmt, double scale = 1.0) {
    if (v.empty()) return std::string("—");
    char b[64];
    std::snprintf(b, sizeof b, fmt, scale * value(v));
    return std::string(b);
  };
  for (const Row& r : rows) {
    const std::string status = r[kStatus] == "failed" ? "failed: " + r[kError] : r[kStatus];
    md += "| " + r[kItem] + " | " + r[kObserver] + " | " + r[kDecision] + " | " +
          std::filesystem::path(r[kTuningSet]).stem().string() + " | " + r[kSeed] + " | " + status +
          " | " + (r[kChosen].empty() ? "—" : r[kChosen]) + " | " +
          fixed(r[kHoldoutObjective], "%.4g") + " | " +
          (r[kViolations].empty() ? "—" : r[kViolations]) + " | " +
          (r[kFalseAlarms].empty() ? "—" : r[kFalseAlarms]) + " | " +
          (r[kMissed].empty() ? "—" : r[kMissed]) + " | " + fixed(r[kMeanDelay], "%.1f") + " | " +
          fixed(r[kMaxDelay], "%.1f") + " | " + fixed(r[kMeanNrmse], "%.1f %%", 100.0) + " | " +
          (r[kOverLimits].empty() ? "—" : r[kOverLimits]) + " |\n";
  }
  int best = -1;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i][kStatus] == "ok" && !rows[i][kHoldoutObjective].empty() &&
        (best < 0 || value(rows[i][kHoldoutObjective]) <
                         value(rows[static_cast<std::size_t>(best)][kHoldoutObjective])))
      best = static_cast<int>(i);
  if (best >= 0)
    md += "\nLowest hold-out objective: " + rows[static_cast<std::size_t>(best)][kItem] + ".\n";
  return md;
}

/// RFC 4180: a field with a comma, a quote or a line break is quoted (the
/// rows are clean() already, so the last never happens today).
std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string csv(const std::vector<Row>& rows) {
  std::string out = "# format: hosmo-campaign-table/1\n";
  for (std::size_t i = 0; i < kColumns.size(); ++i) {
    if (i) out += ',';
    out += kColumns[i];
  }
  out += "\n";
  for (const Row& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i) out += ',';
      out += csv_quote(r[i]);
    }
    out += "\n";
  }
  return out;
}

std::string json_table(const Campaign& c, const std::vector<Row>& rows) {
  Json j;
  j.begin_object()
      .string("format", "hosmo-campaign-table/1")
      .string("campaign", c.name)
      .integer("items", static_cast<long>(rows.size()))
      .begin_array("rows");
  for (const Row& r : rows) {
    j.begin_object();
    for (std::size_t i = 0; i < kColumns.size(); ++i) {
      const bool text = i <= kTuningSet || i == kStatus || i == kChosen || i == kError;
      if (text)
        j.string(kColumns[i], r[i]);
      else
        j.raw(kColumns[i], r[i].empty() ? "null" : r[i]);
    }
    j.end_object();
  }
  j.end_array().end_object();
  return j.text() + "\n";
}

}  // namespace

void add_campaign(CLI::App& app, Action& action) {
  struct Options {
    std::string campaign, out;
    std::vector<std::string> models;
    int threads = 0;
    double checkpoint = 30;
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "campaign",
      "Tunes every combination of a campaign file (hosmo-campaign/1: models x observer kinds x "
      "decision kinds x tuning sets x seeds), each item as 'hosmo tune' would, and writes a "
      "comparison table. Under mpirun the items (or, when there are fewer items than ranks, the "
      "runs of each item) are spread over the ranks, with the same results as one process. "
      "Every finished item is written to DIR at once: a campaign stopped at any point resumes "
      "from DIR without redoing finished items (docs/campaigns.md).\n"
      "Example: hosmo campaign configs/campaigns/comau_example.yaml --out out/campaign\n"
      "         mpirun -np 4 hosmo campaign configs/campaigns/comau_example.yaml --out "
      "out/campaign");
  sub->add_option("CAMPAIGN", o->campaign, "campaign file (hosmo-campaign/1)")
      ->required()
      ->check(existing_input());
  sub->add_option("--out,-o", o->out,
                  "output folder: items/ITEM/{observer.yaml,history.csv,row.tsv,item.json} and "
                  "campaign.{md,csv,json}")
      ->required();
  sub->add_option("--model", o->models,
                  "model files to use instead of the campaign's 'models' (repeatable)")
      ->check(existing_input());
  sub->add_option("--threads,-j", o->threads,
                  "worker threads per rank (0: every core); the results do not depend on it")
      ->capture_default_str()
      ->transform(whole_number_in(0, 256));
  sub->add_option("--checkpoint", o->checkpoint,
                  "rewrite a running item's items/ITEM/history.csv every this many seconds of "
                  "its search: a campaign killed during an item resumes that item from it "
                  "(0: written when the item ends only)")
      ->capture_default_str()
      ->check(number_in(0.0, 1e6));
  sub->add_flag("--json", o->json, "the comparison table as JSON on stdout");
  sub->add_flag("--quiet,-q", o->quiet, "no progress or summary on stderr");
  sub->callback([&action, o] {
    action = [o]() -> int {
      const auto t0 = std::chrono::steady_clock::now();
      auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      };
      Communicator& comm = world();
      const bool root = comm.rank() == 0;
      // --model replaces the file's models, which then need not exist (the
      // bundled example names ../../out/identification/comau_model.yaml).
      Campaign c = load_campaign(o->campaign, o->models);
      check_algorithm(c.tune.global_algorithm, o->campaign + ": field 'tune.global'");
      check_algorithm(c.tune.local_algorithm, o->campaign + ": field 'tune.local'");
      check_also_local(c.tune.also_local, c.tune.global_algorithm, c.tune.local_algorithm,
                       c.tune.max_evals, o->campaign + ": field 'tune.also_local':");
      // Every input is loaded and checked before anything is written.
      OutputPlan plan;
      plan.input(o->campaign);
      std::vector<ModelFile> models;
      for (const auto& m : c.models) {
        plan.input(m);
        models.push_back(load_model(m));
      }
      std::vector<TuningSet> sets;
      for (const auto& f : c.tuning_sets) {
        plan.input(f);
        sets.push_back(load_tuning_set(f));
        for (const std::string& g :
             {sets.back().tuning.scenario_file, sets.back().tuning.calibration_file,
              sets.back().holdout.scenario_file, sets.back().holdout.calibration_file})
          plan.input(g);
      }
      for (const auto& f : c.calibrate) {
        plan.input(f);
        check_input_file(f, false);
      }
      const std::string items_dir = o->out + "/items";
      plan.output_dir(o->out, "--out");
      plan.check();
      const std::vector<CampaignItem> items = c.items();
      // Each item's model and tuning set, loaded once above.
      auto index_of = [](const std::vector<std::string>& v, const std::string& x) {
        return static_cast<std::size_t>(std::find(v.begin(), v.end(), x) - v.begin());
      };
      std::map<std::string, std::string> digests;
      auto digest = [&](const std::string& f) -> const std::string& {
        auto at = digests.find(f);
        if (at == digests.end()) at = digests.emplace(f, sha256_file(f)).first;
        return at->second;
      };
      std::vector<std::string> keys;
      for (const auto& it : items)
        keys.push_back(item_key(c, it, sets[index_of(c.tuning_sets, it.tuning_set)], digest));
      // Rank 0 decides what is left to do and tells the others.
      // A failure here is sent instead, so that no rank waits for a list
      // that never comes.
      std::string pending_text;
      if (root) {
        try {
          std::filesystem::create_directories(items_dir);
          for (std::size_t i = 0; i < items.size(); ++i) {
            std::string why;
            if (finished(items_dir + "/" + items[i].id, items[i].id, keys[i], &why)) continue;
            if (!why.empty())
              std::fprintf(stderr, "campaign: warning: item %s: %s; it is tuned again\n",
                           items[i].id.c_str(), why.c_str());
            pending_text += std::to_string(i) + "\n";
          }
        } catch (const std::exception& e) {
          pending_text = std::string("error: ") + o->out + ": " + e.what();
        }
      }
      comm.broadcast(pending_text);
      if (pending_text.rfind("error: ", 0) == 0) throw InputError(pending_text.substr(7));
      std::vector<std::size_t> pending;
      {
        std::istringstream in(pending_text);
        std::string line;
        while (std::getline(in, line)) pending.push_back(std::stoul(line));
      }
      const int already = static_cast<int>(items.size() - pending.size());
      const bool talk = !o->quiet;
      if (talk && root)
        std::fprintf(
            stderr, "campaign: %s: %zu items, %d already in %s, %zu to tune on %d rank(s)\n",
            c.name.c_str(), items.size(), already, o->out.c_str(), pending.size(), comm.size());
      // Groups of ranks: one per rank when the items outnumber the ranks
      // (whole tunings per rank), else one per item (its ranks share the
      // tuning's runs).  Items go round-robin over the groups.
      const int groups = std::max(1, std::min(comm.size(), static_cast<int>(pending.size())));
      const int color = comm.rank() % groups;
      std::unique_ptr<Communicator> group = comm.split(color);
      const bool leader = group->rank() == 0;
      ThreadPool pool(o->threads);
      int computed = 0, failed_now = 0, mine_total = 0;
      for (std::size_t k = 0; k < pending.size(); ++k)
        if (static_cast<int>(k % static_cast<std::size_t>(groups)) == color) ++mine_total;
      int mine_done = 0;
      Tally progress;  // the progress line's count of finished items, kept between items
      std::string write_error;
      for (std::size_t k = 0; k < pending.size(); ++k) {
        if (static_cast<int>(k % static_cast<std::size_t>(groups)) != color) continue;
        const CampaignItem& it = items[pending[k]];
        const std::string& key = keys[pending[k]];
        const std::string dir = items_dir + "/" + it.id;
        const double item_t0 = elapsed();
        ItemResult r;
        std::string dir_error;  // the leader's alone: shared by check() below
        if (leader) {
          try {
            std::filesystem::create_directories(dir);
          } catch (const std::exception& e) {
            dir_error = e.what();
          }
        }
        try {
          group->check(dir_error);
          r = run_item(c, it, models[index_of(c.models, it.model)],
                       sets[index_of(c.tuning_sets, it.tuning_set)], dir, key, *group, pool,
                       o->checkpoint);
        } catch (const std::exception& e) {
          // Recorded, and the campaign goes on.  Every rank of the group
          // meets the same error (Communicator::check).
          r.row = base_row(it);
          r.row[kStatus] = "failed";
          r.row[kError] = clean(e.what());
          r.json = item_json(it, key, r.row, clean(e.what()));
          r.ok = false;
        }
        ++mine_done;
        if (leader) {
          // row.tsv first, item.json last: item.json marks the item finished.
          // A write that fails (a full disk) stops the campaign on every
          // rank at the end, not this rank alone in the middle.
          try {
            write_output(dir + "/row.tsv", row_tsv(r.row));
            write_output(dir + "/item.json", r.json);
          } catch (const std::exception& e) {
            if (write_error.empty()) write_error = e.what();
            continue;
          }
          ++computed;
          if (!r.ok) ++failed_now;
          if (talk) {
            tally(items_dir, items, keys, progress);
            const double per_item = (elapsed()) / mine_done;
            const int left = mine_total - mine_done;
            const int running = std::min(groups, static_cast<int>(items.size()) - progress.done());
            const std::string given = r.replayed > 0
                                          ? " (" + std::to_string(r.replayed) +
                                                " evaluations given back from its history.csv)"
                                          : std::string();
            // As tune warns (docs/tuning.md, "Joint limits"); `hosmo tune`
            // on the item's inputs lists the runs.
            const std::string limits =
                r.over_limits > 0 ? " (warning: " + std::to_string(r.over_limits) +
                                        " of its simulated runs leave the robot's joint ranges "
                                        "or speeds)"
                                  : std::string();
            std::fprintf(stderr,
                         "campaign: %s %s in %.1f s%s%s%s%s; %d/%zu done, %d failed, %d running, "
                         "ETA %.0f s\n",
                         it.id.c_str(), r.ok ? "tuned" : "FAILED", elapsed() - item_t0,
                         given.c_str(), limits.c_str(), r.ok ? "" : ": ",
                         r.ok ? "" : r.row[kError].c_str(), progress.done(), items.size(),
                         progress.failed(), std::max(0, running), per_item * left);
          }
        }
      }
      comm.check(write_error);
      // Every rank's counts, then rank 0 writes the tables from DIR.
      const std::vector<std::string> counts =
          comm.all_gather(leader ? std::to_string(computed) + " " + std::to_string(failed_now)
                                 : std::string("0 0"));
      if (!root) return 0;
      int computed_all = 0, failed_all = 0;
      for (const auto& s : counts) {
        std::istringstream in(s);
        int a = 0, b = 0;
        in >> a >> b;
        computed_all += a;
        failed_all += b;
      }
      std::vector<Row> rows;
      int failed_total = 0;
      for (std::size_t i = 0; i < items.size(); ++i) {
        const std::string d = items_dir + "/" + items[i].id;
        Row r;
        if (!finished(d, items[i].id, keys[i], nullptr, &r))
          throw std::runtime_error("campaign: item " + items[i].id + " has no result in " + d);
        if (r[kStatus] == "failed") ++failed_total;
        rows.push_back(std::move(r));
      }
      const std::string table_json = json_table(c, rows);
      write_output(o->out + "/campaign.md", markdown(c, rows));
      write_output(o->out + "/campaign.csv", csv(rows));
      write_output(o->out + "/campaign.json", table_json);
      if (o->json) std::printf("%s", table_json.c_str());
      if (talk)
        std::fprintf(stderr,
                     "campaign: %zu items: %d computed now, %d already in %s, %d failed (%d now); "
                     "%.1f s; tables %s/campaign.{md,csv,json}\n",
                     items.size(), computed_all, already, o->out.c_str(), failed_total, failed_all,
                     elapsed(), o->out.c_str());
      return failed_total > 0 ? 1 : 0;
    };
  });
}

}  // namespace hosmo::cli
