#pragma once
/// The sine task of docs/design.md §6, generated in the tests themselves so that
/// the core tests do not depend on the experiment layer:
///   training: x uniform in (0, 14) from wsmoe::Rng(seed), y = sin x + sqrt(0.1)·N(0, 1);
///   test:     x = linspace(0, 14, 200), y = sin x (noise free).
#include <cmath>
#include <cstdint>

#include "core/learner.hpp"
#include "core/model.hpp"
#include "core/online.hpp"
#include "core/rng.hpp"
#include "core/types.hpp"

namespace wsmoe::testing {

inline Data sine_train(std::uint64_t seed, int n = 560, double noise_variance = 0.1) {
  Rng rng(seed);
  Data data{Matrix(n, 1), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) data.inputs(i, 0) = rng.uniform(0.0, 14.0);
  const double std_dev = std::sqrt(noise_variance);
  for (int i = 0; i < n; ++i) data.targets(i, 0) = std::sin(data.inputs(i, 0)) + std_dev * rng.normal();
  return data;
}

inline Data sine_test(int n = 200) {
  Data data{Matrix(n, 1), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) {
    const double x = 14.0 * i / (n - 1.0);
    data.inputs(i, 0) = x;
    data.targets(i, 0) = std::sin(x);
  }
  return data;
}

/// One online pass (the thesis' day learning) over `data` in a shuffled order drawn from `seed`,
/// the first `options.init_experts` samples each creating an expert.
inline Model online_pass(const Data& data, const OnlineOptions& options, std::uint64_t seed, int epochs = 1) {
  Model model(static_cast<int>(data.input_dim()), static_cast<int>(data.output_dim()));
  OnlineLearner learner(options);
  Rng rng(seed);
  int seen = 0;
  for (int epoch = 0; epoch < epochs; ++epoch) {
    const auto order = rng.permutation(static_cast<int>(data.size()));
    for (const int i : order) {
      const bool force = seen < options.init_experts;
      ++seen;
      learner.learn(model, data.inputs.row(i).transpose(), data.targets.row(i).transpose(), rng, force);
    }
  }
  return model;
}

inline double rmse(const Model& model, const Data& data) { return evaluate(model, data).rmse; }

}  // namespace wsmoe::testing
