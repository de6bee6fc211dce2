// Merging at night (core/merging.hpp): one line where one explains two regions, two where it cannot; the
// merged expert; what a round of merging does to the model and ζ; the test's level and units.
#include <doctest/doctest.h>

#include <cmath>

#include "core/em.hpp"
#include "core/linalg.hpp"
#include "core/merging.hpp"
#include "core/rng.hpp"

using namespace wsmoe;

namespace {

/// An expert with gate N(centre, 0.25·I) on one input, β = [slope; intercept], evidence none.
Expert expert_at(double centre, double slope, double intercept) {
  Expert e;
  e.alpha = 0.5;
  e.gate = Gaussian(Vector::Constant(1, centre), 0.25 * Matrix::Identity(1, 1));
  e.beta = (Matrix(2, 1) << slope, intercept).finished();
  e.variance = 0.1;
  e.rls_p = 10.0 * Matrix::Identity(2, 2);
  return e;
}

/// The statistics of 40 points around `centre` (uniform ±1) of y = f(x) + 0.05·noise, every weight 1.
template <class F>
ExpertStatistics statistics(double centre, F f, std::uint64_t seed, double output_scale = 1.0) {
  Rng rng(seed);
  Data data{Matrix(40, 1), Matrix(40, 1)};
  for (int i = 0; i < 40; ++i) {
    const double x = centre + rng.uniform(-1.0, 1.0);
    data.inputs(i, 0) = x;
    data.targets(i, 0) = output_scale * (f(x) + 0.05 * rng.normal());
  }
  Model one(1, 1);
  one.add_expert(expert_at(centre, 0.0, 0.0));
  return streamed_statistics(one, data, Weights::gating).front();  // one expert: every weight is 1
}

/// The pooled residual variance of two experts' lines, as merge_experts computes it.
double pooled(const ExpertStatistics& a, const ExpertStatistics& b) {
  double residual = 0.0;
  for (const ExpertStatistics* s : {&a, &b}) {
    const Matrix beta = solve_spd(s->gram, s->cross);
    residual += s->target_energy - (beta.transpose() * s->cross).trace();
  }
  return residual / (a.weight + b.weight);
}

const auto kLine = [](double x) { return 2.0 * x - 1.0; };
const auto kKink = [](double x) { return std::abs(x - 1.0) * 3.0; };  // two lines meeting at x = 1

}  // namespace

TEST_CASE("two neighbours on one line merge; two on a kink do not") {
  const ExpertStatistics left = statistics(0.0, kLine, 1), right = statistics(2.0, kLine, 2);
  CHECK(merge_gain(left, right, pooled(left, right), 0.2) > 0.0);
  const ExpertStatistics kink_left = statistics(0.0, kKink, 1), kink_right = statistics(2.0, kKink, 2);
  CHECK(merge_gain(kink_left, kink_right, pooled(kink_left, kink_right), 0.2) < 0.0);
}

TEST_CASE("the test does not depend on the output units, and a higher level merges less") {
  const auto bend = [](double x) { return 2.0 * x + 0.04 * x * x; };  // nearly one line
  const ExpertStatistics a = statistics(0.0, bend, 3), b = statistics(2.0, bend, 4);
  const ExpertStatistics a_big = statistics(0.0, bend, 3, 1024.0), b_big = statistics(2.0, bend, 4, 1024.0);
  for (const double level : {0.01, 0.05, 0.2, 0.9}) {
    CAPTURE(level);
    CHECK(merge_gain(a_big, b_big, pooled(a_big, b_big), level) ==
          doctest::Approx(merge_gain(a, b, pooled(a, b), level)).epsilon(1e-9));
  }
  // q falls as the level rises: the same pair needs a smaller statistic to merge.
  CHECK(merge_gain(a, b, pooled(a, b), 0.01) > merge_gain(a, b, pooled(a, b), 0.2));
  CHECK(merge_gain(a, b, pooled(a, b), 0.2) > merge_gain(a, b, pooled(a, b), 0.9));
}

