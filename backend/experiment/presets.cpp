#include "experiment/presets.hpp"

#include "experiment/config.hpp"
#include "experiment/config_schema.hpp"

namespace wsmoe {
namespace {

using nlohmann::json;

/// Nelson's thesis hyperparameters (§6): threshold 1e-45, expert variance 1, gate variance 10.
json nelson_online() {
  return {{"splitting_threshold", 1e-45}, {"expert_variance", 1.0}, {"gate_variance", 10.0},
          {"p_init", 200.0},               {"window", 25.0},         {"forgetting_factor", 0.95}};
}

/// "10 days" / "1 day" in a title, "10days" / "1day" in a preset name.
std::string day_count(int days, const char* separator) {
  return std::to_string(days) + separator + (days == 1 ? "day" : "days");
}

}  // namespace

json thesis_wake_sleep_keys(bool bounds) {
  return {{"method", "wake_sleep"},
          {"online", {{"splitting_threshold", 1e-60}}},
          {"pruning", {{"threshold", 1e-6}}},
          {"optimization", {{"bounds", bounds}, {"iterations", 40}}},
          {"validation", {{"tolerance", 0.05}, {"data", "test"}}}};
}

namespace {

std::vector<Preset> build_presets() {
  std::vector<Preset> p;
  const double thresholds[] = {1e-50, 1e-60, 1e-100};
  const char* threshold_names[] = {"1e-50", "1e-60", "1e-100"};
  // Table 6.1 and 6.2: online learning, 1 and 10 epochs.
  const PublishedFigures t61[] = {{27, 72.43, 72.77, 0.0785, 0.0769},
                                  {25, 70.62, 71.19, 0.0863, 0.0839},
                                  {20, 64.66, 65.56, 0.1082, 0.1052}};
  const PublishedFigures t62[] = {{29, 80.51, 80.64, 0.0195, 0.0171},
                                  {27, 80.40, 80.54, 0.0215, 0.0191},
                                  {21, 79.57, 79.72, 0.0324, 0.0308}};
  for (int epochs : {1, 10}) {
    for (int i = 0; i < 3; ++i) {
      const std::string table = epochs == 1 ? "6.1" : "6.2";
      p.push_back({"table-" + table + "-" + threshold_names[i],
                   "Online, " + std::to_string(epochs) + (epochs == 1 ? " epoch" : " epochs") + ", threshold " +
                       threshold_names[i],
                   table,
                   {{"dataset", "sine"},
                    {"method", "online"},
                    {"epochs", epochs},
                    {"online", {{"splitting_threshold", thresholds[i]}}}},
                   epochs == 1 ? t61[i] : t62[i]});
    }
  }
  // Table 6.3: plain EM with 20 / 25 / 30 experts, 40 iterations.
  const PublishedFigures t63[] = {{20, -2.07, 80.70, 248.0, 0.0159},
                                  {25, -55.40, 80.75, 213.3, 0.0146},
                                  {30, -72.50, 80.83, 260.1, 0.0126}};
  const int sizes[] = {20, 25, 30};
  for (int i = 0; i < 3; ++i)
    p.push_back({"table-6.3-em-" + std::to_string(sizes[i]), "EM, " + std::to_string(sizes[i]) + " experts", "6.3",
                 {{"dataset", "sine"}, {"method", "em"}, {"em", {{"experts", sizes[i]}, {"iterations", 40}}}},
                 t63[i]});
  // Table 6.4: wake-sleep (threshold 1e-60, pruning 1e-6, tolerance 0.05, validation on the test set),
  // with the online-only baselines on the same splits and plain EM over 4 days beside it.
  auto wake_sleep = [](int days, bool bounds) {
    json config = thesis_wake_sleep_keys(bounds);
    config["dataset"] = "sine";
    config["days"] = days;
    return config;
  };
  p.push_back({"table-6.4-1day-bounds-off", "Wake-sleep, 1 day, bounds off", "6.4", wake_sleep(1, false),
               PublishedFigures{25, 80.85, 80.90, 0.0118, 0.0102}});
  p.push_back({"table-6.4-1day", "Wake-sleep, 1 day, bounds on", "6.4", wake_sleep(1, true),
               PublishedFigures{25, 78.84, 79.04, 0.0397, 0.0379}});
  p.push_back({"table-6.4-4days", "Wake-sleep, 4 days, bounds on", "6.4", wake_sleep(4, true),
               PublishedFigures{24.4, 65.27, 76.93, 0.0803, 0.0543}});
  p.push_back({"table-6.4-10days", "Wake-sleep, 10 days, bounds on", "6.4", wake_sleep(10, true),
               PublishedFigures{20.7, 70.95, 74.61, 0.0846, 0.0678}});
  p.push_back({"table-6.4-4days-bounds-off", "Plain EM by night, 4 days (bounds off)", "6.4", wake_sleep(4, false),
               std::nullopt});
  for (int days : {1, 4, 10})
    p.push_back({"table-6.4-online-" + day_count(days, ""), "Online only, " + day_count(days, " ") + ", data seen once",
                 "6.4",
                 {{"dataset", "sine"},
                  {"method", "online"},
                  {"days", days},
                  {"epochs", 1},
                  {"online", {{"splitting_threshold", 1e-60}}}},
                 std::nullopt});
  // Beside them, this version's algorithm on the same sine: the default profile with every key at its
  // default (issue 15's night: remembered evidence and merging), for claim 7.
  auto default_sine = [](const char* method, int days) {
    return json{{"dataset", "sine"}, {"method", method}, {"days", days}, {"profile", to_string(Profile::default_)}};
  };
  for (int days : {1, 10})
    p.push_back({"table-6.4-" + day_count(days, "") + "-default", "Wake-sleep, " + day_count(days, " ") + ", default profile",
                 "6.4", default_sine("wake_sleep", days), std::nullopt, true});
  p.push_back({"table-6.4-online-10days-default", "Online only, 10 days, default profile", "6.4",
               default_sine("online", 10), std::nullopt, true});
  // Table 6.5: Nelson.
  const json nelson_online_run = {{"dataset", "nelson"}, {"method", "online"}, {"online", nelson_online()}};
  p.push_back({"table-6.5-online", "Nelson, online", "6.5", nelson_online_run,
               PublishedFigures{0, -5.06e7, -4193.4, 96.04, 1.826}});
  p.push_back({"table-6.5-em", "Nelson, EM (10 experts)", "6.5",
               {{"dataset", "nelson"},
                {"method", "em"},
                {"online", {{"expert_variance", 1.0}}},
                {"em", {{"experts", 10}, {"gate_variance", "per_input"}, {"expert_init_range", 1.0}}}},
               PublishedFigures{0, -3290.7, -2347.8, 1.619, 1.376}});
  const json nelson_wake_sleep = {{"dataset", "nelson"},
                                  {"method", "wake_sleep"},
                                  {"days", 2},
                                  {"online", nelson_online()},
                                  {"pruning", {{"threshold", 1e-6}}}};
  p.push_back({"table-6.5-wake-sleep", "Nelson, wake-sleep (2 days)", "6.5", nelson_wake_sleep,
               PublishedFigures{0, -10525.2, -4616.5, 2.850, 1.914}});
  // Beside them, the thesis' hyperparameters with the improved algorithm (issue 15, docs/reproduction.md):
  // centred RLS by day and, for wake-sleep, the default profile's night.
  json improved_online = nelson_online_run;
  improved_online["online"]["rls_centre"] = to_string(RlsCentre::gate);
  p.push_back({"table-6.5-online-improved", "Nelson, online, centred RLS", "6.5", improved_online, std::nullopt, true});
  json improved_wake_sleep = nelson_wake_sleep;
  improved_wake_sleep["online"]["rls_centre"] = to_string(RlsCentre::gate);
  for (const char* section : {"optimization", "validation"})
    improved_wake_sleep[section] = default_profile_overrides().at(section);
  p.push_back({"table-6.5-wake-sleep-improved", "Nelson, wake-sleep, centred RLS + night", "6.5", improved_wake_sleep,
               std::nullopt, true});
  // The thesis' presets keep the thesis' defaults whatever the default profile becomes.
  for (Preset& preset : p)
    if (!preset.config.contains("profile")) preset.config["profile"] = to_string(Profile::thesis);
  return p;
}

}  // namespace

const std::vector<Preset>& thesis_presets() {
  static const std::vector<Preset> presets = build_presets();
  return presets;
}

std::vector<std::string> preset_tables() {
  std::vector<std::string> tables;
  for (const auto& preset : thesis_presets())
    if (tables.empty() || tables.back() != preset.table) tables.push_back(preset.table);
  return tables;
}

std::vector<Preset> presets_for_table(const std::string& table) {
  std::vector<Preset> out;
  for (const auto& preset : thesis_presets())
    if (table == "all" || preset.table == table) out.push_back(preset);
  return out;
}

}  // namespace wsmoe
