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
  const Expert a = expert_at(0.0, 0.0, 0.0), b = expert_at(2.0, 0.0, 0.0);  // lines not yet fitted
  const ExpertStatistics left = statistics(0.0, kLine, 1), right = statistics(2.0, kLine, 2);
  CHECK(merge_gain(a, b, left, right, pooled(left, right), 0.2) > 0.0);
  const ExpertStatistics kink_left = statistics(0.0, kKink, 1), kink_right = statistics(2.0, kKink, 2);
  CHECK(merge_gain(a, b, kink_left, kink_right, pooled(kink_left, kink_right), 0.2) < 0.0);
}

TEST_CASE("the test does not depend on the output units, and a higher level merges less") {
  const auto bend = [](double x) { return 2.0 * x + 0.04 * x * x; };  // nearly one line
  const ExpertStatistics a = statistics(0.0, bend, 3), b = statistics(2.0, bend, 4);
  const ExpertStatistics a_big = statistics(0.0, bend, 3, 1024.0), b_big = statistics(2.0, bend, 4, 1024.0);
  const Expert ea = expert_at(0.0, 0.0, 0.0), eb = expert_at(2.0, 0.0, 0.0);
  const auto gain = [&](const ExpertStatistics& sa, const ExpertStatistics& sb, double level) {
    return merge_gain(ea, eb, sa, sb, pooled(sa, sb), level);
  };
  for (const double level : {0.01, 0.05, 0.2, 0.9}) {
    CAPTURE(level);
    CHECK(gain(a_big, b_big, level) == doctest::Approx(gain(a, b, level)).epsilon(1e-9));
  }
  // q falls as the level rises: the same pair needs a smaller statistic to merge.
  CHECK(gain(a, b, 0.01) > gain(a, b, 0.2));
  CHECK(gain(a, b, 0.2) > gain(a, b, 0.9));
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
  CHECK(merge_gain(expert_at(0.0, 2.0, -1.0), expert_at(2.0, 2.0, -1.0), left, weak,
                   pooled(left, statistics(2.0, kLine, 2)), 0.2) > 0.0);  // the test alone would merge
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

namespace {

/// An expert with gate N((centre, 0), 0.25·I) on two inputs and β = [s₁; s₂; intercept].
Expert expert_2d(double centre, double slope1, double slope2, double intercept) {
  Expert e;
  e.alpha = 0.5;
  e.gate = Gaussian((Vector(2) << centre, 0.0).finished(), 0.25 * Matrix::Identity(2, 2));
  e.beta = (Matrix(3, 1) << slope1, slope2, intercept).finished();
  e.variance = 0.1;
  e.rls_p = 10.0 * Matrix::Identity(3, 3);
  return e;
}

/// 40 points of a day's trajectory through the expert at `centre`: x₁ = centre ± 1 (uniform), x₂ within
/// 10⁻⁵ of `across`, y = f(x₁, x₂) + 0.05·noise, every weight 1.
template <class F>
ExpertStatistics trajectory_statistics(double centre, double across, F f, std::uint64_t seed) {
  Rng rng(seed);
  Data data{Matrix(40, 2), Matrix(40, 1)};
  for (int i = 0; i < 40; ++i) {
    data.inputs(i, 0) = centre + rng.uniform(-1.0, 1.0);
    data.inputs(i, 1) = across + 1e-5 * rng.normal();
    data.targets(i, 0) = f(data.inputs(i, 0), data.inputs(i, 1)) + 0.05 * rng.normal();
  }
  Model one(2, 1);
  one.add_expert(expert_2d(centre, 0.0, 0.0, 0.0));
  return streamed_statistics(one, data, Weights::gating).front();
}

/// Σ h ‖y − β̂ᵀz‖² of the least squares line of `s`.
double least_squares_residual(const ExpertStatistics& s) {
  return s.target_energy - (solve_spd(s.gram, s.cross).transpose() * s.cross).trace();
}

}  // namespace

TEST_CASE("a merged line keeps the pair's slopes across the directions a day's trajectory leaves open") {
  // Both experts learned earlier that y rises by 1 per unit of x₂; today's points run along x₂ ≈ 0.
  const auto plane = [](double x1, double x2) { return 2.0 * x1 + x2 - 1.0; };
  const Expert a = expert_2d(0.0, 2.0, 1.0, -1.0), b = expert_2d(2.0, 2.0, 1.0, -1.0);
  const ExpertStatistics sa = trajectory_statistics(0.0, 0.0, plane, 21), sb = trajectory_statistics(2.0, 0.0, plane, 22);
  // Least squares on the pair's points sets the slope across from the noise (the hazard, not the answer):
  const Matrix least_squares = beta_from_centred(solve_spd(sum(sa, sb).gram, sum(sa, sb).cross), sa.centre);
  CHECK(std::abs(least_squares(1, 0) - 1.0) > 1.0);
  const Expert m = merged_expert(a, b, sa, sb, RlsCentre::origin);
  CHECK(m.beta(0, 0) == doctest::Approx(2.0).epsilon(0.01));   // along the trajectory: today's points
  CHECK(m.beta(1, 0) == doctest::Approx(1.0).epsilon(1e-3));   // across it: the pair's own slope, kept
  CHECK(m.beta(2, 0) == doctest::Approx(-1.0).epsilon(0.02));
  // A gate width (0.5) across the trajectory the merged expert still predicts the plane.
  const Vector far = (Vector(3) << 1.0, 0.5, 1.0).finished();
  CHECK((m.beta.transpose() * far)(0) == doctest::Approx(plane(1.0, 0.5)).epsilon(0.02));
}

TEST_CASE("a pair that one line explains only through a direction its points leave open does not merge") {
  // Two parallel trajectories 0.01 apart across x₂ with outputs 6 apart: a least squares line explains
  // both with a slope of 600 across them, which no point checks a gate width (0.5) away.
  const auto lower = [](double x1, double) { return 2.0 * x1 - 1.0; };
  const auto upper = [](double x1, double) { return 2.0 * x1 + 5.0; };
  const Expert a = expert_2d(0.0, 2.0, 0.0, -1.0), b = expert_2d(2.0, 2.0, 0.0, 5.0);
  const ExpertStatistics sa = trajectory_statistics(0.0, 0.0, lower, 31), sb = trajectory_statistics(2.0, 0.01, upper, 32);
  const double own = least_squares_residual(sa) + least_squares_residual(sb);
  const double pooled_variance = own / (sa.weight + sb.weight);
  // Chow's statistic with the least squares line of both is that of one line for both: it would merge.
  CHECK((least_squares_residual(sum(sa, sb)) - own) / pooled_variance < 4.0);
  CHECK(merge_gain(a, b, sa, sb, pooled_variance, 0.2) < -1e4);  // with the line the merged expert would take
  Model model(2, 1);
  model.add_expert(a);
  model.add_expert(b);
  model.normalise_priors();
  Vector zeta = Vector::Constant(2, 0.5);
  CHECK(merge_experts(model, zeta, {sa, sb}, 0.2) == 0);
  CHECK(model.size() == 2);
}
