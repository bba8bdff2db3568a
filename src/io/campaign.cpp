/// @file
/// `hosmo-campaign/1` reader.
#include "hosmo/io/campaign.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "hosmo/core/number.hpp"
#include "hosmo/core/residual.hpp"
#include "yaml_reader.hpp"

namespace hosmo {

namespace {

/// A non-empty list of distinct strings.
std::vector<std::string> distinct(detail::YamlMap& m, const std::string& key) {
  std::vector<std::string> v = m.strings(key);
  if (v.empty()) throw m.error(key, "must name at least one entry");
  std::set<std::string> seen;
  for (const auto& s : v) {
    if (s.empty()) throw m.error(key, "an empty entry");
    if (!seen.insert(s).second) throw m.error(key, "'" + s + "' is given twice");
  }
  return v;
}

void check_names(detail::YamlMap& m, const std::string& key, const std::vector<std::string>& v,
                 const std::vector<std::string>& allowed) {
  for (const auto& s : v)
    if (std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
      std::string all;
      for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
      throw m.error(key, "unknown '" + s + "' (one of " + all + ")");
    }
}

/// The stem of a path, with characters outside [A-Za-z0-9_.] as '_'.
std::string slug(const std::string& path) {
  std::string s = std::filesystem::path(path).stem().string();
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.')) c = '_';
  return s.empty() ? "x" : s;
}

}  // namespace

std::vector<CampaignItem> Campaign::items() const {
  std::vector<CampaignItem> out;
  for (const auto& model : models)
    for (const auto& observer : observers)
      for (const auto& decision : decisions)
        for (const auto& set : tuning_sets)
          for (const std::uint64_t seed : seeds) {
            CampaignItem it;
            it.index = static_cast<int>(out.size());
            it.model = model;
            it.observer = observer;
            it.decision = decision;
            it.tuning_set = set;
            it.seed = seed;
            char num[16];
            std::snprintf(num, sizeof num, "%03d", it.index);
            it.id = std::string(num) + "-" + slug(model) + "-" + observer + "-" + decision + "-" +
                    slug(set) + "-s" + std::to_string(seed);
            out.push_back(std::move(it));
          }
  return out;
}

Campaign load_campaign(const std::string& path, const std::vector<std::string>& models_instead) {
  detail::YamlMap top = detail::load_yaml_file(path);
  Campaign c;
  c.source = path;
  const std::string format = top.string("format");
  if (format != "hosmo-campaign/1")
    throw top.error("format", "expected 'hosmo-campaign/1', got '" + format + "'");
  c.name = top.string("name", std::filesystem::path(path).stem().string());
  // Each named file is checked here: a missing one is named with the
  // campaign's line and key.
  auto paths = [&](const std::string& key) {
    std::vector<std::string> v = distinct(top, key);
    for (auto& p : v) p = detail::referenced_file(top, key, p);
    return v;
  };
  if (models_instead.empty()) {
    c.models = paths("models");
  } else {
    (void)distinct(top, "models");  // the key is still required and checked
    c.models = models_instead;
  }
  c.observers = distinct(top, "observers");
  check_names(top, "observers", c.observers, {"super_twisting", "sub_optimal", "momentum"});
  c.decisions =
      top.has("decisions") ? distinct(top, "decisions") : std::vector<std::string>{"threshold"};
  check_names(top, "decisions", c.decisions, {"threshold", "adaptive", "motion", "cusum"});
  c.tuning_sets = paths("tuning_sets");
  {
    const char* rule = "seeds are whole numbers in [0, 2^32)";
    const std::vector<long> seeds =
        top.has("seeds") ? top.integers("seeds", rule) : std::vector<long>{1};
    if (seeds.empty()) throw top.error("seeds", "must give at least one seed");
    for (long s : seeds) {
      if (s < 0 || s > 4294967295L)
        throw top.error("seeds", std::string(rule) + ": " + std::to_string(s) + " is not");
      if (std::find(c.seeds.begin(), c.seeds.end(), static_cast<std::uint64_t>(s)) != c.seeds.end())
        throw top.error("seeds", std::to_string(s) + " is given twice");
      c.seeds.push_back(static_cast<std::uint64_t>(s));
    }
  }
  if (top.has("calibrate"))
    for (const auto& f : distinct(top, "calibrate"))
      c.calibrate.push_back(detail::referenced_file(top, "calibrate", f));
  if (top.has("tune")) {
    detail::YamlMap t = top.map("tune");
    CampaignTuneOptions& o = c.tune;
    const long evals = t.integer("max_evals", o.max_evals);
    if (evals < 0 || evals > 1000000) throw t.error("max_evals", "must be in [0, 1000000]");
    o.max_evals = static_cast<int>(evals);
    o.margin = t.number("margin", o.margin);
    if (!(o.margin >= 1.0 && o.margin <= 100.0)) throw t.error("margin", "must be in [1, 100]");
    o.global_algorithm = t.string("global", o.global_algorithm);
    o.local_algorithm = t.string("local", o.local_algorithm);
    o.global_share = t.number("global_share", o.global_share);
    if (!(o.global_share >= 0.0 && o.global_share <= 1.0))
      throw t.error("global_share", "must be in [0, 1]");
    o.discretization = t.one_of("discretization", {{"implicit", "implicit Euler (the default)"},
                                                   {"explicit", "explicit Euler"}});
    o.fault_fraction = t.number("fault_fraction", o.fault_fraction);
    if (!(o.fault_fraction > 0.0 && o.fault_fraction <= 1.0))
      throw t.error("fault_fraction", "must be in (0, 1]");
    o.filter_stages = t.small_integer("filter_stages", o.filter_stages);
    if (!valid_filter_stages(o.filter_stages))
      throw t.error("filter_stages",
                    std::string(kFilterStagesRule) + ", got " + std::to_string(o.filter_stages));
    o.also_local = t.boolean("also_local", o.also_local);  // checked as tune.global is
    t.finish();
  }
  top.finish();
  return c;
}

}  // namespace hosmo
