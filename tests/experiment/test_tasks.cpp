// The built-in tasks' table: names, which are datasets, and each generator's points and equation.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>

#include "experiment/dataset.hpp"
#include "experiment/tasks.hpp"

using namespace wsmoe;

TEST_CASE("the table: unique names, every task a dataset, each task's columns, source and day column") {
  std::set<std::string> names;
  for (const BuiltinTask& task : builtin_tasks()) {
    CAPTURE(task.name);
    CHECK(names.insert(task.name).second);
    CHECK(!task.title.empty());
    CHECK(!task.description.empty());
    CHECK((task.generate != nullptr) != !task.csv_file.empty());  // generated or a CSV, not both
    if (task.generate != nullptr) {
      CHECK(!task.input_names.empty());
      CHECK(!task.output_names.empty());
    }
    if (task.dataset && task.generate != nullptr) CHECK(task.train_rows > 0);
    // A generated task's day column is its last input column.
    if (!task.day_column.empty()) CHECK(task.input_names.back() == task.day_column);
    CHECK(find_builtin_task(task.name) == &task);
  }
  std::vector<std::string> datasets;
  for (const BuiltinTask* task : builtin_datasets()) datasets.push_back(task->name);
  CHECK(datasets == std::vector<std::string>{"sine", "nelson", "cross", "arm2", "arm3", "d8"});
  CHECK(find_builtin_task("nope") == nullptr);
  CHECK_THROWS_AS(builtin_task("nope"), std::out_of_range);
  CHECK(builtin_task("nelson").csv_file == "nelson.csv");
  CHECK(builtin_task("cross").input_names.size() == 2);
  CHECK(builtin_task("d8").input_names.size() == 8);
  CHECK(builtin_task("cross").train_rows == 1000);
  CHECK(builtin_task("d8").train_rows == 2000);
  CHECK(builtin_task("cross").day_column.empty());  // days along x1, as `split: contiguous` cuts them
  CHECK(builtin_task("d8").day_column.empty());
  CHECK(builtin_task("sine").day_column.empty());
}

TEST_CASE("sine: the points of seeds 1 and 7 are those the runs have always used") {
  // Printed from sine_data() of dataset.cpp before the generators moved here. x is exact arithmetic on
  // the generator's bits; y goes through libm's sin, log and cos, so it is compared to 1e-12.
  struct Point {
    int row;
    double x, y;
  };
  const Point seed1[] = {{0, 9.8409056642239072, -0.727157491646649},
                         {1, 5.4786004285866623, -0.88280769381012936},
                         {2, 9.7604978318394604, 0.23254370893994164},
                         {279, 13.024496499673221, 0.23050405619224226},
                         {559, 1.9507394668831577, 0.43728130968617746}};
  const Point seed7[] = {{0, 9.8080707505156539, -0.10413846784398803},
                         {1, 13.735368150209091, 0.49295449913774436},
                         {2, 13.872043903662956, 1.118158609781021},
                         {279, 13.936987882145052, 0.73187963876112128},
                         {559, 5.8353146628804407, -0.93449297233282713}};
  const BuiltinTask& sine = builtin_task("sine");
  const auto check_points = [&sine](std::uint64_t seed, const auto& points) {
    CAPTURE(seed);
    const TrialData data = generated_task_data(sine, seed);
    REQUIRE(data.train.size() == 560);
    for (const Point& p : points) {
      CAPTURE(p.row);
      CHECK(data.train.inputs(p.row, 0) == p.x);
      CHECK(data.train.targets(p.row, 0) == doctest::Approx(p.y).epsilon(1e-12));
    }
    REQUIRE(data.test.size() == 200);
    CHECK(data.test.inputs(1, 0) == 0.070351758793969849);
    CHECK(data.test.targets(100, 0) == doctest::Approx(0.68309388814095762).epsilon(1e-12));
  };
  check_points(1, seed1);
  check_points(7, seed7);
  // The sums over all 560 points, so that no point in between moved either.
  const Data one = sine.generate(560, 1);
  CHECK(one.inputs.sum() == doctest::Approx(3942.1563824762347).epsilon(1e-13));
  CHECK(one.targets.sum() == doctest::Approx(41.880725494008921).epsilon(1e-12));
  const Data seven = sine.generate(560, 7);
  CHECK(seven.inputs.sum() == doctest::Approx(3891.0274205964615).epsilon(1e-13));
  CHECK(seven.targets.sum() == doctest::Approx(31.523292863649665).epsilon(1e-12));
}

