#pragma once
/// Small dense solves shared by the Gaussians and the least-squares steps.
#include "core/types.hpp"

namespace wsmoe {

/// Cholesky factorisation of a symmetric matrix that may be singular: when A
/// does not factorise, the smallest ridge ρ = 1e-12·(tr A / n)·10^i that makes
/// A + ρI factorise is added (to `a` itself). Returns ρ (0 for a matrix that
/// factorises as it is). Throws std::runtime_error if nothing finite helps.
double factorise_with_ridge(Matrix& a, Eigen::LLT<Matrix>& llt);

/// Solves A X = B for a symmetric positive semi-definite A (ridge as above when singular).
Matrix solve_spd(Matrix a, const Matrix& b);

/// Whether `a` and `b` have the same bits (−0 differs from +0, a NaN equals the same NaN): a deterministic
/// computation gives the same result from both.
bool same_bits(double a, double b);
/// The same for every value, and the same shape.
bool same_bits(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b);

}  // namespace wsmoe
