// The pitfalls of docs/design.md §3: each default passes where the literal option fails.
// Figures measured with this code (seeds 1–10, one shuffled pass, threshold 1e-60):
//   gate widening: mean experts fixed 19.7 (18–22), full + split_covariance gate 7.3 (3–12),
//                  full + split_covariance initial 25.0;
//   across days:   10 contiguous days, 10 trials: initial 20.4 experts / RMSE 0.117, gate 15.8 / 0.164;
//   dead experts:  mean test RMSE own_point 0.093 (0.075–0.118), random 2.18 (1.36–3.10);
//   RLS windup:    tr P after 3000 steps at w = 1e-3: weighted 232 (p_init 200, D + 1 = 2),
//                  literal ≈ 1e69 (β turns NaN after ~1000 steps); one full-weight sample after
//                  300 weak ones: β weighted [−0.11, −0.19], literal [7.4, −37.8].
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/learner.hpp"
#include "core/model.hpp"
#include "core/online.hpp"
#include "core/rls.hpp"
#include "core/sine_fixture.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

constexpr int kSeeds = 10;

struct SineRun {
  double mean_size = 0.0;
  double mean_rmse = 0.0;
  int min_size = 1 << 30;
  int max_size = 0;
};

SineRun run_sine(const OnlineOptions& options) {
  SineRun run;
  const Data test = sine_test();
  for (int s = 1; s <= kSeeds; ++s) {
    const Model model = online_pass(sine_train(static_cast<std::uint64_t>(s)), options, 1000 + s);
    run.mean_size += model.size() / static_cast<double>(kSeeds);
    run.mean_rmse += rmse(model, test) / kSeeds;
    run.min_size = std::min(run.min_size, model.size());
    run.max_size = std::max(run.max_size, model.size());
  }
  return run;
}

}  // namespace

TEST_CASE("pitfall gate widening: fixed gates give the thesis' model size, literal (4.2)-(4.3) far fewer") {
  OnlineOptions options;  // threshold 1e-60, gate variance 0.001
  REQUIRE(options.gate_adaptation == GateAdaptation::fixed);  // the default
  const SineRun fixed = run_sine(options);
  // literal: (4.2)–(4.3) and the split test measured with the widened Σ_j
  options.gate_adaptation = GateAdaptation::full;
  options.split_covariance = SplitCovariance::gate;
  const SineRun full = run_sine(options);
  // full gates but the split test at the creation width: the widening no longer suppresses splits
  options.split_covariance = SplitCovariance::initial;
  const SineRun full_initial = run_sine(options);
  MESSAGE("experts at 1e-60: fixed ", fixed.mean_size, " [", fixed.min_size, ", ", fixed.max_size, "], full + gate ",
          full.mean_size, " [", full.min_size, ", ", full.max_size, "], full + initial ", full_initial.mean_size);
  CHECK(full_initial.mean_size > 0.9 * fixed.mean_size);
  // docs/design.md §3: shuffled fixed-width gates ≈ 20 at 1e-60; the thesis reports 25; literal 5–8.
  CHECK(fixed.mean_size >= 16.0);
  CHECK(fixed.mean_size <= 30.0);
  CHECK(fixed.min_size >= 14);
  CHECK(full.mean_size < 12.0);
  CHECK(full.mean_size < 0.6 * fixed.mean_size);
  // and the widened gates fit worse
  CHECK(fixed.mean_rmse < 0.15);
  CHECK(full.mean_rmse > 2.0 * fixed.mean_rmse);
}

TEST_CASE("pitfall gate widening across days: the split test at the creation width keeps adding experts") {
  // Wake-sleep over 10 contiguous days (56 points each, sorted along x); the night's EM widens the
  // gates, and measured with the widened Σ_j they "cover" the next day's region under 1e-60.
  const Data test = sine_test();
  auto run = [&](SplitCovariance split) {
    double size = 0.0;
    double error = 0.0;
    const int trials = 10;
    for (int s = 1; s <= trials; ++s) {
      const Data all = sine_train(static_cast<std::uint64_t>(s));
      std::vector<int> order(static_cast<std::size_t>(all.size()));
      for (int i = 0; i < all.size(); ++i) order[static_cast<std::size_t>(i)] = i;
      std::sort(order.begin(), order.end(), [&](int a, int b) { return all.inputs(a, 0) < all.inputs(b, 0); });
      LearnerOptions options;
      options.online.split_covariance = split;
      WakeSleepLearner learner(options, 1, 1, static_cast<std::uint64_t>(s), &test, nullptr);
      for (int day = 0; day < 10; ++day) {
        Data d{Matrix(56, 1), Matrix(56, 1)};
        for (int i = 0; i < 56; ++i) {
          d.inputs(i, 0) = all.inputs(order[static_cast<std::size_t>(day * 56 + i)], 0);
          d.targets(i, 0) = all.targets(order[static_cast<std::size_t>(day * 56 + i)], 0);
        }
        learner.learn_day(d);
      }
      size += learner.model().size() / static_cast<double>(trials);
      error += rmse(learner.model(), test) / trials;
    }
    return std::make_pair(size, error);
  };
  REQUIRE(OnlineOptions{}.split_covariance == SplitCovariance::initial);  // the default
  const auto initial = run(SplitCovariance::initial);
  const auto gate = run(SplitCovariance::gate);
  MESSAGE("10 contiguous days: initial ", initial.first, " experts, RMSE ", initial.second, "; gate ", gate.first,
          " experts, RMSE ", gate.second);
  CHECK(initial.first > gate.first + 2.0);
  CHECK(initial.second < gate.second);
}