TEST_CASE("a generator's first points do not depend on how many are drawn") {
  for (const BuiltinTask& task : builtin_tasks()) {
    if (task.generate == nullptr) continue;
    CAPTURE(task.name);
    const Data few = task.generate(10, 3);
    const Data many = task.generate(100, 3);
    CHECK(few.inputs == many.inputs.topRows(10));
    CHECK(few.targets == many.targets.topRows(10));
    CHECK(task.generate(10, 4).inputs != few.inputs);
    CHECK(few.input_dim() == static_cast<Eigen::Index>(task.input_names.size()));
    CHECK(few.output_dim() == static_cast<Eigen::Index>(task.output_names.size()));
  }
}

TEST_CASE("cross and d8: inputs on [-1, 1), targets their equation plus noise of standard deviation 0.1") {
  SUBCASE("cross: y = max(e^(-10 x1^2), e^(-50 x2^2), 1.25 e^(-5 (x1^2 + x2^2))) + N(0, 0.1^2)") {
    const Data data = builtin_task("cross").generate(20000, 12);
    CHECK(data.inputs.minCoeff() >= -1.0);
    CHECK(data.inputs.maxCoeff() < 1.0);
    const auto cross = [](const auto& x) {
      const double a = x(0), b = x(1);
      return std::max({std::exp(-10 * a * a), std::exp(-50 * b * b), 1.25 * std::exp(-5 * (a * a + b * b))});
    };
    Vector noise(data.size());
    for (Eigen::Index n = 0; n < data.size(); ++n) noise(n) = data.targets(n, 0) - cross(data.inputs.row(n));
    // Standard errors over 20 000 points: mean 0.0007, standard deviation 0.0005.
    CHECK(std::abs(noise.mean()) < 0.005);
    CHECK(std::sqrt(noise.squaredNorm() / static_cast<double>(noise.size())) == doctest::Approx(0.1).epsilon(0.03));
    CHECK(noise.cwiseAbs().maxCoeff() < 0.6);  // 6 standard deviations
  }
  SUBCASE("d8: y = sin(pi x1) + x2 x3 + 0.5 x8 + N(0, 0.1^2)") {
    const Data data = builtin_task("d8").generate(20000, 13);
    CHECK(data.inputs.minCoeff() >= -1.0);
    CHECK(data.inputs.maxCoeff() < 1.0);
    const auto d8 = [](const auto& x) { return std::sin(std::numbers::pi * x(0)) + x(1) * x(2) + 0.5 * x(7); };
    Vector noise(data.size());
    for (Eigen::Index n = 0; n < data.size(); ++n) noise(n) = data.targets(n, 0) - d8(data.inputs.row(n));
    CHECK(std::abs(noise.mean()) < 0.005);
    CHECK(std::sqrt(noise.squaredNorm() / static_cast<double>(noise.size())) == doctest::Approx(0.1).epsilon(0.03));
    CHECK(noise.cwiseAbs().maxCoeff() < 0.6);
  }
}

