// EM with KL trust regions (docs/design.md §4 step 2).
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "core/em.hpp"
#include "core/gaussian.hpp"
#include "core/learner.hpp"
#include "core/pruning.hpp"
#include "core/sine_fixture.hpp"
#include "core/trust_region.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

/// Sine samples on (lo, hi) of y = sin x + shift + noise.
Data shifted_sine(std::uint64_t seed, int n, double lo, double hi, double shift) {
  Rng rng(seed);
  Data data{Matrix(n, 1), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) {
    data.inputs(i, 0) = rng.uniform(lo, hi);
    data.targets(i, 0) = std::sin(data.inputs(i, 0)) + shift + std::sqrt(0.1) * rng.normal();
  }
  return data;
}

/// A model from one online day on (0, 7), with ages 1, 2, 3, 1, 2, 3, ...
Model day_model(std::uint64_t seed) {
  OnlineOptions options;
  Model model = online_pass(shifted_sine(seed, 280, 0.0, 7.0, 0.0), options, seed + 100);
  for (int j = 0; j < model.size(); ++j) model.expert(j).age = 1.0 + j % 3;
  return model;
}

/// One expert in 1-D: gate N(mean, gate_variance), β = 0 (predicts 0), σ² = variance.
Model flat_expert(double mean, double gate_variance, double variance) {
  Model model(1, 1);
  Expert e;
  e.alpha = 1.0;
  e.gate = Gaussian(Vector::Constant(1, mean), Matrix::Constant(1, 1, gate_variance));
  e.beta = Matrix::Zero(2, 1);
  e.variance = variance;
  e.rls_p = Matrix::Identity(2, 2);
  model.add_expert(e);
  return model;
}

struct KlPair {
  double gate;
  double expert;
};

KlPair kls(const Model& model, const Model& reference, int j, const Data& data) {
  const Vector centre = data.inputs.colwise().mean().transpose();
  const Matrix gram = input_gram(data, centre);
  const Expert& e = model.expert(j);
  const Expert& r = reference.expert(j);
  return {kl_divergence(r.gate, e.gate), expert_kl(e.beta, r.beta, r.variance, gram, centre, data.size())};
}

}  // namespace

TEST_CASE("every bounded M-step keeps each gate and each expert within ε_k of the reference") {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    Model model = day_model(seed);
    // Today: the same region, but the function moved up by 0.5, so EM wants to move every expert.
    const Data today = shifted_sine(seed + 50, 280, 0.0, 7.0, 0.5);
    const Vector zeta = normalise_activity(responsibility_mass(model, today));
    const TrustRegion region{model, trust_region_bounds(model, zeta, 0.5, true)};
    int active = 0;
    int gates_active = 0;
    double worst_ratio = 0.0;
    for (int i = 1; i <= 40; ++i) {
      bounded_em_iteration(model, today, region, 1e-8);
      for (int j = 0; j < model.size(); ++j) {
        CAPTURE(i);
        CAPTURE(j);
        const double eps = region.epsilon(j);
        const KlPair kl = kls(model, region.reference, j, today);
        CHECK(kl.gate <= eps * (1.0 + 1e-6));
        CHECK(kl.expert <= eps * (1.0 + 1e-6));
        worst_ratio = std::max({worst_ratio, kl.gate / eps, kl.expert / eps});
        if (i == 40 && kl.expert > 0.999 * eps) ++active;
        if (i == 40 && kl.gate > 0.999 * eps) ++gates_active;
      }
    }
    MESSAGE("seed ", seed, ": K ", model.size(), ", at their bound after 40 iterations: experts ", active,
            ", gates ", gates_active, "; largest KL/ε − 1 = ", worst_ratio - 1.0);
    CHECK(active >= 1);  // the bounds do bind: the test can fail
    CHECK(gates_active >= 1);
    CHECK(model.log_likelihood(today) > region.reference.log_likelihood(today));
  }
}

TEST_CASE("the optimisation phase measures every bound from the model as it began") {
  Model model = day_model(4);
  const Model reference = model;
  const Data today = shifted_sine(54, 280, 0.0, 7.0, 0.5);
  OptimizationOptions options;
  options.max_bound = 0.2;
  auto phase = make_optimization_phase(options, OnlineOptions{}.gate_variance);
  const Vector zeta = normalise_activity(responsibility_mass(model, today));
  const Vector eps = phase->bounds(model, zeta);
  REQUIRE(eps.size() == model.size());
  int calls = 0;
  phase->optimise(model, today, eps, [&](int i) { CHECK(i == ++calls); });
  CHECK(calls == options.iterations);
  for (int j = 0; j < model.size(); ++j) {
    const KlPair kl = kls(model, reference, j, today);
    CHECK(kl.gate <= eps(j) * (1.0 + 1e-6));
    CHECK(kl.expert <= eps(j) * (1.0 + 1e-6));
  }
}