TEST_CASE("pitfall dead experts: a random new expert gives a much worse fit than one predicting its own point") {
  OnlineOptions options;
  REQUIRE(options.new_expert == NewExpert::own_point);  // the default
  const SineRun own = run_sine(options);
  options.new_expert = NewExpert::random;
  const SineRun random = run_sine(options);
  MESSAGE("mean test RMSE: own_point ", own.mean_rmse, ", random ", random.mean_rmse);
  CHECK(own.mean_rmse < 0.15);          // near the noise floor of one pass (§3: 0.07–0.12)
  CHECK(random.mean_rmse > 1.0);        // §3: "RMSEs of 2 and more"
  CHECK(random.mean_rmse > 5.0 * own.mean_rmse);
}

TEST_CASE("pitfall RLS windup: a weakly active expert's P stays bounded with weighted forgetting") {
  // Two experts with the same gate and the same exact prediction: h_B = α_B = 1e-3 is a fixed
  // point of (4.1), so expert B is updated with weight 1e-3 at every one of 3000 samples at x = 5.
  const double p_init = 200.0;
  const int steps = 3000;
  auto run = [&](Forgetting forgetting, double& trace_b, bool& beta_finite) {
    OnlineOptions options;
    options.forgetting = forgetting;
    options.p_init = p_init;
    OnlineLearner learner(options);
    Model model(1, 1);
    Rng rng(1);
    Vector x(1);
    x << 5.0;
    Vector y(1);
    y << std::sin(5.0);
    learner.add_expert(model, x, y, rng);
    learner.add_expert(model, x, y, rng);
    model.expert(0).alpha = 1.0 - 1e-3;
    model.expert(1).alpha = 1e-3;
    for (int i = 0; i < steps; ++i) learner.update(model, x, y);
    CHECK(model.expert(1).alpha == doctest::Approx(1e-3).epsilon(1e-6));
    trace_b = model.expert(1).rls_p.trace();
    beta_finite = model.expert(1).beta.allFinite();
  };
  double weighted_trace = 0.0;
  double literal_trace = 0.0;
  bool weighted_finite = false;
  bool literal_finite = true;
  run(Forgetting::weighted, weighted_trace, weighted_finite);
  run(Forgetting::literal, literal_trace, literal_finite);
  MESSAGE("tr P_B after ", steps, " steps: weighted ", weighted_trace, ", literal ", literal_trace);
  // weighted: λ_eff = 1 − 0.05·1e-3, so P grows at most by λ_eff^−3000 ≈ 1.16 in the unexcited direction.
  CHECK(weighted_trace <= 1.5 * 2.0 * p_init);
  CHECK(weighted_finite);
  // literal: P is multiplied by 1/0.95 every step in the unexcited direction.
  CHECK(literal_trace > 1e6 * p_init);
}

TEST_CASE("pitfall RLS windup: after the windup one sample throws β far off only with literal forgetting") {
  // rls_update as the online learner calls it: 3000 weak (w = 1e-3) noisy samples at x = 5, then one
  // full-weight sample nearby at x = 5.05 with a 0.3 error.
  auto run = [](bool weighted, int steps) {
    Matrix beta = Matrix::Zero(2, 1);
    Matrix p = 200.0 * Matrix::Identity(2, 2);
    Rng rng(3);
    Vector xt(2);
    xt << 5.0, 1.0;
    Vector y(1);
    for (int i = 0; i < steps; ++i) {
      y << std::sin(5.0) + 0.3 * rng.normal();
      rls_update(beta, p, xt, y, 1e-3, effective_forgetting(0.95, 1e-3, weighted));
    }
    xt << 5.05, 1.0;
    y << std::sin(5.05) + 0.3;
    rls_update(beta, p, xt, y, 1.0, effective_forgetting(0.95, 1.0, weighted));
    return beta;
  };
  for (const int steps : {300, 3000}) {
    CAPTURE(steps);
    const Matrix weighted = run(true, steps);
    const Matrix literal = run(false, steps);
    MESSAGE(steps, " steps, β after the sample: weighted [", weighted(0, 0), ", ", weighted(1, 0), "], literal [",
            literal(0, 0), ", ", literal(1, 0), "]");
    CHECK(weighted.allFinite());
    CHECK(weighted.cwiseAbs().maxCoeff() < 2.0);
    CHECK_FALSE(literal.cwiseAbs().maxCoeff() < 2.0);  // far off (or not even finite)
  }
}
