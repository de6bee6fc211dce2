#pragma once
/// The run configuration of docs/config.md as C++ values. Parsing and
/// validation from JSON live in config_json.hpp; this header has no JSON.
#include <cstdint>
#include <optional>
#include <string>

#include "core/options.hpp"

namespace wsmoe {

enum class MethodKind { wake_sleep, online, em };
enum class SplitMode { contiguous, random };

/// `dataset`: a built-in ("sine", "nelson") or uploaded name, or (CLI only) CSV paths.
struct DatasetSpec {
  std::string name = "sine";          ///< built-in or uploaded name; empty when `path` is used
  std::string path;                   ///< CLI only: training CSV
  std::string test_name;              ///< an uploaded name used as the test set
  std::string test_path;              ///< CLI only: test CSV
  std::optional<double> test_fraction;  ///< hold out this fraction of the training rows as the test set
  int outputs = 1;                    ///< number of target columns (the last ones)
};

/// `init_model`: a model.json path (CLI) or a finished run and trial (REST).
struct InitModelRef {
  std::string path;
  std::optional<std::int64_t> run;
  int trial = 0;
};

struct RunConfig {
  DatasetSpec dataset;
  MethodKind method = MethodKind::wake_sleep;
  int trials = 10;
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0 = all cores
  int days = 1;
  SplitMode split = SplitMode::contiguous;
  int split_column = 0;
  int epochs = 1;
  Order order = Order::shuffled;
  bool standardize = false;
  bool archiving = false;
  std::optional<InitModelRef> init_model;

  bool online_enabled = true;  ///< "online.enabled": the wake phase switch (extension of §8)
  OnlineOptions online;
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

/// Names of enum values as they appear in the config.
const char* to_string(MethodKind value);
const char* to_string(SplitMode value);
const char* to_string(Order value);
const char* to_string(SplitTest value);
const char* to_string(GateAdaptation value);
const char* to_string(NewExpert value);
const char* to_string(Forgetting value);
const char* to_string(PruneRule value);
const char* to_string(ValidationRule value);
const char* to_string(ValidationData value);
const char* to_string(EmInit value);
const char* to_string(GateVarianceRule value);
const char* to_string(SplitCovariance value);
const char* to_string(EmFirstStep value);

/// The LearnerOptions / EmOptions a config implies.
struct LearnerOptions;
LearnerOptions learner_options(const RunConfig& config);
EmOptions em_options(const RunConfig& config);

}  // namespace wsmoe
