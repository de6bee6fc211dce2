// NREM 1–2, pruning (docs/design.md §4 step 1): the thesis' `swa` rule and the default `protected`.
#include <doctest/doctest.h>

#include <cmath>

#include "core/learner.hpp"
#include "core/pruning.hpp"
#include "core/sine_fixture.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

Expert line_expert(double alpha, double mean, double var, double slope, double bias, double age) {
  Expert e;
  e.alpha = alpha;
  e.gate = Gaussian(Vector::Constant(1, mean), Matrix::Constant(1, 1, var));
  e.beta = Matrix(2, 1);
  e.beta << slope, bias;
  e.variance = 0.1;
  e.rls_p = Matrix::Identity(2, 2);
  e.age = age;
  return e;
}

/// Today's data: y = 1 on x ∈ [0, 2].
Data flat_today(int n = 50) {
  Data data{Matrix(n, 1), Matrix::Ones(n, 1)};
  for (int i = 0; i < n; ++i) data.inputs(i, 0) = 2.0 * i / (n - 1.0);
  return data;
}

/// 0: covers today's data and predicts it;  1: covers it but predicts y = −3 (no responsibility);
/// 2: far away (x = 20), old, never reached today.
Model three_experts() {
  Model model(1, 1);
  model.add_expert(line_expert(0.3, 1.0, 1.0, 0.0, 1.0, 1.0));
  model.add_expert(line_expert(0.3, 1.0, 1.0, 0.0, -3.0, 1.0));
  model.add_expert(line_expert(0.4, 20.0, 1.0, 0.0, 5.0, 3.0));
  return model;
}

}  // namespace

