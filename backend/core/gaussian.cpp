#include "core/gaussian.hpp"

#include "core/linalg.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace wsmoe {
namespace {

/// log Γ(a) for a > 0. std::lgamma writes the global `signgam` (POSIX), a data race when trials or runs
/// learn in parallel; lgamma_r computes the same value into a local sign instead.
double log_gamma(double a) {
  int sign = 0;
  return ::lgamma_r(a, &sign);
}


constexpr double kLog2Pi = 1.8378770664093454835606594728112;  // log(2π)
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

/// log Γ(a) Q(a, x) by Lentz's continued fraction (x ≥ a + 1).
double log_upper_gamma_cf(double a, double x) {
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / tiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return -x + a * std::log(x) + std::log(h);
}

/// Regularised lower incomplete gamma P(a, x) by its series (x < a + 1).
double lower_gamma_series(double a, double x) {
  double sum = 1.0 / a;
  double term = sum;
  for (int n = 1; n < 10000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - log_gamma(a) + std::log(sum));
}

}  // namespace

double log_sum_exp(const Eigen::Ref<const Vector>& values) {
  if (values.size() == 0) return kNegInf;
  const double top = values.maxCoeff();
  if (!std::isfinite(top)) return top;  // all −∞ (or a +∞/NaN that the caller must see)
  return top + std::log((values.array() - top).exp().sum());
}

Vector row_log_sum_exp(const Matrix& values) {
  Vector out(values.rows());
  for (Eigen::Index n = 0; n < values.rows(); ++n) out(n) = log_sum_exp(values.row(n).transpose());
  return out;
}

Gaussian::Gaussian(Vector mean, const Matrix& covariance) : mean_(std::move(mean)) {
  set_covariance(covariance);
}

double Gaussian::set_covariance(const Matrix& covariance) {
  if (covariance.rows() != mean_.size() || covariance.cols() != mean_.size())
    throw std::invalid_argument("Gaussian: covariance does not match the mean's dimension");
  covariance_ = 0.5 * (covariance + covariance.transpose());
  Eigen::LLT<Matrix> llt;
  const double ridge = factorise_with_ridge(covariance_, llt);
  cholesky_ = llt.matrixL();
  log_det_ = 2.0 * cholesky_.diagonal().array().log().sum();
  return ridge;
}

bool Gaussian::try_set_covariance(const Matrix& covariance) {
  const Matrix symmetric = 0.5 * (covariance + covariance.transpose());
  Eigen::LLT<Matrix> llt(symmetric);
  if (llt.info() != Eigen::Success) return false;
  const Matrix lower = llt.matrixL();
  const auto diag = lower.diagonal().array();
  if (!(diag > 0.0).all() || !diag.isFinite().all()) return false;
  covariance_ = symmetric;
  cholesky_ = lower;
  log_det_ = 2.0 * cholesky_.diagonal().array().log().sum();
  return true;
}

double Gaussian::mahalanobis2(const Eigen::Ref<const Vector>& x) const {
  // ‖L⁻¹(x − μ)‖² by forward substitution, without allocating for D ≤ 32 (the per-sample online path).
  const Eigen::Index d = mean_.size();
  constexpr Eigen::Index kOnStack = 32;
  double on_stack[kOnStack];
  std::vector<double> on_heap;
  double* z = on_stack;
  if (d > kOnStack) {
    on_heap.resize(static_cast<std::size_t>(d));
    z = on_heap.data();
  }
  const double* l = cholesky_.data();
  double q = 0.0;
  for (Eigen::Index i = 0; i < d; ++i) {
    double s = x(i) - mean_(i);
    for (Eigen::Index j = 0; j < i; ++j) s -= l[i + j * d] * z[j];
    z[i] = s / l[i + i * d];
    q += z[i] * z[i];
  }
  return q;
}

double Gaussian::log_density(const Eigen::Ref<const Vector>& x) const {
  const auto dim = static_cast<double>(mean_.size());
  return -0.5 * (dim * kLog2Pi + log_det_ + mahalanobis2(x));
}

Vector Gaussian::log_density_rows(const Matrix& inputs) const {
  const Matrix z = cholesky_.triangularView<Eigen::Lower>().solve((inputs.rowwise() - mean_.transpose()).transpose());
  const auto dim = static_cast<double>(mean_.size());
  return (-0.5 * (dim * kLog2Pi + log_det_)) - 0.5 * z.colwise().squaredNorm().transpose().array();
}

double kl_divergence(const Gaussian& p, const Gaussian& q) {
  const auto lq = q.cholesky().triangularView<Eigen::Lower>();
  // tr(Σ_q⁻¹ Σ_p) = ‖L_q⁻¹ L_p‖²_F
  const double trace_term = lq.solve(p.cholesky()).squaredNorm();
  const double mean_term = q.mahalanobis2(p.mean());
  const auto dim = static_cast<double>(p.dim());
  return 0.5 * (trace_term + mean_term - dim + q.log_det() - p.log_det());
}

double log_chi2_survival(double value, int dof) {
  if (value <= 0.0) return 0.0;
  const double a = 0.5 * dof;
  const double x = 0.5 * value;
  if (x < a + 1.0) return std::log1p(-lower_gamma_series(a, x));
  return log_upper_gamma_cf(a, x) - log_gamma(a);
}

double log_isotropic_normal(const Eigen::Ref<const Vector>& y, const Eigen::Ref<const Vector>& mean,
                            double variance) {
  const auto dim = static_cast<double>(y.size());
  return -0.5 * (dim * (kLog2Pi + std::log(variance)) + (y - mean).squaredNorm() / variance);
}

}  // namespace wsmoe
