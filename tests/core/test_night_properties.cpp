// The night's guarantees (issue 14 item 2), as properties over random tasks: D ∈ {1, 2, 4, 6, 8, 12},
// M ∈ {1, 3}, inputs whose scales differ by up to 10⁷, today's data covering part of yesterday's
// region and part new, bounds from tiny to loose. For every option that changes the bounded night
// (optimization.expert_kl, optimization.evidence, optimization.bound_priors), each bounded EM iteration must
//  - not decrease (with today's evidence) the joint log likelihood Σ_n log p(x_n, y_n) of today's data (the objective of the
//    generalised EM step: each M-step maximises the expected complete-data LL inside the trust region,
//    and the current model is inside it) beyond round-off;
//  - keep every gate KL and every expert KL within ε_k (1e-9 relative plus 1e-12 absolute), and with
//    bound_priors the priors' KL(α_ref ‖ α) within Σ_k ε_k;
//  - keep every Σ symmetric positive definite, no eigenvalue of Σ_ref^{-1/2} Σ Σ_ref^{-1/2} below the
//    floor λ(ε_k) that the gate bound implies (1/λ − 1 + ln λ = 2ε_k: 0.041 at ε = 10, 0.22 at ε = 1, 0.56 at ε = 0.1),
//    and every β finite;
// and the night's model (with remembered evidence, after a round of merging too) must predict finite values everywhere, and within the χ²_D(0.99) ellipsoid of
// any gate holding N_k ≥ 1 of the points learned so far stay within kSpreadMultiple standard deviations
// of those points' outputs (docs/design.md §4 step 2). On these two-day tasks `expert_kl: data` keeps
// that too; where it does not (old experts' lines turned about a narrow slab of today's points) is
// test_trust_region.cpp's and test_night_stability.cpp's case.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>

#include "core/em.hpp"
#include "core/em_init.hpp"
#include "core/evidence.hpp"
#include "core/gaussian.hpp"
#include "core/pruning.hpp"
#include "core/rng.hpp"
#include "core/trust_region.hpp"

using namespace wsmoe;

namespace {

constexpr double kSpreadMultiple = 10.0;  ///< the documented bound on predictions near a gate
constexpr int kSeedsPerShape = 25;        ///< 6 dimensions × 2 output counts × 25 = 300 tasks
constexpr int kIterations = 12;

/// A random smooth task in D inputs and M outputs whose inputs have scales 10^[−3, 4] and offsets.
struct RandomTask {
  int d = 1;
  int m = 1;
  Vector scale, offset;
  Matrix frequencies;  // D×T
  Vector phases;       // T
  Matrix amplitudes;   // T×M

  RandomTask(int inputs, int outputs, Rng& rng) : d(inputs), m(outputs) {
    constexpr int terms = 4;
    scale.resize(d);
    offset.resize(d);
    for (int i = 0; i < d; ++i) {
      scale(i) = std::pow(10.0, rng.uniform(-3.0, 4.0));
      offset(i) = rng.uniform(-5.0, 5.0) * scale(i);
    }
    frequencies = Matrix(d, terms);
    for (Eigen::Index i = 0; i < frequencies.size(); ++i) frequencies(i) = rng.normal() / std::sqrt(double(d));
    phases = Vector(terms);
    for (int t = 0; t < terms; ++t) phases(t) = rng.uniform(0.0, 6.28);
    amplitudes = Matrix(terms, m);
    for (Eigen::Index i = 0; i < amplitudes.size(); ++i) amplitudes(i) = rng.normal();
  }

