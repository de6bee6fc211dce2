#pragma once
/// The thesis' configurations, Tables 6.1–6.5 (docs/design.md §6), shared by
/// `wsmoe reproduce` and GET /api/presets. Each preset is a config document
/// (JSON, every unnamed key at its default) plus the published figures. The thesis' rows and our
/// baselines run the `thesis` profile; the improved rows name the profile they run.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace wsmoe {

/// The thesis' printed figures for a configuration (docs/design.md §7); absent for our extra baselines.
struct PublishedFigures {
  double size = 0.0;  ///< 0 where the thesis gives none
  double ll_avg = 0.0, ll_best = 0.0;
  double rmse_avg = 0.0, rmse_best = 0.0;  ///< the thesis' "RMSE" column
};

struct Preset {
  std::string name;   ///< e.g. "table-6.1-1e-50"
  std::string title;  ///< e.g. "Online, 1 epoch, threshold 1e-50"
  std::string table;  ///< "6.1" … "6.5"
  nlohmann::json config;
  std::optional<PublishedFigures> published;
  /// A row of this version's algorithm beside the thesis' (issue 15), rather than a baseline the thesis
  /// did not print; neither has published figures.
  bool improved = false;
};

/// The keys of Table 6.4's wake-sleep rows (threshold 1e-60, pruning 1e-6, 40 iterations, tolerance 0.05,
/// validation on the test set; KL bounds on or off), without their dataset and days.
nlohmann::json thesis_wake_sleep_keys(bool bounds);

/// Every preset, in table order.
const std::vector<Preset>& thesis_presets();
/// The tables of thesis_presets(), in order ("6.1" … "6.5").
std::vector<std::string> preset_tables();
/// The presets of one table ("6.1" … "6.5") or of all ("all"); empty for an unknown table.
std::vector<Preset> presets_for_table(const std::string& table);

}  // namespace wsmoe
