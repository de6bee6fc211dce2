#pragma once
/// Weighted recursive least squares for one linear expert (3.7)–(3.8):
///
///   P⁺ = (1/λ) (P − P x̃ x̃ᵀ P / (λ/w + x̃ᵀ P x̃))
///   β⁺ = β + w P⁺ x̃ eᵀ,   e = y − βᵀ x̃
///
/// With λ = 1 and w = 1 for every sample this is exactly the ridge solution
/// (X̃ᵀX̃ + I/p₀)⁻¹ (X̃ᵀY + β₀/p₀) started from P = p₀ I and β₀.
#include "core/types.hpp"

namespace wsmoe {

/// One RLS step with weight w > 0 and forgetting λ ∈ (0, 1]; updates beta and p in place.
void rls_update(Matrix& beta, Matrix& p, const Eigen::Ref<const Vector>& x_aug,
                const Eigen::Ref<const Vector>& y, double weight, double forgetting);

/// The forgetting factor an expert with activation w uses:
/// weighted: 1 − (1 − λ) w (windup-safe); literal: λ.
double effective_forgetting(double lambda, double weight, bool weighted);

}  // namespace wsmoe