/// Whether every expert of `a` has the same bits as `b`'s.
bool same_model(const Model& a, const Model& b) {
  if (a.size() != b.size()) return false;
  for (int j = 0; j < a.size(); ++j)
    if (!same_parameters(a.expert(j), b.expert(j))) return false;
  return true;
}

TEST_CASE("an iteration that changed nothing is a fixed point, and the phase stops computing there") {
  Model model = day_model(7);
  const Data today = shifted_sine(57, 280, 0.0, 7.0, 0.5);
  OptimizationOptions options;
  options.iterations = 400;
  auto phase = make_optimization_phase(options, OnlineOptions{}.gate_variance);
  // ε = 0 keeps every gate and expert; the priors (2.14) move until they reach a fixed point in doubles.
  const Vector eps = Vector::Zero(model.size());
  const TrustRegion region{model, eps, options.expert_kl};

  // Iterated by hand, every iteration computed.
  Model by_hand = model;
  int settled_at = 0;
  for (int i = 1; i <= options.iterations; ++i) {
    const Model before = by_hand;
    bool changed = false;
    bounded_em_iteration(by_hand, today, region, 1e-8, &changed);
    CHECK(changed == !same_model(before, by_hand));
    if (!changed && settled_at == 0) settled_at = i;
  }
  MESSAGE("the first iteration that changed nothing: ", settled_at, " of ", options.iterations);
  REQUIRE(settled_at > 1);  // the first iterations move the model, and the night does settle
  REQUIRE(settled_at < options.iterations);

  // The phase, which stops iterating once an iteration changed nothing: the same bits.
  Model by_phase = model;
  int calls = 0;
  phase->optimise(by_phase, today, eps, [&](int) { ++calls; });
  CHECK(calls == options.iterations);  // every iteration is still reported
  CHECK(same_model(by_phase, by_hand));
}

TEST_CASE("with bounded priors the experts today does not reach keep their α bitwise, and `changed` holds") {
  // Narrow gates (the thesis' 0.001) and today on a slab: the experts away from it get no weight, keep
  // their α exactly, and an iteration moving none of the experts it writes leaves the whole model as it was.
  Model model = day_model(8);
  const Data today = shifted_sine(58, 280, 3.0, 4.5, 0.3);
  const TrustRegion region{model, Vector::Constant(model.size(), 1e-2), ExpertKl::gate, false, true};
  const std::vector<ExpertStatistics> stats = streamed_statistics(model, today, Weights::joint);
  int unchanged = 0;
  for (int i = 1; i <= 200; ++i) {
    const Model before = model;
    bool changed = false;
    bounded_em_iteration(model, today, region, 1e-8, &changed);
    CHECK(changed == !same_model(before, model));
    unchanged += changed ? 0 : 1;
  }
  int kept = 0;
  for (int j = 0; j < model.size(); ++j) {
    if (!(stats[static_cast<std::size_t>(j)].weight < 1e-8)) continue;
    ++kept;
    CHECK(model.expert(j).alpha == region.reference.expert(j).alpha);
  }
  REQUIRE(kept > 0);
  // Whether the night settles in doubles within 200 iterations depends on the build (it does in the
  // native one, 190 of 200, not under the sanitizers): the checks above hold either way.
  MESSAGE("iterations that changed nothing: ", unchanged, " of 200");
}

TEST_CASE("ε = 0 leaves every μ, Σ and β exactly as they were") {
  Model model = day_model(5);
  const Model reference = model;
  const Data today = shifted_sine(55, 280, 0.0, 7.0, 0.5);
  const TrustRegion region{model, Vector::Zero(model.size())};
  for (int i = 0; i < 5; ++i) bounded_em_iteration(model, today, region, 1e-8);
  for (int j = 0; j < model.size(); ++j) {
    CAPTURE(j);
    CHECK(model.expert(j).gate.mean() == reference.expert(j).gate.mean());
    CHECK(model.expert(j).gate.covariance() == reference.expert(j).gate.covariance());
    CHECK(model.expert(j).beta == reference.expert(j).beta);
  }
}

