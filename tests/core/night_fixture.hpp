#pragma once
// Stand-in phases and an observer for the tests of a night's validation (test_validation.cpp,
// test_replay.cpp): a day and a night that each put a given model in place, and the validate rows.
#include <utility>
#include <vector>

#include "core/learner.hpp"

namespace wsmoe::testing {

/// A day's learning that leaves `model` as the day's model.
struct ModelWake final : WakePhase {
  explicit ModelWake(Model model) : model_(std::move(model)) {}
  int learn(Model& model, const Data&, std::span<const int>, Rng&, int) override {
    model = model_;
    return 0;
  }
  Model model_;
};

/// A night whose optimisation replaces the model by `model` (one iteration, no bounds).
struct ModelNight final : OptimizationPhase {
  explicit ModelNight(Model model) : model_(std::move(model)) {}
  [[nodiscard]] Vector bounds(const Model&, const Vector&) const override { return {}; }
  void optimise(Model& model, const Data&, const Vector&, const std::function<void(int)>& after_iteration) override {
    model = model_;
    after_iteration(1);
  }
  Model model_;
};

/// The `validate` rows a run reports.
struct ValidateRows final : Observer {
  std::vector<CurvePoint> rows;
  void on_curve(const CurvePoint& point, const Model&) override {
    if (point.phase == Phase::validate) rows.push_back(point);
  }
};

}  // namespace wsmoe::testing
