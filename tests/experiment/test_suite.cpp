// The continual-learning suite (experiment/suite.hpp): its presets, its method rows' configs, suite.csv,
// and that a part of it run in one pool gives the same figures for any thread count.
#include <doctest/doctest.h>

#include <set>

#include "experiment/config_json.hpp"
#include "experiment/csv_writer.hpp"
#include "experiment/reproduce.hpp"
#include "experiment/suite.hpp"
#include "experiment/summary_fields.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

const SuiteTask& task_named(const std::string& name) {
  for (const SuiteTask& task : suite_tasks())
    if (task.name == name) return task;
  FAIL("no suite task " << name);
  throw;
}

const SuiteMethod& method_named(const std::string& name) {
  for (const SuiteMethod& method : suite_methods())
    if (method.name == name) return method;
  FAIL("no suite method " << name);
  throw;
}

const Preset& thesis_preset(const std::string& name) {
  for (const Preset& preset : thesis_presets())
    if (preset.name == name) return preset;
  FAIL("no preset " << name);
  throw;
}

}  // namespace

TEST_CASE("the suite is every task with every method row, each a preset of table suite") {
  const std::vector<Preset>& presets = suite_presets();
  CHECK(presets.size() == suite_tasks().size() * suite_methods().size());
  std::set<std::string> names;
  for (const Preset& preset : presets) {
    CHECK(preset.table == kSuiteTable);
    CHECK_FALSE(preset.published);
    names.insert(preset.name);
  }
  CHECK(names.size() == presets.size());
  CHECK(names.count("suite-sine-10-wake_sleep_thesis") == 1);
  const SuiteEntry& entry = suite_entries().at(1);
  CHECK(suite_pair_json(entry) == json{{"task", "sine-4"}, {"task_title", entry.task->title}, {"method", "wake_sleep"},
                                       {"method_title", entry.method->title}});
  CHECK(entry.preset.name == "suite-sine-4-wake_sleep");
  CHECK(entry.preset.title == entry.task->title + ": " + entry.method->title);
  for (const char* task : {"sine-4", "sine-10", "sine-20", "cross-4", "arm2", "arm3", "d8-4", "nelson-2"})
    CHECK_NOTHROW((void)task_named(task));
  for (const char* method : {"online", "wake_sleep", "wake_sleep_thesis", "archiving", "iid", "em_all"})
    CHECK_NOTHROW((void)method_named(method));
}

TEST_CASE("every suite config parses; the thesis rows resolve as the Table 6.4 presets do") {
  for (const Preset& preset : suite_presets()) {
    INFO(preset.name);
    CHECK_NOTHROW((void)parse_config(preset.config, ConfigSource::rest));
  }
  // wake_sleep_thesis on sine over 4 days is the Table 6.4 preset of 4 days, key for key.
  const RunConfig suite = parse_config(suite_config(task_named("sine-4"), method_named("wake_sleep_thesis")),
                                       ConfigSource::rest);
  const RunConfig table = parse_config(thesis_preset("table-6.4-4days").config, ConfigSource::rest);
  CHECK(config_to_json(suite) == config_to_json(table));

  const RunConfig archiving =
      parse_config(suite_config(task_named("sine-4"), method_named("archiving")), ConfigSource::rest);
  CHECK(archiving.archiving);
  CHECK(archiving.profile == Profile::thesis);

  // The one-day rows learn all the task's points as one day.
  for (const char* name : {"iid", "em_all"}) {
    const json config = suite_config(task_named("sine-10"), method_named(name));
    CHECK_FALSE(config.contains("days"));
    CHECK(config.at("dataset") == "sine");
  }
  CHECK(parse_config(suite_config(task_named("sine-10"), method_named("online")), ConfigSource::rest).days == 10);
}

TEST_CASE("a part of the suite in one pool: the same figures for 1 and 2 threads; bwt for several days only") {
  std::vector<Preset> presets;
  for (const char* method : {"online", "wake_sleep_thesis", "em_all"})
    presets.push_back({method, "", kSuiteTable, suite_config(task_named("sine-4"), method_named(method)), std::nullopt});
  const auto run = [&](int threads) { return run_experiments(preset_jobs(presets, 2, threads), threads); };
  const std::vector<RunResult> one = run(1), two = run(2);
  REQUIRE(one.size() == 3);
  std::vector<SuiteRun> rows;
  for (std::size_t i = 0; i < one.size(); ++i) {
    Summary a = one[i].summary, b = two[i].summary;
    a.seconds = b.seconds = 0.0;
    CHECK(summary_to_json(a) == summary_to_json(b));
    rows.push_back({"sine-4", presets[i].name, one[i]});
  }
  CHECK(one[0].summary.bwt_avg.has_value());     // online over 4 days
  CHECK(one[1].summary.bwt_rel_avg.has_value());  // wake-sleep over 4 days
  CHECK_FALSE(one[2].summary.bwt_avg.has_value());  // EM: one day
  CHECK(one[2].summary.learning_avg.has_value());

  const std::string csv = suite_csv(rows);
  const std::vector<std::string> columns = suite_columns();
  CHECK(std::vector<std::string>(columns.begin(), columns.begin() + 3) == std::vector<std::string>{"task", "method", "trials"});
  for (const char* column : {"rmse_avg", "rmse_best", "rmse_std", "bwt_avg", "bwt_rel_avg", "learning_avg",
                             "model_size_avg", "seconds"})
    CHECK(std::count(columns.begin(), columns.end(), column) == 1);
  CHECK(csv.starts_with("task,method,trials,dataset,days,"));
  CHECK(csv.find("\nsine-4,em_all,2,sine,1,") != std::string::npos);
  CHECK(format_suite_table(rows).find("wake_sleep_thesis") != std::string::npos);
}