TEST_CASE("ε = 0 with bound_priors leaves the priors exactly as they were too; without, (2.14) moves them") {
  const Data today = shifted_sine(56, 280, 3.0, 4.0, 0.0);  // a slab: today reaches a few experts
  for (const bool bound_priors : {false, true}) {
    CAPTURE(bound_priors);
    Model model = day_model(5);
    const Model reference = model;
    const TrustRegion region{model, Vector::Zero(model.size()), ExpertKl::data, false, bound_priors};
    for (int i = 0; i < 5; ++i) bounded_em_iteration(model, today, region, 1e-8);
    double largest_move = 0.0;
    for (int j = 0; j < model.size(); ++j) {
      CHECK(model.expert(j).gate.mean() == reference.expert(j).gate.mean());
      CHECK(model.expert(j).beta == reference.expert(j).beta);
      largest_move = std::max(largest_move, std::abs(model.expert(j).alpha - reference.expert(j).alpha));
    }
    if (bound_priors) CHECK(largest_move == 0.0);
    else CHECK(largest_move > 0.05);  // the hole the option closes: gates and lines fixed, α handed to the slab
  }
}

TEST_CASE("bounded_prior_step: the longest step from (2.14)'s α̂ towards α_ref within KL(α_ref ‖ α) ≤ ε") {
  Rng rng(77);
  const auto kl = [](const Vector& ref, const Vector& a) {
    double value = 0.0;
    for (Eigen::Index k = 0; k < a.size(); ++k) value += ref(k) * std::log(ref(k) / a(k));
    return value;
  };
  const auto expected_ll = [](const Vector& unbounded, const Vector& a) {  // Σ_k N_k log α_k with N ∝ α̂
    double value = 0.0;
    for (Eigen::Index k = 0; k < a.size(); ++k) value += unbounded(k) * std::log(a(k));
    return value;
  };
  for (int trial = 0; trial < 50; ++trial) {
    CAPTURE(trial);
    const int k = 2 + trial % 9;
    Vector reference(k), unbounded(k);
    for (int j = 0; j < k; ++j) reference(j) = std::exp(3.0 * rng.normal()), unbounded(j) = std::exp(3.0 * rng.normal());
    reference /= reference.sum(), unbounded /= unbounded.sum();
    const double full = kl(reference, unbounded);
    for (const double epsilon : {1e-9, 1e-4, 0.01, 0.5, 1e3}) {
      CAPTURE(epsilon);
      Vector alpha = unbounded;
      const double eta = bounded_prior_step(alpha, reference, reference, epsilon);
      CHECK(alpha.sum() == doctest::Approx(1.0).epsilon(1e-12));
      CHECK(kl(reference, alpha) <= epsilon * (1.0 + 1e-9) + 1e-12);
      if (full <= epsilon) {
        CHECK(eta == 0.0);
        CHECK(alpha == unbounded);
        continue;
      }
      CHECK(kl(reference, alpha) >= epsilon * (1.0 - 1e-6));  // on the bound: no feasible step is longer
      // The constrained maximum: the feasible points nearer α_ref (η' > η) and α_ref do worse on Σ N log α.
      for (const double factor : {1.5, 3.0, 10.0, 1e3}) {
        const Vector other = (unbounded + factor * eta * reference) / (1.0 + factor * eta);
        CHECK(expected_ll(unbounded, other) <= expected_ll(unbounded, alpha) + 1e-12);
      }
      CHECK(expected_ll(unbounded, reference) <= expected_ll(unbounded, alpha));
    }
  }
}

TEST_CASE("a huge ε is plain EM") {
  Model bounded = day_model(6);
  Model plain = bounded;
  const Data today = shifted_sine(56, 280, 0.0, 7.0, 0.5);
  const TrustRegion region{bounded, Vector::Constant(bounded.size(), 1e12)};
  const MStepOptions m_options{false, 1e-8};
  for (int i = 0; i < 10; ++i) {
    bounded_em_iteration(bounded, today, region, 1e-8);
    em_iteration(plain, today, m_options);
  }
  REQUIRE(bounded.size() == plain.size());
  double largest = 0.0;
  for (int j = 0; j < plain.size(); ++j) {
    const Expert& b = bounded.expert(j);
    const Expert& p = plain.expert(j);
    largest = std::max({largest, std::abs(b.alpha - p.alpha), (b.gate.mean() - p.gate.mean()).cwiseAbs().maxCoeff(),
                        (b.gate.covariance() - p.gate.covariance()).cwiseAbs().maxCoeff(),
                        (b.beta - p.beta).cwiseAbs().maxCoeff()});
  }
  MESSAGE("largest parameter difference bounded(1e12) vs plain: ", largest);
  CHECK(largest < 1e-9);
  // and plain EM moved far from the start, so the comparison means something
  CHECK((plain.expert(0).beta - region.reference.expert(0).beta).norm() > 1e-3);
}

