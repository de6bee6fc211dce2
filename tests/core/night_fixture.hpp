#pragma once
// Stand-in phases and an observer for the tests of a night's validation (test_validation.cpp,
// test_replay.cpp): a 1-D constant expert, a day and a night that each put a given model in place, and the
// validate rows.
#include <utility>
#include <vector>

#include "core/learner.hpp"

namespace wsmoe::testing {

/// An expert over x ∈ R with its gate at `mean` (variance `variance`) predicting the constant `level`, with
/// noise variance 0.1 and prior `alpha`.
inline Expert constant_expert(double mean, double variance, double level, double alpha) {
  Expert e;
  e.alpha = alpha;
  e.gate = Gaussian(Vector::Constant(1, mean), Matrix::Constant(1, 1, variance));
  e.beta = Matrix(2, 1);
  e.beta << 0.0, level;
  e.variance = 0.1;
  e.rls_p = Matrix::Identity(2, 2);
  return e;
}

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
