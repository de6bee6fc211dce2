#pragma once
/// EM with KL trust regions (§4.1.3, docs/design.md §4 step 2).
///
/// Every bound is measured against the reference model, the model as the
/// night's optimisation began (after pruning). Per expert k with bound ε_k:
///
/// Gate, for the gate as a whole, KL(N(μ_ref, Σ_ref) ‖ N(μ, Σ)) ≤ ε_k. With one
/// multiplier η ≥ 0 the stationary point is (4.18 and 4.26 joined)
///   μ*(η) = (Σ_n h_nk x_n + η μ_ref) / (N_k + η)
///   Σ*(η) = (Σ_n h_nk (x_n − μ*)(x_n − μ*)ᵀ + η Σ_ref + η (μ* − μ_ref)(μ* − μ_ref)ᵀ) / (N_k + η)
/// η = 0 when the plain step satisfies the bound; otherwise the η at which the
/// bound is active, found by a bracketed solve in log η (KL falls as η grows; the dual of 4.23/4.29).
///
/// Expert (4.30, 4.31), with N today's points and G = X̃ᵀX̃:
///   β*(η) = (X̃ᵀH_kX̃ + (η/N) G)⁻¹ (X̃ᵀH_kY + (η/N) G β_ref)
///   KL_k(η) = tr((β* − β_ref)ᵀ G (β* − β_ref)) / (2 σ_k² N) ≤ ε_k
/// G is the gram of the inputs the KL averages over (OptimizationOptions::expert_kl): today's data
/// (the thesis), or G = N E[x̃x̃ᵀ] under the reference gate N(μ_ref, Σ_ref) (gate_gram), so that
/// KL_k = E_{x∼gate_ref} KL(N(β_refᵀx̃, σ²I) ‖ N(βᵀx̃, σ²I)): the expert's predictive change where it
/// is responsible, rather than only on today's inputs. The gate's G is positive definite, so β*(η)
/// is well posed for every η > 0 even when today's inputs span only part of the space.
/// σ_k stays fixed under bounds.
///
/// Priors follow (2.14) with the keep rule of em.hpp. ε_k ≤ 0 leaves the
/// expert at its reference; so does N_k below the minimum weight (the expert
/// keeps what it has).
#include <functional>
#include <vector>

#include "core/em.hpp"
#include "core/options.hpp"

namespace wsmoe {

/// The reference of a night's optimisation and each expert's bound ε_k.
struct TrustRegion {
  Model reference;
  Vector epsilon;  ///< ε_k per expert, same order as the model's experts
  ExpertKl expert_kl = ExpertKl::data;  ///< the inputs each expert's KL averages over
  /// The M-step's statistics are today's plus each expert's remembered evidence (evidence.hpp); the
  /// bounds still measure the change against the reference on today's N points.
  bool remembered_evidence = false;
  /// The priors' step is bounded as well (bounded_prior_step, with ε = Σ_k ε_k; ε = 0 keeps every α).
  bool bound_priors = false;
};

/// ε_k = max_bound · ζ_k, divided by t_k² with time consolidation ("Slow Wave Activity Bounds").
/// `zeta` is the share ζ_k: normalised activity (sums to 1 over the experts) or evidence_share.
Vector trust_region_bounds(const Model& model, const Vector& zeta, double max_bound, bool time_consolidation);

/// Today's share of each expert's evidence, ζ_k = n_k / (n_k + W_k): n_k = Σ_n h_nk over today's points
/// (`today_mass`, responsibility_mass), W_k the weight of what it remembers (evidence.hpp; 0 if nothing).
/// Normalised over the experts, the thesis' ζ gives each expert a share of one bound, so a day that
/// reaches 2 experts loosens each ten times more than one that reaches 20; this share depends only on the
/// expert's own evidence: a new expert may move as far as max_bound allows, one whose remembered points
/// outweigh today's hundredfold only a hundredth of it, however many experts today reaches.
/// 0/0 (no mass today, nothing remembered) is 0.
Vector evidence_share(const Model& model, const Vector& today_mass);

/// The smallest η ≥ 0 (to a relative 1e-12) with kl(η) ≤ epsilon, assuming kl falls in η;
/// 0 when kl(0) ≤ epsilon. Returns +∞ when no finite η found satisfies the bound.
double solve_multiplier(const std::function<double(double)>& kl, double epsilon, double scale);

/// The bounded update of the priors. (2.14) with em.hpp's keep rule gives α̂: the experts today does not
/// reach keep their α, the others share the rest in proportion to N_k, which maximises Σ_k N_k log α_k
/// with those α fixed. Under the bound KL(α_ref ‖ α) ≤ epsilon the Lagrangian Σ_k (N_k + η' α_ref,k) log α_k
/// is maximised on the same set by
///   α(η) = (α̂ + η ρ) / (1 + η),
/// ρ (`nearest`) the α of that set nearest α_ref (the kept α, and α_ref's shape on the rest), with the
/// smallest η ≥ 0 that meets the bound (solve_multiplier; ρ when none does): the same interpolation between
/// the unbounded step and the reference as the gate and expert steps, and a generalised EM step, since
/// the current α is feasible. A night whose bounds are all but 0 cannot move a gate or a line, yet without
/// this its α follows today's responsibilities: on a day confined to a slab it hands the prior mass to the
/// few experts the slab reaches (or, with remembered evidence, back to experts the day's online learning had
/// faded), and the prediction with it. `alpha` holds α̂ on entry and α(η) on return; returns η.
double bounded_prior_step(Vector& alpha, const Vector& nearest, const Vector& reference_alpha, double epsilon);

/// The bounded gate update for one expert. Returns the multiplier η used.
double bounded_gate_step(Gaussian& gate, const Gaussian& reference, const ExpertStatistics& stats, double epsilon);

/// The bounded expert update; `kl_gram` is G (above) summed over `n_points` in the centre of `stats`.
double bounded_expert_step(Matrix& beta, const Matrix& reference_beta, double variance, const ExpertStatistics& stats,
                           const Matrix& kl_gram, Eigen::Index n_points, double epsilon);

/// N E[z zᵀ] for z = [x − centre; 1], x ∼ N(μ, Σ) of `gate`: the gram of N inputs drawn from the gate,
/// [[N (Σ + (μ − c)(μ − c)ᵀ), N (μ − c)], [N (μ − c)ᵀ, N]].
Matrix gate_gram(const Gaussian& gate, const Vector& centre, Eigen::Index n_points);

/// KL of an expert's β against its reference, tr((β − β_ref)ᵀ G (β − β_ref)) / (2 σ² N), with G (in
/// the coordinates z = [x − centre; 1]) summed over `n_points`.
double expert_kl(const Matrix& beta, const Matrix& reference_beta, double variance, const Matrix& kl_gram,
                 const Vector& centre, Eigen::Index n_points);

/// One bounded EM iteration in place (streamed E-step, as em_iteration); returns the joint log likelihood before it.
/// `changed`, when given, is set to whether any bit of the model changed. The iteration is a deterministic
/// function of the model (with the same data and region): after one that changed nothing, every further
/// one changes nothing either.
double bounded_em_iteration(Model& model, const Data& data, const TrustRegion& region, double min_weight,
                            bool* changed = nullptr);

}  // namespace wsmoe
