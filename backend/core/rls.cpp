#include "core/rls.hpp"

namespace wsmoe {

void rls_update(Matrix& beta, Matrix& p, const Eigen::Ref<const Vector>& x_aug,
                const Eigen::Ref<const Vector>& y, double weight, double forgetting) {
  // Without temporaries: this runs for every active expert on every sample of the day.
  thread_local Vector px, gain;
  const Eigen::Index n = x_aug.size();
  px.resize(n);
  gain.resize(n);
  px.noalias() = p * x_aug;
  const double denominator = forgetting / weight + x_aug.dot(px);
  // (3.8) on the lower triangle, mirrored: P stays exactly symmetric.
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j; i < n; ++i) p(j, i) = p(i, j) = (p(i, j) - px(i) * px(j) / denominator) / forgetting;
  gain.noalias() = p * x_aug;
  for (Eigen::Index m = 0; m < y.size(); ++m) {
    const double error = y(m) - beta.col(m).dot(x_aug);  // e_cv of (3.8), with the old β
    beta.col(m) += (weight * error) * gain;                // (3.7)
  }
}

double effective_forgetting(double lambda, double weight, bool weighted) {
  return weighted ? 1.0 - (1.0 - lambda) * weight : lambda;
}

}  // namespace wsmoe
