#pragma once
/// The built-in tasks, listed once: the generated ones (their equations below, one generator each) and
/// the CSV ones in datasets/. The datasets (dataset.cpp), the server's dataset list, `wsmoe bench` and
/// the tests all draw from this table, so one seed gives one dataset everywhere. A new task is one entry
/// in builtin_tasks() (tasks.cpp) and, when generated, one generator beside it.
///
///   sine   (thesis §6)   x ~ U(0, 14), y = sin x + N(0, 0.1) (variance 0.1); tested on 200 points evenly
///                        spaced on [0, 14], both ends included, against the noise-free sin x.
///   nelson (thesis Table 6.5) NIST StRD "Nelson", datasets/nelson.csv; tested on its training points.
///   cross  (the 2-D cross function of the LWPR literature) 1000 points, x ~ U(−1, 1)²,
///          y = max(e^(−10x1²), e^(−50x2²), 1.25 e^(−5(x1²+x2²))) + N(0, 0.1²); tested on the noise-free
///          41 × 41 grid on [−1, 1]², both ends included.
///   arm2, arm3 (arm_dynamics.hpp) the inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) of a planar 2- and
///          3-link arm, 2000 states from 5 motion primitives, τ + N(0, 0.05²); the last input
///          column `primitive` (1..5) is the day column; tested on 200 noise-free states per primitive.
///   d8     2000 points, x ~ U(−1, 1)^8, y = sin πx1 + x2x3 + 0.5x8 + N(0, 0.1²); tested on 1000
///          noise-free points from a fixed seed.
/// Their constants and days are in datasets/README.md. cross and d8 are also `wsmoe bench`'s tasks (the
/// bench draws its own numbers of points).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace wsmoe {

/// `n` noisy points of a task, drawn from Rng(seed): for each point its inputs, then its noise.
using TaskGenerator = Data (*)(Eigen::Index n, std::uint64_t seed);
/// A task's default test set (noise free, the same for every seed).
using TestSetMaker = Data (*)();

struct BuiltinTask {
  std::string name{};
  std::string title{};        ///< one line for the dashboard's dataset menu
  std::string description{};  ///< what the data is and how a run tests on it
  /// Column names of a generated task (a CSV task's come from its header).
  std::vector<std::string> input_names{};
  std::vector<std::string> output_names{};
  TaskGenerator generate = nullptr;  ///< nullptr: the data is `csv_file` in builtin_dataset_dir()
  std::string csv_file{};
  int train_rows = 0;                ///< a generated task's training points in a run
  TestSetMaker test_set = nullptr;   ///< nullptr: a run tests on its training points
  bool dataset = true;               ///< offered as a run's `dataset` (and listed by the server)
  /// The input column of the task's data (train and test) that labels each row's day (a motion
  /// primitive, an episode): removed from the inputs, it gives the days of `split: column` as a CSV's
  /// `dataset.day_column` does. Empty: the task has no day column.
  std::string day_column{};
};

/// Every built-in task, the datasets first in the order the server lists them.
const std::vector<BuiltinTask>& builtin_tasks();
/// The built-in task `name`; nullptr when there is none.
const BuiltinTask* find_builtin_task(std::string_view name);
/// The built-in task `name`; throws std::out_of_range when there is none (for the bench and the tests).
const BuiltinTask& builtin_task(std::string_view name);
/// The built-in tasks offered as datasets (dataset true), in table order.
std::vector<const BuiltinTask*> builtin_datasets();
/// The number of outputs `dataset.outputs` defaults to for the dataset `name`: a generated built-in
/// task's own (arm2: 2), else 1 (a CSV's last column).
int default_output_count(std::string_view name);
/// The names of builtin_datasets(), joined with ", " (for messages and the schema's text).
std::string builtin_dataset_names();
/// The built-in task offered as the dataset `name`; nullptr when there is none.
const BuiltinTask* find_builtin_dataset(std::string_view name);

}  // namespace wsmoe
