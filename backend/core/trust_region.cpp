#include "core/trust_region.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include "core/evidence.hpp"
#include "core/linalg.hpp"
#include "core/rls.hpp"

namespace wsmoe {

Vector trust_region_bounds(const Model& model, const Vector& zeta, double max_bound, bool time_consolidation) {
  Vector epsilon(model.size());
  for (int j = 0; j < model.size(); ++j) {
    epsilon(j) = max_bound * zeta(j);
    if (time_consolidation) {
      const double age = model.expert(j).age;
      epsilon(j) /= age * age;
    }
  }
  return epsilon;
}

Vector evidence_share(const Model& model, const Vector& today_mass) {
  Vector share(model.size());
  for (int j = 0; j < model.size(); ++j) {
    const ExpertStatistics& memory = model.expert(j).evidence;
    const double remembered = memory.empty() ? 0.0 : memory.weight;
    const double total = today_mass(j) + remembered;
    share(j) = total > 0.0 ? today_mass(j) / total : 0.0;
  }
  return share;
}

double solve_multiplier(const std::function<double(double)>& kl, double epsilon, double scale) {
  if (kl(0.0) <= epsilon) return 0.0;
  if (!(scale > 0.0)) scale = 1.0;
  // Bracket: lo infeasible, hi feasible, moving from η = scale by factors of 16.
  double lo = 0.0;
  double hi = scale;
  double kl_lo = 0.0;
  double kl_hi = kl(hi);
  if (kl_hi <= epsilon) {
    lo = hi / 16.0;
    while ((kl_lo = kl(lo)) <= epsilon) {
      hi = lo;
      kl_hi = kl_lo;
      lo /= 16.0;
      if (lo < 1e-300) return hi;
    }
  } else {
    do {
      lo = hi;
      kl_lo = kl_hi;
      hi *= 16.0;
      if (hi > 1e300) return std::numeric_limits<double>::infinity();
    } while (!((kl_hi = kl(hi)) <= epsilon));
  }
  // A bracketed solve in log η (Illinois regula falsi on log KL − log ε, which is close to linear in
  // log η; a bisection step whenever the interpolation is not usable), keeping hi feasible.
  const double log_epsilon = std::log(epsilon);
  double u_lo = std::log(lo), u_hi = std::log(hi);
  double g_lo = std::log(kl_lo) - log_epsilon, g_hi = std::log(kl_hi) - log_epsilon;
  int kept = 0;  // +1: hi moved last, −1: lo moved last
  for (int i = 0; i < 200 && hi > lo * (1.0 + 1e-12); ++i) {
    double u = 0.5 * (u_lo + u_hi);
    if (std::isfinite(g_lo) && std::isfinite(g_hi) && g_lo > g_hi) {
      const double secant = u_hi - g_hi * (u_hi - u_lo) / (g_hi - g_lo);
      if (secant > u_lo && secant < u_hi) u = secant;
    }
    const double mid = std::exp(u);
    if (!(mid > lo && mid < hi)) break;  // the bracket cannot shrink any further in floating point
    const double value = kl(mid);
    const double g = std::log(value) - log_epsilon;
    if (value <= epsilon) {
      hi = mid, u_hi = u, g_hi = g;
      if (kept == 1) g_lo *= 0.5;  // Illinois: the end that stays has its value halved
      kept = 1;
    } else {
      lo = mid, u_lo = u, g_lo = g;
      if (kept == -1) g_hi *= 0.5;
      kept = -1;
    }
  }
  return hi;
}

namespace {

/// solve_multiplier on η ↦ measure(make(η)), returning the candidate make(η) at the η it sets (none when η
/// is infinite). The solver's answer is always the η of its latest feasible evaluation (KL ≤ ε), so that
/// candidate is kept rather than made again.
template <class Make, class Measure>
auto solve_for_candidate(const Make& make, const Measure& measure, double epsilon, double scale, double& eta)
    -> std::optional<decltype(make(0.0))> {
  std::optional<decltype(make(0.0))> feasible;
  double feasible_eta = std::numeric_limits<double>::quiet_NaN();
  eta = solve_multiplier(
      [&](double e) {
        auto candidate = make(e);
        const double kl = measure(candidate);
        if (kl <= epsilon) {
          feasible = std::move(candidate);
          feasible_eta = e;
        }
        return kl;
      },
      epsilon, scale);
  if (!std::isfinite(eta)) return std::nullopt;
  if (!feasible || !same_bits(feasible_eta, eta)) return make(eta);
  return feasible;
}

}  // namespace

double bounded_gate_step(Gaussian& gate, const Gaussian& reference, const ExpertStatistics& stats, double epsilon) {
  if (epsilon <= 0.0) {
    gate = reference;
    return std::numeric_limits<double>::infinity();
  }
  const double n_k = stats.weight;
  const Vector mean = weighted_mean(stats);
  const Matrix scatter = weighted_scatter(stats);
  const Vector& mu_ref = reference.mean();
  auto candidate = [&](double eta) {
    // μ*(η), Σ*(η): Σ_n h (x−μ*)(x−μ*)ᵀ = scatter + N_k (m − μ*)(m − μ*)ᵀ.
    const Vector mu = (n_k * mean + eta * mu_ref) / (n_k + eta);
    const Vector to_data = mean - mu;
    const Vector to_ref = mu - mu_ref;
    const Matrix sigma = (scatter + n_k * to_data * to_data.transpose() + eta * reference.covariance() +
                          eta * to_ref * to_ref.transpose()) / (n_k + eta);
    return Gaussian(mu, sigma);
  };
  double eta = 0.0;
  auto found = solve_for_candidate(
      candidate, [&](const Gaussian& c) { return kl_divergence(reference, c); }, epsilon, n_k, eta);
  gate = found ? std::move(*found) : reference;
  return eta;
}

namespace {

/// tr(Δᵀ G Δ) / (2 σ² N) for a Δ in the coordinates of `kl_gram`.
double centred_expert_kl(const Matrix& delta, double variance, const Matrix& kl_gram, double n_points) {
  return (delta.transpose() * kl_gram * delta).trace() / (2.0 * variance * n_points);
}

}  // namespace

Matrix gate_gram(const Gaussian& gate, const Vector& centre, Eigen::Index n_points) {
  const auto d = centre.size();
  const double n = static_cast<double>(n_points);
  const Vector offset = gate.mean() - centre;
  Matrix gram(d + 1, d + 1);
  gram.topLeftCorner(d, d) = n * (gate.covariance() + offset * offset.transpose());
  gram.topRightCorner(d, 1) = n * offset;
  gram.bottomLeftCorner(1, d) = n * offset.transpose();
  gram(d, d) = n;
  return gram;
}

double expert_kl(const Matrix& beta, const Matrix& reference_beta, double variance, const Matrix& kl_gram,
                 const Vector& centre, Eigen::Index n_points) {
  return centred_expert_kl(beta_to_centred(beta - reference_beta, centre), variance, kl_gram,
                           static_cast<double>(n_points));
}

double bounded_expert_step(Matrix& beta, const Matrix& reference_beta, double variance, const ExpertStatistics& stats,
                           const Matrix& kl_gram, Eigen::Index n_points, double epsilon) {
  if (epsilon <= 0.0) {
    beta = reference_beta;
    return std::numeric_limits<double>::infinity();
  }
  const double n = static_cast<double>(n_points);
  const Matrix ref_c = beta_to_centred(reference_beta, stats.centre);
  auto candidate = [&](double eta) {  // (4.30)–(4.31), in the expert's centred coordinates
    const Matrix lhs = stats.gram + (eta / n) * kl_gram;
    // An η so large that the system overflows is its limit η → ∞, the reference (raw inputs of size
    // 10¹² reach it when round-off keeps the KL above ε: test_faults).
    if (!lhs.allFinite()) return ref_c;
    const Matrix rhs = stats.cross + (eta / n) * kl_gram * ref_c;
    return Matrix(solve_spd(lhs, rhs));
  };
  double eta = 0.0;
  const auto found = solve_for_candidate(
      candidate, [&](const Matrix& c) { return centred_expert_kl(c - ref_c, variance, kl_gram, n); }, epsilon, n, eta);
  beta = found ? beta_from_centred(*found, stats.centre) : reference_beta;
  return eta;
}

double bounded_prior_step(Vector& alpha, const Vector& nearest, const Vector& reference_alpha, double epsilon) {
  const Vector unbounded = alpha;
  const auto at = [&](double eta) -> Vector { return (unbounded + eta * nearest) / (1.0 + eta); };
  const auto kl = [&](double eta) {
    const Vector a = at(eta);
    double value = 0.0;
    for (Eigen::Index k = 0; k < a.size(); ++k)
      if (reference_alpha(k) > 0.0) value += reference_alpha(k) * std::log(reference_alpha(k) / a(k));
    return std::isnan(value) ? std::numeric_limits<double>::infinity() : std::max(value, 0.0);
  };
  const double eta = solve_multiplier(kl, epsilon, 1.0);
  alpha = std::isfinite(eta) ? at(eta) : nearest;
  return eta;
}

namespace {

/// (2.14) with em.hpp's keep rule (update_priors), then bounded_prior_step with ε = Σ_k ε_k: the experts
/// under `min_weight` keep their α, the others move from α̂ towards α_ref's shape on them,
/// ρ_k = (1 − kept mass) α_ref,k / Σ_active α_ref. ε = 0 keeps every α exactly.
void bounded_priors(Model& model, const std::vector<ExpertStatistics>& stats, const TrustRegion& region,
                    double min_weight) {
  const double epsilon = region.epsilon.sum();
  if (!(epsilon > 0.0)) return;
  const int k = model.size();
  Vector kept(k), reference_alpha(k);
  for (int j = 0; j < k; ++j)
    kept(j) = model.expert(j).alpha, reference_alpha(j) = region.reference.expert(j).alpha;
  update_priors(model, stats, min_weight);
  Vector alpha(k), nearest(k);
  double kept_mass = 0.0, active_reference = 0.0;
  for (int j = 0; j < k; ++j) {
    alpha(j) = model.expert(j).alpha;
    if (stats[static_cast<std::size_t>(j)].weight < min_weight) kept_mass += kept(j);
    else active_reference += reference_alpha(j);
  }
  if (!(active_reference > 0.0)) return;
  for (int j = 0; j < k; ++j)
    nearest(j) = stats[static_cast<std::size_t>(j)].weight < min_weight
                     ? kept(j)
                     : (1.0 - kept_mass) * reference_alpha(j) / active_reference;
  bounded_prior_step(alpha, nearest, reference_alpha, epsilon);
  // A kept α is (α + ηα)/(1 + η) in exact arithmetic; it is written back bitwise, so that an iteration
  // that moves none of the written experts is still a fixed point (the `changed` test below).
  for (int j = 0; j < k; ++j)
    model.expert(j).alpha = stats[static_cast<std::size_t>(j)].weight < min_weight ? kept(j) : alpha(j);
}

}  // namespace

double bounded_em_iteration(Model& model, const Data& data, const TrustRegion& region, double min_weight,
                            bool* changed) {
  double before = 0.0;
  std::vector<ExpertStatistics> stats = streamed_statistics(model, data, Weights::joint, &before);
  const std::vector<bool> reached = region.remembered_evidence ? add_remembered_evidence(model, stats, min_weight)
                                                                : std::vector<bool>(stats.size(), true);
  const Vector data_centre = data.inputs.colwise().mean().transpose();
  const Matrix gram = region.expert_kl == ExpertKl::data ? input_gram(data, data_centre) : Matrix();
  // The M-step writes only the experts of weight ≥ min_weight: only those can change.
  const auto written_to = [&](int j) { return stats[static_cast<std::size_t>(j)].weight >= min_weight; };
  std::vector<Expert> written;
  if (changed != nullptr)
    for (int j = 0; j < model.size(); ++j)
      if (written_to(j)) written.push_back(model.expert(j));
  if (region.bound_priors) {
    bounded_priors(model, stats, region, min_weight);
  } else {
    update_priors(model, stats, min_weight);
  }
  for (int j = 0; j < model.size(); ++j) {
    const ExpertStatistics& s = stats[static_cast<std::size_t>(j)];
    if (s.weight < min_weight || !reached[static_cast<std::size_t>(j)]) continue;
    Expert& e = model.expert(j);
    const Expert& ref = region.reference.expert(j);
    const Vector old_mean = e.gate.mean();
    bounded_gate_step(e.gate, ref.gate, s, region.epsilon(j));
    follow_gate_mean(model, e, old_mean);
    const Matrix kl_gram = region.expert_kl == ExpertKl::gate ? gate_gram(ref.gate, s.centre, data.size())
                                                              : recentre_gram(gram, data_centre, s.centre);
    bounded_expert_step(e.beta, ref.beta, ref.variance, s, kl_gram, data.size(), region.epsilon(j));
  }
  if (changed != nullptr) {
    *changed = false;
    auto was = written.begin();
    for (int j = 0; j < model.size() && !*changed; ++j)
      if (written_to(j)) *changed = !same_parameters(*was++, model.expert(j));
  }
  return before;
}

}  // namespace wsmoe