  /// n points with standardised inputs uniform in [lo, hi] along input 0 and [−1, 1] along the others.
  [[nodiscard]] Data sample(int n, double lo, double hi, Rng& rng) const {
    Data data{Matrix(n, d), Matrix(n, m)};
    for (int row = 0; row < n; ++row) {
      Vector z(d);
      for (int i = 0; i < d; ++i) z(i) = i == 0 ? rng.uniform(lo, hi) : rng.uniform(-1.0, 1.0);
      const Vector features = ((frequencies.transpose() * z * 2.0) + phases).array().sin();
      data.targets.row(row) = (amplitudes.transpose() * features).transpose();
      for (int j = 0; j < m; ++j) data.targets(row, j) += 0.05 * rng.normal();
      data.inputs.row(row) = (z.array() * scale.array() + offset.array()).transpose();
    }
    return data;
  }
};

/// Yesterday's model: EM with learned variances on yesterday's data, experts aged 1–3 days.
Model yesterday_model(const Data& yesterday, Rng& rng) {
  EmOptions options;
  options.experts = 2 + static_cast<int>(rng.below(7));
  options.init = EmInit::kmeanspp;
  options.learn_expert_variance = true;
  options.iterations = 8;
  Model model = initial_em_model(yesterday, options, rng);
  const MStepOptions m_options{true, 1e-8};
  m_step(model, streamed_statistics(model, yesterday, Weights::gating), m_options);
  for (int i = 1; i < options.iterations; ++i) em_iteration(model, yesterday, m_options);
  for (auto& e : model.experts()) e.age = 1.0 + static_cast<double>(rng.below(3));
  return model;
}

/// The KL the bound of `expert_kl` measures for expert j of `model` against the reference.
double expert_kl_of(const Model& model, const TrustRegion& region, int j, const Data& today) {
  const Expert& e = model.expert(j);
  const Expert& r = region.reference.expert(j);
  const Vector centre = r.gate.mean();
  const Matrix gram = region.expert_kl == ExpertKl::gate ? gate_gram(r.gate, centre, today.size())
                                                         : input_gram(today, centre);
  return expert_kl(e.beta, r.beta, r.variance, gram, centre, today.size());
}

double smallest_eigenvalue(const Matrix& sigma) {
  return Eigen::SelfAdjointEigenSolver<Matrix>(sigma, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

/// The smallest eigenvalue of Σ relative to Σ_ref (of Σ_ref^{-1/2} Σ Σ_ref^{-1/2}).
double smallest_relative_eigenvalue(const Matrix& sigma, const Matrix& reference) {
  return Eigen::GeneralizedSelfAdjointEigenSolver<Matrix>(sigma, reference, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

/// The floor a gate KL of at most ε puts on Σ relative to Σ_ref: KL(N_ref ‖ N) ≥ ½ (1/λ − 1 + ln λ) for
/// each relative eigenvalue λ, so λ ≥ the root below 1 of 1/λ − 1 + ln λ = 2ε.
double covariance_floor(double epsilon) {
  double lo = 1e-300, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    (1.0 / mid - 1.0 + std::log(mid) > 2.0 * epsilon ? lo : hi) = mid;
  }
  return lo;
}

/// Points inside the χ²_D(0.99) ellipsoid of `gate` (uniform in radius, so the rim is well covered).
Matrix points_near(const Gaussian& gate, int n, Rng& rng) {
  const auto d = gate.dim();
  // The χ²_D 0.99 quantile by Wilson–Hilferty, accurate to a few per cent for D ≥ 1: enough for a radius.
  const double dd = static_cast<double>(d);
  const double c = 1.0 - 2.0 / (9.0 * dd) + 2.326 * std::sqrt(2.0 / (9.0 * dd));
  const double radius = std::sqrt(dd * c * c * c);
  Matrix points(n, d);
  for (int i = 0; i < n; ++i) {
    Vector u(d);
    for (Eigen::Index k = 0; k < d; ++k) u(k) = rng.normal();
    u *= radius * rng.uniform(0.0, 1.0) / u.norm();
    points.row(i) = (gate.mean() + gate.cholesky().triangularView<Eigen::Lower>() * u).transpose();
  }
  return points;
}

struct NightFigures {
  double worst_ll_fall = 0.0;    ///< largest relative fall of today's joint LL over one iteration
  int kl_violations = 0;         ///< KL > ε (1 + 1e-9) + 1e-12, gate or expert
  double worst_kl_ratio = 0.0;   ///< largest KL/ε over gates and experts with ε > 0
  double worst_spread = 0.0;     ///< largest |ŷ − ȳ|/std(y) near a gate with N_k ≥ 1
  int non_finite = 0;            ///< β or predictions not finite, Σ not positive definite
  int below_floor = 0;           ///< Σ below the floor its gate bound puts on it relative to Σ_ref
  int merged = 0;                ///< experts removed by the round of merging (remembered evidence only)
};

NightFigures run_night(const RandomTask& task, std::uint64_t seed, ExpertKl expert_kl, Evidence evidence,
                       bool bound_priors) {
  Rng rng(seed);
  const Data yesterday = task.sample(40 * (task.d + 1), -1.0, 1.0, rng);
  // Today: a slab along input 0 that starts inside yesterday's range or beyond it, of varying width.
  const double today_lo = rng.uniform(-0.5, 1.5);
  const Data today = task.sample(30 * (task.d + 1), today_lo, today_lo + rng.uniform(0.2, 1.5), rng);
  Model model = yesterday_model(yesterday, rng);
  const bool remembers = evidence == Evidence::remembered;
  if (remembers) remember_evidence(model, yesterday, 1.0);  // what yesterday's night fitted each expert to
  const double max_bound = std::pow(10.0, rng.uniform(-3.0, 1.0));
  // ζ as the night sees it: today's responsibility mass, or (as slow wave activity of a day with wide
  // gates can be) spread evenly over the experts.
  const Vector zeta = rng.uniform() < 0.5 ? normalise_activity(responsibility_mass(model, today))
                                          : Vector(Vector::Constant(model.size(), 1.0 / model.size()));
  const TrustRegion region{model, trust_region_bounds(model, zeta, max_bound, true), expert_kl, remembers,
                           bound_priors};

  NightFigures f;
  double previous = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kIterations; ++i) {
    if (i < kIterations) {
      const double ll = bounded_em_iteration(model, today, region, 1e-8);
      if (std::isfinite(previous)) f.worst_ll_fall = std::max(f.worst_ll_fall, (previous - ll) / std::abs(previous));
      previous = ll;
    }
    if (bound_priors) {  // KL(α_ref ‖ α) within Σ_k ε_k
      double prior_kl = 0.0;
      for (int j = 0; j < model.size(); ++j) {
        const double ref = region.reference.expert(j).alpha;
        if (ref > 0.0) prior_kl += ref * std::log(ref / model.expert(j).alpha);
      }
      if (prior_kl > region.epsilon.sum() * (1.0 + 1e-9) + 1e-12) ++f.kl_violations;
    }
    for (int j = 0; j < model.size(); ++j) {
      const Expert& e = model.expert(j);
      const double eps = region.epsilon(j);
      const double gate_kl = kl_divergence(region.reference.expert(j).gate, e.gate);
      const double beta_kl = expert_kl_of(model, region, j, today);
      for (const double kl : {gate_kl, beta_kl}) {
        if (kl > eps * (1.0 + 1e-9) + 1e-12) ++f.kl_violations;
        if (eps > 0.0) f.worst_kl_ratio = std::max(f.worst_kl_ratio, kl / eps);
      }
      const Matrix& reference_sigma = region.reference.expert(j).gate.covariance();
      if (smallest_relative_eigenvalue(e.gate.covariance(), reference_sigma) < covariance_floor(eps) * (1.0 - 1e-9))
        ++f.below_floor;
      if (!e.beta.allFinite() || !(smallest_eigenvalue(e.gate.covariance()) > 0.0) ||
          (e.gate.covariance() - e.gate.covariance().transpose()).cwiseAbs().maxCoeff() != 0.0)
        ++f.non_finite;
    }
  }
  if (remembers) {  // and a round of merging (merging.hpp) on the night's statistics keeps all that
    Vector merge_zeta = Vector::Constant(model.size(), 1.0 / model.size());
    f.merged = prune(model, merge_zeta, today, PruningOptions{true, 0.0, PruneRule::merge, 0.2});
    double alpha = 0.0;
    for (const Expert& e : model.experts()) {
      alpha += e.alpha;
      if (!e.beta.allFinite() || !(smallest_eigenvalue(e.gate.covariance()) > 0.0)) ++f.non_finite;
    }
    if (!(std::abs(alpha - 1.0) < 1e-12)) ++f.non_finite;
  }
  // Predictions: finite far away; near every gate that holds at least a point of the data learned so
  // far (yesterday's and today's), within the spread of those points' outputs.
  Data seen{Matrix(yesterday.size() + today.size(), task.d), Matrix(yesterday.size() + today.size(), task.m)};
  seen.inputs << yesterday.inputs, today.inputs;
  seen.targets << yesterday.targets, today.targets;
  const Vector y_mean = seen.targets.colwise().mean().transpose();
  const double y_std = std::sqrt((seen.targets.rowwise() - y_mean.transpose()).squaredNorm() /
                                 static_cast<double>(seen.targets.size()));
  Matrix far(20, task.d);
  for (Eigen::Index i = 0; i < far.size(); ++i) far(i) = rng.uniform(-1.0, 1.0);
  far = (far.array().rowwise() * (1e3 * task.scale.transpose().array())).matrix();
  if (!model.predict_rows(far).allFinite()) ++f.non_finite;
  const auto stats = streamed_statistics(model, seen, Weights::gating);
  for (int j = 0; j < model.size(); ++j) {
    if (stats[static_cast<std::size_t>(j)].weight < 1.0) continue;
    const Matrix predicted = model.predict_rows(points_near(model.expert(j).gate, 40, rng));
    if (!predicted.allFinite()) ++f.non_finite;
    const double worst = (predicted.rowwise() - y_mean.transpose()).cwiseAbs().maxCoeff();
    f.worst_spread = std::max(f.worst_spread, worst / y_std);
  }
  return f;
}

}  // namespace

TEST_CASE("the bounded night: monotone, within every bound, positive definite and finite, on 300 random tasks") {
  // With remembered evidence (evidence.hpp) the M-step ascends today's LL plus the remembered statistics'
  // expected complete-data LL, which today's LL alone does not measure: every other property must hold.
  // With bound_priors the priors' step is bounded too (KL(α_ref ‖ α) ≤ Σ ε_k, counted with the KLs).
  struct Variant {
    ExpertKl expert_kl;
    Evidence evidence;
    bool bound_priors;
  };
  for (const Variant& variant : {Variant{ExpertKl::data, Evidence::today, false}, Variant{ExpertKl::gate, Evidence::today, false},
                                 Variant{ExpertKl::gate, Evidence::remembered, false},
                                 Variant{ExpertKl::gate, Evidence::today, true},
                                 Variant{ExpertKl::gate, Evidence::remembered, true}}) {
    const ExpertKl expert_kl = variant.expert_kl;  // copies: CAPTURE's lambda takes them
    const Evidence evidence = variant.evidence;
    const bool bound_priors = variant.bound_priors;
    CAPTURE(static_cast<int>(expert_kl));
    CAPTURE(static_cast<int>(evidence));
    CAPTURE(bound_priors);
    NightFigures worst;
    std::uint64_t seed = 1;
    for (const int d : {1, 2, 4, 6, 8, 12}) {
      for (const int m : {1, 3}) {
        for (int s = 0; s < kSeedsPerShape; ++s, ++seed) {
          CAPTURE(d);
          CAPTURE(m);
          CAPTURE(seed);
          Rng task_rng(1000 + seed);
          const RandomTask task(d, m, task_rng);
          const NightFigures f = run_night(task, seed, expert_kl, evidence, bound_priors);
          if (evidence == Evidence::today) CHECK(f.worst_ll_fall <= 1e-9);
          CHECK(f.kl_violations == 0);
          CHECK(f.non_finite == 0);
          CHECK(f.below_floor == 0);
          CHECK(f.worst_spread <= kSpreadMultiple);
          worst.worst_ll_fall = std::max(worst.worst_ll_fall, f.worst_ll_fall);
          worst.kl_violations += f.kl_violations;
          worst.worst_kl_ratio = std::max(worst.worst_kl_ratio, f.worst_kl_ratio);
          worst.worst_spread = std::max(worst.worst_spread, f.worst_spread);
          worst.merged += f.merged;
        }
      }
    }
    MESSAGE("expert_kl ", expert_kl == ExpertKl::gate ? "gate" : "data", ", evidence ",
            std::string(evidence == Evidence::today ? "today" : "remembered"), std::string(bound_priors ? ", priors bounded" : ""),
            ": largest LL fall ", worst.worst_ll_fall,
            ", KL violations ", worst.kl_violations, ", largest KL/ε ", worst.worst_kl_ratio,
            ", largest |ŷ − ȳ|/std near a gate ", worst.worst_spread, " (at most ", kSpreadMultiple, "), experts merged ",
            worst.merged);
    if (evidence == Evidence::remembered) CHECK(worst.merged > 0);  // the merging checks above saw merges
  }
}