TEST_CASE("the gate and expert steps are the stationary points of docs/design.md §4 at the η they return") {
  const Data today = shifted_sine(7, 200, 0.0, 3.0, 0.3);
  const Model model = flat_expert(1.0, 0.2, 0.1);
  const Expert ref = model.expert(0);
  Matrix h;
  e_step(model, today, h);
  const auto stats = expert_statistics(model, today, h);
  const double eps = 0.01;

  Gaussian gate = ref.gate;
  const double eta = bounded_gate_step(gate, ref.gate, stats[0], eps);
  REQUIRE(eta > 0.0);
  REQUIRE(std::isfinite(eta));
  // μ*(η) = (Σ h x + η μ_ref)/(N + η), Σ*(η) = (Σ h (x−μ*)² + η Σ_ref + η (μ*−μ_ref)²)/(N + η)
  const Vector w = h.col(0);
  const double n_k = w.sum();
  const double mu_ref = ref.gate.mean()(0);
  const double var_ref = ref.gate.covariance()(0, 0);
  const double mu = ((today.inputs.col(0).array() * w.array()).sum() + eta * mu_ref) / (n_k + eta);
  const double var = (((today.inputs.col(0).array() - mu).square() * w.array()).sum() + eta * var_ref +
                      eta * (mu - mu_ref) * (mu - mu_ref)) / (n_k + eta);
  CHECK(gate.mean()(0) == doctest::Approx(mu).epsilon(1e-10));
  CHECK(gate.covariance()(0, 0) == doctest::Approx(var).epsilon(1e-10));
  CHECK(kl_divergence(ref.gate, gate) == doctest::Approx(eps).epsilon(1e-6));  // active

  const Vector centre = stats[0].centre;
  const Matrix gram = input_gram(today, centre);
  Matrix beta = ref.beta;
  const double eta_b = bounded_expert_step(beta, ref.beta, ref.variance, stats[0], gram, today.size(), eps);
  REQUIRE(eta_b > 0.0);
  REQUIRE(std::isfinite(eta_b));
  Matrix xt(today.size(), 2);
  xt << today.inputs, Vector::Ones(today.size());
  const double c = eta_b / static_cast<double>(today.size());
  const Matrix g = xt.transpose() * xt;
  const Matrix want = (xt.transpose() * w.asDiagonal() * xt + c * g)
                          .ldlt()
                          .solve(xt.transpose() * w.asDiagonal() * today.targets + c * g * ref.beta);
  CHECK((beta - want).norm() < 1e-9 * want.norm());
  // KL_k = ‖X̃(β − β_ref)‖² / (2σ²N) = ε
  const double kl = (xt * (beta - ref.beta)).squaredNorm() / (2.0 * ref.variance * static_cast<double>(today.size()));
  CHECK(kl == doctest::Approx(eps).epsilon(1e-6));
  CHECK(expert_kl(beta, ref.beta, ref.variance, gram, centre, today.size()) == doctest::Approx(kl).epsilon(1e-10));
}

