#include "experiment/tasks.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/rng.hpp"
#include "experiment/arm_dynamics.hpp"
#include "experiment/number_text.hpp"

namespace wsmoe {
namespace {

// ---- sine (thesis §6) ------------------------------------------------------------------------------

constexpr double kSineLow = 0.0;
constexpr double kSineHigh = 14.0;
constexpr double kSineNoiseVariance = 0.1;
constexpr int kSineTrainRows = 560;
constexpr int kSineTestRows = 200;

/// x uniform in the open interval (0, 14), y = sin x + N(0, 0.1).
Data sine_points(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  const double noise_std = std::sqrt(kSineNoiseVariance);
  Data data{Matrix(n, 1), Matrix(n, 1)};
  for (Eigen::Index i = 0; i < n; ++i) {
    double x = rng.uniform(kSineLow, kSineHigh);
    while (x <= kSineLow) x = rng.uniform(kSineLow, kSineHigh);
    data.inputs(i, 0) = x;
    data.targets(i, 0) = std::sin(x) + noise_std * rng.normal();
  }
  return data;
}

/// 200 points evenly spaced on [0, 14], both ends included, y = sin x.
Data sine_test_set() {
  Data data;
  data.inputs = Vector::LinSpaced(kSineTestRows, kSineLow, kSineHigh);
  data.targets = data.inputs.array().sin().matrix();
  return data;
}

// ---- cross (the 2-D cross function of the LWPR literature) -----------------------------------------

constexpr int kCrossTrainRows = 1000;
constexpr int kCrossGridSide = 41;  // the test grid: 41 × 41 points on [−1, 1]², both ends included

double cross_function(double x1, double x2) {
  return std::max({std::exp(-10.0 * x1 * x1), std::exp(-50.0 * x2 * x2), 1.25 * std::exp(-5.0 * (x1 * x1 + x2 * x2))});
}

/// x uniform on [−1, 1)², y = max(e^(−10x1²), e^(−50x2²), 1.25 e^(−5(x1²+x2²))) + N(0, 0.1²).
Data cross_points(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Data data{Matrix(n, 2), Matrix(n, 1)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x1 = rng.uniform(-1.0, 1.0);
    const double x2 = rng.uniform(-1.0, 1.0);
    data.inputs(i, 0) = x1;
    data.inputs(i, 1) = x2;
    data.targets(i, 0) = cross_function(x1, x2) + 0.1 * rng.normal();
  }
  return data;
}

/// The 41 × 41 grid on [−1, 1]², x2 varying fastest, y noise free.
Data cross_test_set() {
  const Vector axis = Vector::LinSpaced(kCrossGridSide, -1.0, 1.0);
  Data data{Matrix(kCrossGridSide * kCrossGridSide, 2), Matrix(kCrossGridSide * kCrossGridSide, 1)};
  for (Eigen::Index i = 0; i < kCrossGridSide; ++i)
    for (Eigen::Index j = 0; j < kCrossGridSide; ++j) {
      const Eigen::Index row = i * kCrossGridSide + j;
      data.inputs.row(row) << axis(i), axis(j);
      data.targets(row, 0) = cross_function(axis(i), axis(j));
    }
  return data;
}

// ---- arm2, arm3 (planar arms' inverse dynamics, arm_dynamics.hpp) -----------------------------------

constexpr int kArmTrainRows = 2000;  // both arms: 400 rows per primitive

std::string arm_description(const ArmTask& task) {
  const std::string joints = std::to_string(task.arm.joints());
  return std::to_string(kArmTrainRows) + " states of a planar " + joints + "-link arm (q, qd, qdd of " + joints +
         " joints) from " + std::to_string(task.primitives.size()) +
         " sinusoidal motion primitives around different postures, torques tau1..tau" + joints + " + N(0, " +
         format_number(task.noise_std) + "^2) from the trial's seed; a primitive is a day (column " +
         kPrimitiveColumn + "); tested on " + std::to_string(task.test_rows_per_primitive) +
         " noise-free states of each primitive";
}

Data arm2_points(Eigen::Index n, std::uint64_t seed) { return arm_task_points(two_link_arm_task(), n, seed); }
Data arm2_test_set() { return arm_task_test_set(two_link_arm_task()); }
Data arm3_points(Eigen::Index n, std::uint64_t seed) { return arm_task_points(three_link_arm_task(), n, seed); }
Data arm3_test_set() { return arm_task_test_set(three_link_arm_task()); }

// ---- d8 (8 inputs, three of them relevant) -----------------------------------------------------------

constexpr int kD8Inputs = 8;
constexpr int kD8TrainRows = 2000;
constexpr int kD8TestRows = 1000;
constexpr std::uint64_t kD8TestSeed = 0xd8'7e57'5e7dULL;  // any fixed value; the trials draw from seed, seed + 1, …

double d8_function(const Eigen::Ref<const Eigen::RowVectorXd>& x) {
  return std::sin(std::numbers::pi * x(0)) + x(1) * x(2) + 0.5 * x(7);
}

/// x uniform on [−1, 1)^8, y = sin πx1 + x2x3 + 0.5x8 + N(0, 0.1²).
Data d8_points(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Data data{Matrix(n, kD8Inputs), Matrix(n, 1)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < kD8Inputs; ++j) data.inputs(i, j) = rng.uniform(-1.0, 1.0);
    data.targets(i, 0) = d8_function(data.inputs.row(i)) + 0.1 * rng.normal();
  }
  return data;
}

/// 1000 points uniform on [−1, 1)^8 from a fixed seed, y noise free.
Data d8_test_set() {
  Rng rng(kD8TestSeed);
  Data data{Matrix(kD8TestRows, kD8Inputs), Matrix(kD8TestRows, 1)};
  for (Eigen::Index i = 0; i < kD8TestRows; ++i) {
    for (int j = 0; j < kD8Inputs; ++j) data.inputs(i, j) = rng.uniform(-1.0, 1.0);
    data.targets(i, 0) = d8_function(data.inputs.row(i));
  }
  return data;
}

}  // namespace

