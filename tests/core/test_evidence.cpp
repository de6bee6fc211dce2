// Evidence that remembers (core/evidence.hpp): the statistics algebra is exact, a night that remembers
// is incremental EM (for one expert, EM on every day's points at once), the decay, and what the learner keeps.
#include <doctest/doctest.h>

#include "core/em.hpp"
#include "core/evidence.hpp"
#include "core/learner.hpp"
#include "core/rng.hpp"

using namespace wsmoe;

namespace {

/// `n` points of y = [2 x1 − x2 + 1 + noise, x1 x2] around `centre`, from seed `seed`.
Data points(int n, const Vector& centre, std::uint64_t seed) {
  Rng rng(seed);
  Data data{Matrix(n, 2), Matrix(n, 2)};
  for (int i = 0; i < n; ++i) {
    const double x1 = centre(0) + rng.normal(), x2 = centre(1) + 0.5 * rng.normal();
    data.inputs.row(i) << x1, x2;
    data.targets.row(i) << 2.0 * x1 - x2 + 1.0 + 0.1 * rng.normal(), x1 * x2;
  }
  return data;
}

Data concatenated(const Data& a, const Data& b) {
  Data out{Matrix(a.size() + b.size(), a.input_dim()), Matrix(a.size() + b.size(), a.output_dim())};
  out.inputs << a.inputs, b.inputs;
  out.targets << a.targets, b.targets;
  return out;
}

/// A model of one expert with its gate at `mean`: every point's responsibility is 1, so its statistics
/// are the plain sums of the points and EM's responsibilities never change.
Model one_expert(const Vector& mean) {
  Model model(2, 2);
  Expert e;
  e.gate = Gaussian(mean, Matrix::Identity(2, 2));
  e.beta = Matrix::Zero(3, 2);
  e.variance = 0.5;
  e.rls_p = Matrix::Identity(3, 3);
  model.add_expert(e);
  return model;
}

/// The largest entry of |a − b| relative to the largest of |b|.
double relative_difference(const Matrix& a, const Matrix& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

const Vector kLeft = Vector::Zero(2);
const Vector kRight = (Vector(2) << 6.0, -3.0).finished();

}  // namespace

TEST_CASE("statistics recentred and summed are those of the points together, without the points") {
  const Data a = points(30, kLeft, 1), b = points(20, kRight, 2);
  const ExpertStatistics sa = streamed_statistics(one_expert(kLeft), a, Weights::gating).front();
  const ExpertStatistics sb = streamed_statistics(one_expert(kRight), b, Weights::gating).front();
  const ExpertStatistics together = streamed_statistics(one_expert(kLeft), concatenated(a, b), Weights::gating).front();
  const ExpertStatistics summed = sum(sa, sb);  // in sa's centre
  CHECK(summed.centre == kLeft);
  CHECK(summed.weight == doctest::Approx(50.0).epsilon(1e-12));
  CHECK(relative_difference(summed.gram, together.gram) < 1e-12);    // round-off of 50 sums
  CHECK(relative_difference(summed.cross, together.cross) < 1e-12);
  CHECK(summed.target_energy == doctest::Approx(together.target_energy).epsilon(1e-12));

  const ExpertStatistics moved = recentred(sa, kRight);
  CHECK(moved.centre == kRight);
  CHECK(weighted_mean(moved).isApprox(weighted_mean(sa), 1e-12));
  CHECK(weighted_scatter(moved).isApprox(weighted_scatter(sa), 1e-10));
  CHECK(sum(ExpertStatistics{}, sb).gram == sb.gram);  // an empty memory adds nothing
  CHECK(sum(sb, ExpertStatistics{}).gram == sb.gram);
  CHECK(scaled(ExpertStatistics{}, 0.5).empty());
}

TEST_CASE("a night that remembers is incremental EM: one expert ends as EM on both days' points") {
  const Data day1 = points(40, kLeft, 3), day2 = points(25, kRight, 4);
  Model remembering = one_expert(kLeft);
  MStepOptions options;
  options.remembered_evidence = true;
  em_iteration(remembering, day1, options);  // night 1: nothing remembered yet
  remember_evidence(remembering, day1, 1.0);
  CHECK(remembering.expert(0).evidence.weight == doctest::Approx(40.0).epsilon(1e-12));
  em_iteration(remembering, day2, options);  // night 2: day 2's points and day 1's evidence

  Model batch = one_expert(kLeft);
  em_iteration(batch, concatenated(day1, day2), MStepOptions{});
  const Expert& r = remembering.expert(0);
  const Expert& e = batch.expert(0);
  CHECK(r.gate.mean().isApprox(e.gate.mean(), 1e-10));
  CHECK(r.gate.covariance().isApprox(e.gate.covariance(), 1e-10));
  CHECK(r.beta.isApprox(e.beta, 1e-10));

  Model forgetting = one_expert(kLeft);  // the thesis' night: day 2's points alone
  em_iteration(forgetting, day1, MStepOptions{});
  em_iteration(forgetting, day2, MStepOptions{});
  CHECK_FALSE(forgetting.expert(0).beta.isApprox(e.beta, 1e-3));
}

TEST_CASE("remembered evidence decays by the factor per night") {
  const Data day1 = points(40, kLeft, 5), day2 = points(10, kLeft, 6);
  Model model = one_expert(kLeft);
  remember_evidence(model, day1, 0.5);
  remember_evidence(model, day2, 0.5);
  CHECK(model.expert(0).evidence.weight == doctest::Approx(0.5 * 40.0 + 10.0).epsilon(1e-12));
}

TEST_CASE("the learner remembers each night's evidence, but not with archiving, which keeps the points") {
  LearnerOptions options;
  options.optimization.evidence = Evidence::remembered;
  options.validation.data = ValidationData::day;
  const Data day1 = points(60, kLeft, 7), day2 = points(60, kRight, 8);
  WakeSleepLearner learner(options, 2, 2, 11);
  learner.learn_day(day1);
  double remembered = 0.0;
  for (const Expert& e : learner.model().experts()) remembered += e.evidence.weight;
  CHECK(remembered == doctest::Approx(60.0).epsilon(1e-9));  // responsibilities sum to 1 per point
  learner.learn_day(day2);
  remembered = 0.0;
  for (const Expert& e : learner.model().experts()) remembered += e.evidence.weight;
  CHECK(remembered <= 120.0 + 1e-9);  // pruned experts take theirs with them
  CHECK(remembered > 60.0);

  options.archiving = true;
  WakeSleepLearner archiving(options, 2, 2, 11);
  archiving.learn_day(day1);
  archiving.learn_day(day2);
  for (const Expert& e : archiving.model().experts()) CHECK(e.evidence.empty());
}
