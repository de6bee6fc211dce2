#include "core/online_experts.hpp"

#include "core/log_space.hpp"

#include <cmath>
#include <limits>

namespace wsmoe {
namespace {

constexpr double kLog2Pi = 1.8378770664093454835606594728112;  // log(2π)

}  // namespace

OnlineExperts::OnlineExperts(Model& model)
    : owner_(&model), d_(model.input_dim()), m_(model.output_dim()), experts_(std::move(model.experts())) {
  model.experts().clear();
  try {
    resize_packed(size());
    for (int k = 0; k < size(); ++k) pack(k);
  } catch (...) {  // no destructor runs: give the experts back here
    model.experts() = std::move(experts_);
    throw;
  }
}

OnlineExperts::OnlineExperts(const Model& model)
    : owner_(nullptr), d_(model.input_dim()), m_(model.output_dim()), experts_(model.experts()) {
  resize_packed(size());
  for (int k = 0; k < size(); ++k) pack(k);
}

OnlineExperts::~OnlineExperts() {
  if (owner_ == nullptr) return;
  for (int k = 0; k < size(); ++k) {
    Expert& e = expert(k);
    e.alpha = alpha_(k);
    e.rls_denominator = denominator_(k);
    e.swa = swa_(k);
  }
  owner_->experts() = std::move(experts_);
}

void OnlineExperts::resize_packed(int k) {
  const Eigen::Index triangle = static_cast<Eigen::Index>(d_) * (d_ + 1) / 2;
  mean_.conservativeResize(k, d_);
  precision_factor_.conservativeResize(k, triangle);
  beta_.conservativeResize(k, static_cast<Eigen::Index>(d_ + 1) * m_);
  for (Eigen::ArrayXd* a :
       {&half_neg_log_det_, &log_variance_, &inv_variance_, &alpha_, &denominator_, &swa_})
    a->conservativeResize(k);
}

void OnlineExperts::refresh_gate(int k) {
  const Gaussian& gate = expert(k).gate;
  mean_.row(k) = gate.mean().transpose().array();
  const Matrix inverse =
      gate.cholesky().triangularView<Eigen::Lower>().solve(Matrix::Identity(d_, d_));  // W_k = L_k⁻¹
  Eigen::Index t = 0;
  for (int a = 0; a < d_; ++a)
    for (int b = 0; b <= a; ++b) precision_factor_(k, t++) = inverse(a, b);
  half_neg_log_det_(k) = -0.5 * gate.log_det();
}

void OnlineExperts::refresh_beta(int k) {
  const Matrix& beta = expert(k).beta;
  for (int m = 0; m < m_; ++m)
    for (int i = 0; i <= d_; ++i) beta_(k, m * (d_ + 1) + i) = beta(i, m);
}

void OnlineExperts::pack(int k) {
  const Expert& e = expert(k);
  alpha_(k) = e.alpha;
  denominator_(k) = e.rls_denominator;
  swa_(k) = e.swa;
  log_variance_(k) = std::log(e.variance);
  inv_variance_(k) = 1.0 / e.variance;
  refresh_gate(k);
  refresh_beta(k);
}

void OnlineExperts::add(Expert expert) {
  const int k = size();
  resize_packed(k + 1);
  experts_.push_back(std::move(expert));
  pack(k);
}

void OnlineExperts::squared_distances(const double* x, Eigen::ArrayXd& out) {
  out = (x[0] - mean_.col(0)).square();
  for (int i = 1; i < d_; ++i) out += (x[i] - mean_.col(i)).square();
}

void OnlineExperts::mahalanobis2(const double* x, Eigen::ArrayXd& out) {
  difference_.resize(size(), d_);
  for (int i = 0; i < d_; ++i) difference_.col(i) = x[i] - mean_.col(i);
  out.setZero(size());
  Eigen::Index t = 0;
  for (int a = 0; a < d_; ++a) {  // z_a = Σ_{b ≤ a} W_ab (x_b − μ_b), d² = Σ_a z_a²
    component_ = precision_factor_.col(t++) * difference_.col(0);
    for (int b = 1; b <= a; ++b) component_ += precision_factor_.col(t++) * difference_.col(b);
    out += component_.square();
  }
}

double OnlineExperts::responsibilities(const double* x, const double* y, Eigen::ArrayXd& out) {
  if (size() == 0) {
    out.resize(0);
    return -std::numeric_limits<double>::infinity();
  }
  mahalanobis2(x, out);
  squared_error_.setZero(size());
  for (int m = 0; m < m_; ++m) {  // ‖y − β_kᵀx̃‖²
    const Eigen::Index first = static_cast<Eigen::Index>(m) * (d_ + 1);
    component_ = y[m] - beta_.col(first + d_);
    for (int i = 0; i < d_; ++i) component_ -= beta_.col(first + i) * x[i];
    squared_error_ += component_.square();
  }
  out = alpha_.max(std::numeric_limits<double>::min()).log() + half_neg_log_det_ -
        (0.5 * m_) * log_variance_ - 0.5 * (out + squared_error_ * inv_variance_) -
        0.5 * static_cast<double>(d_ + m_) * kLog2Pi;  // (2.12), unnormalised
  const double top = out.maxCoeff();
  if (!std::isfinite(top)) {  // no expert explains the sample: NaN, for the run's numerical guard
    out.setConstant(std::numeric_limits<double>::quiet_NaN());
    return top;
  }
  out -= top;
  flushed_exp(out.data(), out.data(), out.size());
  const double total = out.sum();
  out /= total;
  return top + std::log(total);
}

}  // namespace wsmoe
