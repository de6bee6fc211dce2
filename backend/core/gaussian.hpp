#pragma once
/// Multivariate normal densities in log space, through Cholesky factors.
///
///   log N(x; μ, Σ) = −½ (D log 2π + log det Σ + ‖L⁻¹(x − μ)‖²),  Σ = L Lᵀ    (2.5)
///
/// (The thesis' (4.6)/(4.7) print (2α)^{n/2}; it is (2π)^{n/2}.)
/// A covariance that does not factorise (singular, or not positive definite
/// through rounding) gets the smallest ridge ρ·I, ρ = 1e-12·(tr Σ / D) × 10^i,
/// that makes it factorise; the ridge added is reported, and none is added to
/// a covariance that factorises, so plain EM keeps its monotone ascent.
#include <span>

#include "core/types.hpp"

namespace wsmoe {

/// log Σ exp(v_i), exact for −∞ entries; −∞ for an empty or all −∞ input.
double log_sum_exp(const Eigen::Ref<const Vector>& values);

/// log Σ_k exp(M_nk) for every row n of M.
Vector row_log_sum_exp(const Matrix& values);

/// A Gaussian with its covariance kept factorised.
class Gaussian {
 public:
  Gaussian() = default;
  Gaussian(Vector mean, const Matrix& covariance);

  [[nodiscard]] const Vector& mean() const { return mean_; }
  [[nodiscard]] const Matrix& covariance() const { return covariance_; }
  [[nodiscard]] Eigen::Index dim() const { return mean_.size(); }
  /// log det Σ, from the Cholesky diagonal: 2 Σ log L_ii.
  [[nodiscard]] double log_det() const { return log_det_; }
  /// The lower Cholesky factor L of Σ.
  [[nodiscard]] const Matrix& cholesky() const { return cholesky_; }

  void set_mean(const Vector& mean) { mean_ = mean; }
  /// Sets Σ and refactorises it; returns the ridge that had to be added (0 normally).
  double set_covariance(const Matrix& covariance);
  /// Sets Σ only if it factorises as it is (no ridge); returns whether it did.
  bool try_set_covariance(const Matrix& covariance);

  /// Squared Mahalanobis distance (x − μ)ᵀ Σ⁻¹ (x − μ).
  [[nodiscard]] double mahalanobis2(const Eigen::Ref<const Vector>& x) const;
  /// log N(x; μ, Σ) (2.5).
  [[nodiscard]] double log_density(const Eigen::Ref<const Vector>& x) const;
  /// log N(x_n; μ, Σ) for every row x_n of `inputs`, through one triangular solve.
  [[nodiscard]] Vector log_density_rows(const Matrix& inputs) const;

 private:
  Vector mean_;
  Matrix covariance_;
  Matrix cholesky_;
  double log_det_ = 0.0;
};

/// KL(N(μ_p, Σ_p) ‖ N(μ_q, Σ_q)) =
///   ½ [tr(Σ_q⁻¹ Σ_p) + (μ_q − μ_p)ᵀ Σ_q⁻¹ (μ_q − μ_p) − D + log det Σ_q − log det Σ_p].
double kl_divergence(const Gaussian& p, const Gaussian& q);

/// log of the χ² survival function, log P(χ²_dof > value), for the scale-free
/// split test; accurate far into the tail (computed as the regularised upper
/// incomplete gamma function Q(dof/2, value/2) in log space).
double log_chi2_survival(double value, int dof);

/// log N(y; mean, variance·I) for an M-dimensional y.
double log_isotropic_normal(const Eigen::Ref<const Vector>& y, const Eigen::Ref<const Vector>& mean,
                            double variance);

}  // namespace wsmoe