TEST_CASE("the merged expert: the moment-matched gate, summed priors and evidence, the line of both") {
  Expert a = expert_at(0.0, 2.0, -1.0), b = expert_at(2.0, 2.0, -1.0);
  a.alpha = 0.3, b.alpha = 0.2, a.age = 4.0, b.age = 2.0, a.swa = 1.5, b.swa = 0.5;
  const ExpertStatistics sa = statistics(0.0, kLine, 5), sb = statistics(2.0, kLine, 6);
  a.evidence = sa;
  const Expert m = merged_expert(a, b, sa, sb, RlsCentre::origin);
  CHECK(m.alpha == doctest::Approx(0.5));
  CHECK(m.gate.mean()(0) == doctest::Approx(1.0));  // equal weights: halfway
  CHECK(m.gate.covariance()(0, 0) == doctest::Approx(0.25 + 1.0));  // Σ_i + (μ_i − μ)² averaged
  CHECK(m.beta(0, 0) == doctest::Approx(2.0).epsilon(0.02));  // the line both regions lie on
  CHECK(m.beta(1, 0) == doctest::Approx(-1.0).epsilon(0.02));
  CHECK(m.age == 4.0);
  CHECK(m.swa == 2.0);
  CHECK(m.evidence.weight == sa.weight);  // what a remembered; b remembered nothing
  CHECK(m.rls_p.isApprox(5.0 * Matrix::Identity(2, 2), 1e-12));  // (P_a⁻¹ + P_b⁻¹)⁻¹
}

TEST_CASE("a round of merging: pairs merge once, ζ follows, an expert without statistics stays") {
  Model model(1, 1);
  std::vector<ExpertStatistics> stats;
  for (int k = 0; k < 4; ++k) {  // four experts along one line
    model.add_expert(expert_at(2.0 * k, 2.0, -1.0));
    stats.push_back(statistics(2.0 * k, kLine, 10 + k));
  }
  model.add_expert(expert_at(9.0, 0.0, 0.0));  // one that no point reaches and that remembers nothing
  stats.push_back(ExpertStatistics{});
  model.normalise_priors();
  Vector zeta = Vector::Constant(5, 0.2);
  const int removed = merge_experts(model, zeta, stats, 0.2);
  CHECK(removed == 2);  // each expert merges at most once per round: 4 → 2, the fifth kept
  REQUIRE(model.size() == 3);
  CHECK(zeta.size() == 3);
  CHECK(zeta.sum() == doctest::Approx(1.0));
  CHECK(model.expert(2).gate.mean()(0) == 9.0);
  double alpha = 0.0;
  for (const Expert& e : model.experts()) alpha += e.alpha;
  CHECK(alpha == doctest::Approx(1.0));
}

TEST_CASE("an expert whose statistics cannot determine its own line (fewer than D + 1 points) is not merged") {
  // Two neighbours on one line; the second's statistics weigh 1.5 points, fewer than its line's 2 parameters.
  const ExpertStatistics left = statistics(0.0, kLine, 1);
  const ExpertStatistics weak = scaled(statistics(2.0, kLine, 2), 1.5 / 40.0);
  REQUIRE(weak.weight == doctest::Approx(1.5));
  CHECK(merge_gain(left, weak, pooled(left, statistics(2.0, kLine, 2)), 0.2) > 0.0);  // the test alone would merge
  Model model(1, 1);
  model.add_expert(expert_at(0.0, 2.0, -1.0));
  model.add_expert(expert_at(2.0, 2.0, -1.0));
  model.normalise_priors();
  Vector zeta = Vector::Constant(2, 0.5);
  CHECK(merge_experts(model, zeta, {left, weak}, 0.2) == 0);
  CHECK(model.size() == 2);
  // With the weight of 40 points the same pair merges.
  CHECK(merge_experts(model, zeta, {left, statistics(2.0, kLine, 2)}, 0.2) == 1);
}
