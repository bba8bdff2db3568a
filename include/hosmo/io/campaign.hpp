/// @file
/// Reader of tuning campaigns (`hosmo-campaign/1`, docs/campaigns.md): the
/// grid of models × observer kinds × decision kinds × tuning sets × seeds
/// that `hosmo campaign` tunes, and the tune options they share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hosmo {

/// The `tune:` options every item shares (the `hosmo tune` options).
struct CampaignTuneOptions {
  int max_evals = 800;
  double margin = 1.2;
  std::string global_algorithm = "GN_CRS2_LM", local_algorithm = "LN_SBPLX";
  double global_share = 0.6;
  std::string discretization = "implicit";
  double fault_fraction = 0.25;
  int filter_stages = 1;    ///< eq. (16) stages in cascade (tune --filter-stages)
  bool also_local = false;  ///< tune --also-local
};

/// One tuning of the grid.
struct CampaignItem {
  int index = 0;   ///< 0-based, in grid order
  std::string id;  ///< "003-comau_model-super_twisting-threshold-comau_default-s1"
  std::string model, observer, decision, tuning_set;  ///< paths resolved; kind names
  std::uint64_t seed = 1;
};

struct Campaign {
  std::string source, name;
  std::vector<std::string> models, observers, decisions, tuning_sets;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> calibrate;  ///< measured fault-free logs for every item
  CampaignTuneOptions tune;
  /// The grid, models outermost, then observers, decisions, tuning sets, seeds.
  [[nodiscard]] std::vector<CampaignItem> items() const;
};

/// Loads and checks a campaign file: the format, non-empty lists without
/// duplicates, known observer and decision kinds, positive seeds and options
/// in the ranges `hosmo tune` accepts.  Paths are relative to the file's
/// folder.  Errors are InputErrors naming the file, line and field.  The
/// files the campaign names are checked by the caller (they are loaded).
/// `models_instead`, when not empty, replaces the file's `models` (the
/// command line's --model): those of the file are then neither resolved nor
/// required to exist.
Campaign load_campaign(const std::string& path,
                       const std::vector<std::string>& models_instead = {});

}  // namespace hosmo