TEST_CASE("today's statistics of the three experts") {
  const Model model = three_experts();
  const Data today = flat_today();
  const Vector coverage = gate_coverage(model, today);
  const Vector zeta = normalise_activity(responsibility_mass(model, today));
  MESSAGE("coverage ", coverage.transpose(), ", ζ ", zeta.transpose());
  CHECK(coverage(0) == doctest::Approx(25.0).epsilon(1e-6));  // two identical gates split the day
  CHECK(coverage(1) == doctest::Approx(25.0).epsilon(1e-6));
  CHECK(coverage(2) < 1e-30);
  CHECK(zeta(0) == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(zeta(1) < 1e-6);
  CHECK(zeta(2) < 1e-30);
  CHECK(coverage.sum() == doctest::Approx(50.0).epsilon(1e-12));
}

TEST_CASE("protected: keeps an expert today's data never reached, prunes a covered low-ζ expert") {
  Model model = three_experts();
  const Data today = flat_today();
  Vector zeta = normalise_activity(responsibility_mass(model, today));
  PruningOptions options;
  REQUIRE(options.rule == PruneRule::protected_);  // the default
  const auto flags = experts_to_prune(model, zeta, today, options);
  CHECK_FALSE(flags[0]);
  CHECK(flags[1]);
  CHECK_FALSE(flags[2]);  // ζ = 0 but protected: its region got no data today
  const double alpha0 = model.expert(0).alpha;
  const double alpha2 = model.expert(2).alpha;
  CHECK(prune(model, zeta, today, options) == 1);
  REQUIRE(model.size() == 2);
  CHECK(model.expert(0).gate.mean()(0) == 1.0);
  CHECK(model.expert(1).gate.mean()(0) == 20.0);
  // α renormalised over the survivors, ratios kept
  CHECK(model.expert(0).alpha + model.expert(1).alpha == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(model.expert(0).alpha / model.expert(1).alpha == doctest::Approx(alpha0 / alpha2).epsilon(1e-12));
  // ζ restricted to the survivors and renormalised
  REQUIRE(zeta.size() == 2);
  CHECK(zeta.sum() == doctest::Approx(1.0).epsilon(1e-15));
}

TEST_CASE("swa: prunes every expert with ζ_k / t_k² under the threshold, used today or not") {
  Model model = three_experts();
  const Data today = flat_today();
  Vector zeta = normalise_activity(responsibility_mass(model, today));
  PruningOptions options;
  options.rule = PruneRule::swa;
  const auto flags = experts_to_prune(model, zeta, today, options);
  CHECK_FALSE(flags[0]);
  CHECK(flags[1]);
  CHECK(flags[2]);  // the old, unused expert goes
  CHECK(prune(model, zeta, today, options) == 2);
  REQUIRE(model.size() == 1);
  CHECK(model.expert(0).alpha == doctest::Approx(1.0).epsilon(1e-15));
}

TEST_CASE("swa divides by the age squared; protected does not") {
  Model model(1, 1);
  model.add_expert(line_expert(0.5, 1.0, 1.0, 0.0, 1.0, 1.0));
  model.add_expert(line_expert(0.5, 1.2, 1.0, 0.0, 1.0, 4.0));
  const Data today = flat_today();
  Vector zeta(2);
  zeta << 1.0 - 5e-6, 5e-6;  // 5e-6 ≥ 1e-6, but 5e-6 / 16 < 1e-6
  PruningOptions swa;
  swa.rule = PruneRule::swa;
  CHECK(experts_to_prune(model, zeta, today, swa)[1]);
  swa.threshold = 1e-7;  // 5e-6/16 = 3.1e-7 ≥ 1e-7
  CHECK_FALSE(experts_to_prune(model, zeta, today, swa)[1]);
  PruningOptions prot;
  CHECK_FALSE(experts_to_prune(model, zeta, today, prot)[1]);
  zeta << 1.0 - 5e-7, 5e-7;
  CHECK(experts_to_prune(model, zeta, today, prot)[1]);
}

TEST_CASE("never the last expert: the most active one stays") {
  Model model(1, 1);
  model.add_expert(line_expert(0.2, 1.0, 1.0, 0.0, 1.0, 1.0));
  model.add_expert(line_expert(0.5, 1.1, 1.0, 0.0, 1.0, 1.0));
  model.add_expert(line_expert(0.3, 0.9, 1.0, 0.0, 1.0, 1.0));
  const Data today = flat_today();
  for (const PruneRule rule : {PruneRule::swa, PruneRule::protected_}) {
    Model m = model;
    PruningOptions options;
    options.rule = rule;
    options.threshold = 1.0;  // everything is under it
    Vector zeta(3);
    zeta << 0.2, 0.45, 0.35;
    CHECK(prune(m, zeta, today, options) == 2);
    REQUIRE(m.size() == 1);
    CHECK(m.expert(0).gate.mean()(0) == 1.1);
    CHECK(m.expert(0).alpha == doctest::Approx(1.0).epsilon(1e-15));
    CHECK(zeta.size() == 1);
    CHECK(zeta(0) == doctest::Approx(1.0).epsilon(1e-15));
  }
  // a single expert is never removed
  Model one(1, 1);
  one.add_expert(line_expert(1.0, 1.0, 1.0, 0.0, 1.0, 9.0));
  Vector zeta = Vector::Zero(1);
  PruningOptions options;
  options.rule = PruneRule::swa;
  CHECK(prune(one, zeta, today, options) == 0);
  CHECK(one.size() == 1);
}

TEST_CASE("normalise_activity") {
  Vector z(3);
  z << 2.0, 6.0, 0.0;
  const Vector n = normalise_activity(z);
  CHECK(n(0) == doctest::Approx(0.25).epsilon(1e-15));
  CHECK(n(1) == doctest::Approx(0.75).epsilon(1e-15));
  CHECK(n(2) == 0.0);
  const Vector u = normalise_activity(Vector::Zero(4));
  CHECK(u == Vector::Constant(4, 0.25));
}

TEST_CASE("over two contiguous days, swa forgets day 1's experts and protected keeps them") {
  const Data all = sine_train(3);
  std::vector<int> first;
  std::vector<int> second;
  for (int i = 0; i < all.size(); ++i) (all.inputs(i, 0) < 7.0 ? first : second).push_back(i);
  auto pick = [&](const std::vector<int>& rows) {
    Data d{Matrix(static_cast<Eigen::Index>(rows.size()), 1), Matrix(static_cast<Eigen::Index>(rows.size()), 1)};
    for (std::size_t r = 0; r < rows.size(); ++r) {
      d.inputs.row(static_cast<Eigen::Index>(r)) = all.inputs.row(rows[r]);
      d.targets.row(static_cast<Eigen::Index>(r)) = all.targets.row(rows[r]);
    }
    return d;
  };
  const Data day1 = pick(first);
  const Data day2 = pick(second);
  auto count_below = [](const Model& m, double x) {
    int c = 0;
    for (const auto& e : m.experts()) c += e.gate.mean()(0) < x ? 1 : 0;
    return c;
  };
  int kept[2] = {0, 0};
  int after_day1[2] = {0, 0};
  for (const PruneRule rule : {PruneRule::swa, PruneRule::protected_}) {
    LearnerOptions options;
    options.pruning.rule = rule;
    options.validation.enabled = false;  // judge the pruning alone
    WakeSleepLearner learner(options, 1, 1, 3);
    learner.learn_day(day1);
    const int r = rule == PruneRule::swa ? 0 : 1;
    after_day1[r] = count_below(learner.model(), 6.5);
    learner.learn_day(day2);
    kept[r] = count_below(learner.model(), 6.5);
  }
  MESSAGE("experts with μ < 6.5 after day 1 / day 2: swa ", after_day1[0], " / ", kept[0], ", protected ",
          after_day1[1], " / ", kept[1]);
  CHECK(after_day1[0] >= 5);
  CHECK(kept[0] == 0);
  CHECK(after_day1[1] >= 5);
  CHECK(kept[1] == after_day1[1]);
}