TEST_CASE("trust_region_bounds: ε_k = max_bound·ζ_k, divided by t_k² with time consolidation") {
  Model model(1, 1);
  for (const double age : {1.0, 2.0, 5.0}) {
    Expert e;
    e.gate = Gaussian(Vector::Zero(1), Matrix::Identity(1, 1));
    e.beta = Matrix::Zero(2, 1);
    e.rls_p = Matrix::Identity(2, 2);
    e.age = age;
    model.add_expert(e);
  }
  Vector zeta(3);
  zeta << 0.5, 0.3, 0.2;
  const Vector plain = trust_region_bounds(model, zeta, 2.0, false);
  CHECK(plain(0) == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(plain(1) == doctest::Approx(0.6).epsilon(1e-15));
  CHECK(plain(2) == doctest::Approx(0.4).epsilon(1e-15));
  const Vector aged = trust_region_bounds(model, zeta, 2.0, true);
  CHECK(aged(0) == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(aged(1) == doctest::Approx(0.6 / 4.0).epsilon(1e-15));
  CHECK(aged(2) == doctest::Approx(0.4 / 25.0).epsilon(1e-15));
  // and through the optimisation phase (bounds off: none)
  OptimizationOptions options;
  options.max_bound = 2.0;
  CHECK((make_optimization_phase(options, OnlineOptions{}.gate_variance)->bounds(model, zeta) - aged).norm() < 1e-15);
  options.bounds = false;
  CHECK(make_optimization_phase(options, OnlineOptions{}.gate_variance)->bounds(model, zeta).size() == 0);
}

TEST_CASE("evidence_share: today's share of each expert's own evidence, whatever the other experts") {
  Model model(1, 1);
  for (const double remembered : {0.0, 30.0, 990.0, 0.0}) {
    Expert e;
    e.gate = Gaussian(Vector::Zero(1), Matrix::Identity(1, 1));
    e.beta = Matrix::Zero(2, 1);
    e.rls_p = Matrix::Identity(2, 2);
    if (remembered > 0.0) {
      e.evidence.centre = Vector::Zero(1);
      e.evidence.weight = remembered;
      e.evidence.gram = Matrix::Identity(2, 2) * remembered;
      e.evidence.cross = Matrix::Zero(2, 1);
    }
    model.add_expert(e);
  }
  Vector today(4);
  today << 12.0, 10.0, 10.0, 0.0;
  const Vector share = evidence_share(model, today);
  CHECK(share(0) == 1.0);                                        // new today: all its evidence is today's
  CHECK(share(1) == doctest::Approx(0.25).epsilon(1e-15));       // 10 / (10 + 30)
  CHECK(share(2) == doctest::Approx(0.01).epsilon(1e-15));       // 10 / (10 + 990)
  CHECK(share(3) == 0.0);                                        // nothing at all: 0/0 is no move
  // Unlike the normalised activity, an expert's share does not change when today reaches more experts.
  Model wider = model;
  for (int i = 0; i < 20; ++i) wider.add_expert(model.expert(0));
  Vector wider_today = Vector::Constant(wider.size(), 10.0);
  wider_today.head(4) = today;
  CHECK(evidence_share(wider, wider_today).head(4) == share);
}

TEST_CASE("bound_share: evidence bounds each expert of the night by max_bound times its evidence share") {
  struct Bounds final : Observer {
    std::vector<Vector> epsilons;
    std::vector<Model> models;
    [[nodiscard]] bool wants_snapshots() const override { return true; }
    void on_snapshot(const Snapshot& s) override {
      if (s.after) return;
      epsilons.push_back(*s.epsilon);
      models.push_back(*s.model);
    }
  };
  const Data train = sine_train(4);
  const auto half = [&](Eigen::Index from) {
    return Data{train.inputs.middleRows(from, train.size() / 2), train.targets.middleRows(from, train.size() / 2)};
  };
  for (const BoundShare share : {BoundShare::activity, BoundShare::evidence}) {
    CAPTURE(to_string(share));
    LearnerOptions options;
    options.optimization.bound_share = share;
    options.optimization.evidence = Evidence::remembered;
    options.optimization.time_consolidation = false;
    options.optimization.max_bound = 0.5;
    options.sleep.max_cycles = 1;
    Bounds observer;
    WakeSleepLearner learner(options, 1, 1, 4, nullptr, &observer);
    learner.learn_day(half(0));
    learner.learn_day(half(train.size() / 2));
    REQUIRE(observer.epsilons.size() == 2u);
    const Model& second_night = observer.models[1];
    const Vector& epsilon = observer.epsilons[1];
    if (share == BoundShare::activity) {
      CHECK(epsilon.sum() == doctest::Approx(0.5).epsilon(1e-12));  // one bound shared by every expert
    } else {
      // The night's ε from the model it starts from and the points it learns on (all of today's: no holdout).
      const Vector expected = 0.5 * evidence_share(second_night, responsibility_mass(second_night, half(train.size() / 2)));
      CHECK((epsilon - expected).cwiseAbs().maxCoeff() < 1e-15);
      CHECK(epsilon.maxCoeff() <= 0.5);
      int remembering = 0;
      for (const auto& e : second_night.experts()) remembering += e.evidence.empty() ? 0 : 1;
      CHECK(remembering > 0);  // the first night's experts remember, so their share is below 1
    }
  }
}

TEST_CASE("solve_multiplier on a simple monotone function") {
  auto kl = [](double eta) { return 1.0 / (1.0 + eta); };
  SUBCASE("active bound: kl(η) = ε at η = 1/ε − 1") {
    for (const double scale : {1e-6, 1.0, 3.0, 1e6}) {
      CAPTURE(scale);
      const double eta = solve_multiplier(kl, 0.25, scale);
      CHECK(eta == doctest::Approx(3.0).epsilon(1e-9));
      CHECK(kl(eta) <= 0.25);  // the returned η is feasible
    }
    CHECK(solve_multiplier(kl, 1e-8, 1.0) == doctest::Approx(1e8 - 1.0).epsilon(1e-9));
    CHECK(solve_multiplier(kl, 0.999999, 1.0) == doctest::Approx(1.0 / 0.999999 - 1.0).epsilon(1e-6));
  }
  SUBCASE("inactive bound: η = 0") {
    CHECK(solve_multiplier(kl, 1.0, 1.0) == 0.0);
    CHECK(solve_multiplier(kl, 2.0, 1.0) == 0.0);
  }
  SUBCASE("infeasible: +∞") {
    CHECK(solve_multiplier([](double) { return 1.0; }, 0.5, 1.0) == std::numeric_limits<double>::infinity());
  }
  SUBCASE("a steep function: kl(η) = exp(−η)") {
    const double eta = solve_multiplier([](double e) { return std::exp(-e); }, 1e-3, 1.0);
    CHECK(eta == doctest::Approx(-std::log(1e-3)).epsilon(1e-9));
  }
}

TEST_CASE("expert_kl: gate bounds an expert's change over its own region; data (the thesis) only on today's inputs") {
  // An expert responsible for (−1, 1) (gate N(0, 0.5²)), flat at 0; today's points lie in a narrow slab
  // near 0.8 and follow a line of slope 20. The data-measured KL sees the change only inside the slab,
  // so the line may turn about it: the prediction at the far side of its own gate moves far.
  const Model model = flat_expert(0.0, 0.25, 0.01);
  const Expert& e = model.expert(0);
  Rng rng(3);
  Data today{Matrix(100, 1), Matrix(100, 1)};
  for (int i = 0; i < 100; ++i) {
    today.inputs(i, 0) = rng.uniform(0.75, 0.85);
    today.targets(i, 0) = 20.0 * (today.inputs(i, 0) - 0.8) + 0.05 * rng.normal();
  }
  constexpr double eps = 0.5;
  // Under KL ≤ ε the prediction's root mean square change over the gate's inputs is at most sqrt(2σ²ε);
  // at μ − 2σ_gate (x = −1) a line can change by at most about 2.2 times that (|x̃|²/E|x̃|² = 5 there).
  const double budget = std::sqrt(2.0 * e.variance * eps);
  const Vector far_side = Vector::Constant(1, -1.0);
  auto change_at_far_side = [&](ExpertKl measured_over) {
    Model night = model;
    const TrustRegion region{model, Vector::Constant(1, eps), measured_over};
    for (int i = 0; i < 20; ++i) bounded_em_iteration(night, today, region, 1e-8);
    const Matrix& r = region.reference.expert(0).beta;
    const double kl = expert_kl(night.expert(0).beta, r, e.variance, gate_gram(e.gate, Vector::Zero(1), 100),
                                Vector::Zero(1), 100);
    return std::pair{std::abs(night.predict(far_side)(0) - model.predict(far_side)(0)), kl};
  };
  const auto [gate_change, gate_kl] = change_at_far_side(ExpertKl::gate);
  const auto [data_change, data_kl] = change_at_far_side(ExpertKl::data);
  MESSAGE("change of the prediction at x = −1 (budget sqrt(2σ²ε) = ", budget, "): expert_kl gate ", gate_change,
          " (KL over the gate ", gate_kl, "), data ", data_change, " (KL over the gate ", data_kl, ")");
  CHECK(gate_kl <= eps * (1.0 + 1e-9));
  CHECK(gate_change <= std::sqrt(5.0) * budget);
  CHECK(data_kl > 10.0 * eps);  // the thesis' bound does not hold where the expert is responsible
  CHECK(data_change > 3.0 * std::sqrt(5.0) * budget);
}
