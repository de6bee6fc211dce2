#pragma once
/// The run configuration of docs/config.md as C++ values. Its schema (ranges, meanings, profiles) is
/// config_schema.hpp; parsing and validation from JSON live in config_json.hpp; this header has no JSON.
#include <cstdint>
#include <optional>
#include <string>

#include "core/options.hpp"

namespace wsmoe {

enum class MethodKind { wake_sleep, online, em };
inline constexpr EnumName<MethodKind> kMethodKindNames[] = {
    {MethodKind::wake_sleep, "wake_sleep"}, {MethodKind::online, "online"}, {MethodKind::em, "em"}};
constexpr std::span<const EnumName<MethodKind>> enum_names(MethodKind) { return kMethodKindNames; }

/// How the training data is cut into days (splits.hpp): along `split_column`, at random, or by the day
/// column's values (`column`, docs/experiments.md "Days").
enum class SplitMode { contiguous, random, column };
inline constexpr EnumName<SplitMode> kSplitModeNames[] = {
    {SplitMode::contiguous, "contiguous"}, {SplitMode::random, "random"}, {SplitMode::column, "column"}};
constexpr std::span<const EnumName<SplitMode>> enum_names(SplitMode) { return kSplitModeNames; }

/// The set of defaults a config starts from (config_schema.hpp): `thesis` is the option structs' defaults.
enum class Profile { default_, thesis };
inline constexpr EnumName<Profile> kProfileNames[] = {{Profile::default_, "default"}, {Profile::thesis, "thesis"}};
constexpr std::span<const EnumName<Profile>> enum_names(Profile) { return kProfileNames; }

/// The share of a CSV's rows the `default` profile holds out as its test set when it has none.
inline constexpr double kDefaultHoldoutFraction = 0.2;

/// `dataset`: a built-in ("sine", "nelson") or uploaded name, or (CLI only) CSV paths.
struct DatasetSpec {
  std::string name = "sine";          ///< built-in or uploaded name; empty when `path` is used
  std::string path;                   ///< CLI only: training CSV
  std::string test_name;              ///< an uploaded name used as the test set
  std::string test_path;              ///< CLI only: test CSV
  std::optional<double> test_fraction;  ///< hold out this fraction of the training rows as the test set (0: none)
  /// The fraction held out when no test set is given and the data has none of its own (0: test on the
  /// training points): the profile's, kDefaultHoldoutFraction in `default`, 0 in `thesis`.
  double untested_holdout = 0.0;
  int outputs = 1;                    ///< number of target columns (the last ones)
  /// The header name of the column that labels each row's day: neither input nor output (empty: none,
  /// or the built-in task's own). Its values are the days of `split: column`.
  std::string day_column;
};

/// `init_model`: a model.json path (CLI) or a finished run and trial (REST).
struct InitModelRef {
  std::string path;
  std::optional<std::int64_t> run;
  int trial = 0;
};

/// The `online` numbers a config may leave "auto": auto_values.hpp derives them per trial from the first
/// day's data. While a flag is set, the number in `online` is not used (it keeps the thesis' value).
struct AutoOnline {
  bool gate_variance = false;
  bool expert_variance = false;
  bool p_init = false;
  bool window = false;
};

struct RunConfig {
  Profile profile = Profile::thesis;  ///< the profile whose defaults the unset keys took
  DatasetSpec dataset;
  MethodKind method = MethodKind::wake_sleep;
  int trials = 10;
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0 = all cores
  /// Day-night cycles. Empty only with `split: column` and no `days` in the document: as many days as
  /// the data has, until resolve_days / with_data_days (runner.hpp) give it that number.
  std::optional<int> days = 1;
  SplitMode split = SplitMode::contiguous;
  int split_column = 0;
  int epochs = 1;
  Order order = Order::shuffled;
  bool standardize = false;
  bool archiving = false;
  std::optional<InitModelRef> init_model;

  bool online_enabled = true;  ///< "online.enabled": the wake phase switch (extension of §8)
  OnlineOptions online;
  AutoOnline online_auto;  ///< which of `online`'s numbers are "auto"
  PruningOptions pruning;
  OptimizationOptions optimization;
  SleepOptions sleep;
  ValidationOptions validation;
  EmOptions em;  ///< experts, iterations, init, gate_variance, expert_init_range from "em"
};

/// Limits that validation enforces (documented in docs/config.md).
struct ConfigLimits {
  static constexpr int max_trials = 1000;
  static constexpr int max_days = 100000;
  static constexpr int max_epochs = 10000;
  static constexpr int max_iterations = 100000;
  static constexpr int max_experts = 10000;
  static constexpr int max_cycles = 1000;
  static constexpr int max_threads = 1024;
};

/// The LearnerOptions / EmOptions a config implies.
struct LearnerOptions;
LearnerOptions learner_options(const RunConfig& config);
EmOptions em_options(const RunConfig& config);

}  // namespace wsmoe