TEST_CASE("cross: tested on the noise-free 41 x 41 grid on [-1, 1]^2, x2 varying fastest") {
  const BuiltinTask& task = builtin_task("cross");
  const Data test = task.test_set();
  REQUIRE(test.size() == 41 * 41);
  const auto point = [&test](int i, int j) { return test.inputs.row(41 * i + j); };
  const auto value = [&test](int i, int j) { return test.targets(41 * i + j, 0); };
  CHECK(point(0, 0) == Eigen::RowVector2d(-1.0, -1.0));
  CHECK(point(0, 40) == Eigen::RowVector2d(-1.0, 1.0));
  CHECK(point(40, 0) == Eigen::RowVector2d(1.0, -1.0));
  CHECK(point(40, 40) == Eigen::RowVector2d(1.0, 1.0));
  CHECK(point(0, 1)(1) == doctest::Approx(-0.95).epsilon(1e-15));
  CHECK(point(1, 0)(0) == doctest::Approx(-0.95).epsilon(1e-15));
  CHECK(point(20, 20).norm() < 1e-15);
  // By hand, each of the three terms winning somewhere: e^(-10 x1^2) is a ridge along x2, e^(-50 x2^2) one
  // along x1, 1.25 e^(-5 (x1^2 + x2^2)) the bump in the middle.
  CHECK(value(20, 20) == doctest::Approx(1.25).epsilon(1e-13));                     // (0, 0)
  CHECK(value(40, 40) == doctest::Approx(1.25 * std::exp(-10.0)).epsilon(1e-13));   // (1, 1)
  CHECK(value(24, 24) == doctest::Approx(1.25 * std::exp(-0.4)).epsilon(1e-13));    // (0.2, 0.2)
  CHECK(value(30, 40) == doctest::Approx(std::exp(-2.5)).epsilon(1e-13));           // (0.5, 1)
  CHECK(value(40, 22) == doctest::Approx(std::exp(-0.5)).epsilon(1e-13));           // (1, 0.1)
  for (Eigen::Index n = 0; n < test.size(); ++n) {
    const double x1 = test.inputs(n, 0), x2 = test.inputs(n, 1);
    CHECK(test.targets(n, 0) == doctest::Approx(std::max({std::exp(-10 * x1 * x1), std::exp(-50 * x2 * x2),
                                                          1.25 * std::exp(-5 * (x1 * x1 + x2 * x2))}))
                                    .epsilon(1e-13));
  }
  CHECK(task.test_set().targets == test.targets);
}

TEST_CASE("d8: tested on 1000 noise-free points on [-1, 1)^8, the same for every trial") {
  const BuiltinTask& task = builtin_task("d8");
  const Data test = task.test_set();
  REQUIRE(test.size() == 1000);
  CHECK(test.inputs.minCoeff() >= -1.0);
  CHECK(test.inputs.maxCoeff() < 1.0);
  CHECK(std::abs(test.inputs.mean()) < 0.03);  // 8000 uniform draws: standard error 0.0065
  for (Eigen::Index n = 0; n < test.size(); ++n) {
    const auto x = test.inputs.row(n);
    CHECK(test.targets(n, 0) == doctest::Approx(std::sin(std::numbers::pi * x(0)) + x(1) * x(2) + 0.5 * x(7)).epsilon(1e-13));
  }
  CHECK(task.test_set().inputs == test.inputs);
  CHECK(task.generate(1000, 1).inputs != test.inputs);
}

TEST_CASE("every generated dataset: its train_rows points from the trial's seed and its own test set") {
  for (const BuiltinTask* task : builtin_datasets()) {
    if (task->generate == nullptr) continue;
    CAPTURE(task->name);
    REQUIRE(static_cast<bool>(task->test_set));
    const TrialData one = generated_task_data(*task, 1);
    const TrialData two = generated_task_data(*task, 2);
    CHECK(one.train.size() == task->train_rows);
    CHECK(one.train.inputs != two.train.inputs);
    CHECK(one.test.inputs == two.test.inputs);
    CHECK(one.test.targets == two.test.targets);
    CHECK(one.input_names == task->input_names);
    CHECK(one.test.input_dim() == one.train.input_dim());
    CHECK(one.test.output_dim() == one.train.output_dim());
  }
}