const std::vector<BuiltinTask>& builtin_tasks() {
  static const std::vector<BuiltinTask> tasks{
      {.name = "sine",
       .title = "sine — sin(x) + noise (thesis §6)",
       .description = "560 points, x uniform in (0, 14), y = sin x + N(0, 0.1) from the trial's seed; "
                      "tested on 200 noise-free points evenly spaced on [0, 14]",
       .input_names = {"x"},
       .output_names = {"y"},
       .generate = sine_points,
       .train_rows = kSineTrainRows,
       .test_set = sine_test_set},
      {.name = "nelson",
       .title = "nelson — NIST Nelson (thesis Table 6.5)",
       .description = "NIST StRD Nelson: 128 rows, time and temperature in, dielectric breakdown strength out; "
                      "tested on its training points",
       .csv_file = "nelson.csv"},
      {.name = "cross",
       .title = "cross — the 2-D cross function",
       .description = "1000 points, x uniform on [-1, 1]^2, y = max(e^(-10 x1^2), e^(-50 x2^2), "
                      "1.25 e^(-5 (x1^2 + x2^2))) + N(0, 0.1^2) from the trial's seed; "
                      "tested on the noise-free 41 x 41 grid on [-1, 1]^2",
       .input_names = {"x1", "x2"},
       .output_names = {"y"},
       .generate = cross_points,
       .train_rows = kCrossTrainRows,
       .test_set = cross_test_set},
      {.name = "arm2",
       .title = "arm2 — 2-link arm's inverse dynamics, 5 motion primitives",
       .description = arm_description(two_link_arm_task()),
       .input_names = arm_input_names(two_link_arm_task()),
       .output_names = arm_output_names(two_link_arm_task()),
       .generate = arm2_points,
       .train_rows = kArmTrainRows,
       .test_set = arm2_test_set,
       .day_column = kPrimitiveColumn},
      {.name = "arm3",
       .title = "arm3 — 3-link arm's inverse dynamics, 5 motion primitives",
       .description = arm_description(three_link_arm_task()),
       .input_names = arm_input_names(three_link_arm_task()),
       .output_names = arm_output_names(three_link_arm_task()),
       .generate = arm3_points,
       .train_rows = kArmTrainRows,
       .test_set = arm3_test_set,
       .day_column = kPrimitiveColumn},
      {.name = "d8",
       .title = "d8 — 8 inputs, three of them relevant",
       .description = "2000 points, x uniform on [-1, 1]^8, y = sin(pi x1) + x2 x3 + 0.5 x8 + N(0, 0.1^2) from the "
                      "trial's seed; tested on 1000 noise-free points drawn once",
       .input_names = {"x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8"},
       .output_names = {"y"},
       .generate = d8_points,
       .train_rows = kD8TrainRows,
       .test_set = d8_test_set},
  };
  return tasks;
}

const BuiltinTask* find_builtin_task(std::string_view name) {
  const auto& tasks = builtin_tasks();
  const auto found = std::find_if(tasks.begin(), tasks.end(), [name](const BuiltinTask& task) { return task.name == name; });
  return found == tasks.end() ? nullptr : &*found;
}

const BuiltinTask& builtin_task(std::string_view name) {
  if (const BuiltinTask* task = find_builtin_task(name)) return *task;
  throw std::out_of_range("no built-in task '" + std::string(name) + "'");
}

std::vector<const BuiltinTask*> builtin_datasets() {
  std::vector<const BuiltinTask*> datasets;
  for (const BuiltinTask& task : builtin_tasks())
    if (task.dataset) datasets.push_back(&task);
  return datasets;
}

int default_output_count(std::string_view name) {
  const BuiltinTask* task = find_builtin_dataset(name);
  return task != nullptr && task->generate != nullptr ? static_cast<int>(task->output_names.size()) : 1;
}

std::string builtin_dataset_names() {
  std::string names;
  for (const BuiltinTask* task : builtin_datasets()) names += (names.empty() ? "" : ", ") + task->name;
  return names;
}

const BuiltinTask* find_builtin_dataset(std::string_view name) {
  const BuiltinTask* task = find_builtin_task(name);
  return task != nullptr && task->dataset ? task : nullptr;
}

}  // namespace wsmoe
