#pragma once
/// The sine task of docs/design.md §6, from the built-in task table (experiment/tasks.hpp), so that the
/// core tests learn the very data the runs do:
///   training: x uniform in (0, 14) from wsmoe::Rng(seed), y = sin x + sqrt(0.1)·N(0, 1);
///   test:     x = linspace(0, 14, 200), y = sin x (noise free).
#include <cstdint>

#include "core/learner.hpp"
#include "core/model.hpp"
#include "core/online.hpp"
#include "core/rng.hpp"
#include "core/types.hpp"
#include "experiment/tasks.hpp"

namespace wsmoe::testing {

/// `n` training points of seed `seed`: a run's training set when n is 560, its first n points otherwise.
inline Data sine_train(std::uint64_t seed, int n = 560) { return builtin_task("sine").generate(n, seed); }

inline Data sine_test() { return builtin_task("sine").test_set(); }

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
