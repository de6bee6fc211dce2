#pragma once
/// Weighted recursive least squares for one linear expert (3.7)–(3.8):
///
///   P⁺ = (1/λ) (P − P x̃ x̃ᵀ P / (λ/w + x̃ᵀ P x̃))
///   β⁺ = β + w P⁺ x̃ eᵀ,   e = y − βᵀ x̃
///
/// With λ = 1 and w = 1 for every sample this is exactly the ridge solution
/// (X̃ᵀX̃ + I/p₀)⁻¹ (X̃ᵀY + β₀/p₀) started from P = p₀ I and β₀.
///
/// Centred RLS (online.rls_centre = gate, RFWR's centring). The expert regresses on z = [x − c; 1],
/// c = μ_j its gate's mean: z = T x̃ with T = [[I, −c], [0ᵀ, 1]], and βᵀx̃ = β_zᵀz for
///   β_z = S β,   S = T⁻ᵀ = [[I, 0], [cᵀ, 1]]   (beta_to_centred of em.hpp: b₀' = b₀ + cᵀb).
/// β stays stored in x̃ coordinates (model.json, predictions, EM); P is stored as P_z, the matrix of
/// (3.8) in z coordinates (it transforms as the covariance of β: P_z = S P Sᵀ). The step is (3.7)–(3.8)
/// on (β_z, P_z, z) mapped back by S⁻¹ = [[I, 0], [−cᵀ, 1]]:
///   P_z⁺ = (1/λ) (P_z − P_z z zᵀ P_z / (λ/w + zᵀ P_z z))
///   β⁺   = β + S⁻¹ P_z z eᵀ / (λ/w + zᵀ P_z z),   e = y − βᵀx̃ = y − β_zᵀz,
/// S⁻¹ P_z z having the slope rows of P_z z and the bias row (P_z z)_{D+1} − cᵀ (P_z z)_{1..D}.
///
/// RLS is equivariant under such a change of coordinates, so `origin` and `gate` differ in the prior
/// P = p_init·I only (and in round-off): with `origin` it is p_init·S Sᵀ in z coordinates, which ties the
/// intercept at the gate to every slope by |c|, so on raw inputs far from 0 a slope along a direction the
/// expert's data do not vary in absorbs intercept corrections; with `gate` that slope's z component is
/// 0 for every sample, so it keeps its prior, and p_init means the same wherever the data lie. P_z is
/// also far better conditioned than S⁻¹ P_z S⁻ᵀ when |c| is large.
///
/// When the gate's mean moves from c to c' (gate adaptation by day, the night's M-step), P_z is
/// re-expressed exactly: z' = z + [c − c'; 0], β_z' = R β_z and P_z' = R P_z Rᵀ, R = [[I, 0], [(c' − c)ᵀ, 1]].
#include "core/model.hpp"
#include "core/types.hpp"

namespace wsmoe {

/// One RLS step with weight w > 0 and forgetting λ ∈ (0, 1]; updates beta and p in place.
void rls_update(Matrix& beta, Matrix& p, const Eigen::Ref<const Vector>& x_aug,
                const Eigen::Ref<const Vector>& y, double weight, double forgetting);

/// The same step with p in the coordinates of z = [x − centre; 1] (beta stays in those of x̃).
void centred_rls_update(Matrix& beta, Matrix& p, const Eigen::Ref<const Vector>& x_aug,
                        const Eigen::Ref<const Vector>& centre, const Eigen::Ref<const Vector>& y, double weight,
                        double forgetting);

/// P_z ← R P_z Rᵀ for a centre moved by `shift` = c' − c: the same P in the new centre's coordinates.
void recentre_rls(Matrix& p, const Eigen::Ref<const Vector>& shift);

/// After a gate mean of `model`'s expert `e` moved from `old_mean`: re-expresses e.rls_p for the new mean
/// when the model's RLS is centred (nothing for `origin`, whose P does not depend on μ).
void follow_gate_mean(const Model& model, Expert& e, const Vector& old_mean);

/// Re-expresses every expert's rls_p in `centre`'s coordinates and tags `model` with it: from `origin` to
/// `gate` P_z = S P Sᵀ, S = [[I, 0], [μ_jᵀ, 1]] (recentre_rls with shift μ_j), and back with −μ_j. Exact up to
/// round-off, so a model saved by a run with one value continues in a run with the other as it would have.
void express_rls_in(Model& model, RlsCentre centre);

/// The forgetting factor an expert with activation w uses:
/// weighted: 1 − (1 − λ) w (windup-safe); literal: λ.
double effective_forgetting(double lambda, double weight, bool weighted);

}  // namespace wsmoe
