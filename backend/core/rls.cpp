#include "core/rls.hpp"

namespace wsmoe {

void rls_update(Matrix& beta, Matrix& p, const Eigen::Ref<const Vector>& x_aug,
                const Eigen::Ref<const Vector>& y, double weight, double forgetting) {
  // Plain loops over the (D+1)² values, without temporaries: this runs for every active expert on
  // every sample of the day, where Eigen's general kernels cost more in set-up than in arithmetic.
  thread_local Vector p_x;
  const Eigen::Index n = x_aug.size();
  p_x.resize(n);
  double* px = p_x.data();
  const double* x = x_aug.data();
  double* pm = p.data();  // column-major, symmetric
  double quadratic = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double sum = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) sum += pm[i + j * n] * x[j];
    px[i] = sum;
    quadratic += x[i] * sum;
  }
  const double denominator = forgetting / weight + quadratic;
  // (3.8) on the lower triangle, mirrored: P stays exactly symmetric.
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j; i < n; ++i)
      pm[i + j * n] = pm[j + i * n] = (pm[i + j * n] - px[i] * px[j] / denominator) / forgetting;
  // (3.7): w P⁺x̃ = w (P x̃ − P x̃ (x̃ᵀP x̃) / den) / λ = P x̃ / den, since den − x̃ᵀP x̃ = λ / w.
  for (Eigen::Index m = 0; m < y.size(); ++m) {
    double* b = beta.col(m).data();
    double predicted = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) predicted += b[i] * x[i];
    const double error = (y(m) - predicted) / denominator;  // e_cv of (3.8), with the old β
    for (Eigen::Index i = 0; i < n; ++i) b[i] += error * px[i];
  }
}

double effective_forgetting(double lambda, double weight, bool weighted) {
  return weighted ? 1.0 - (1.0 - lambda) * weight : lambda;
}

}  // namespace wsmoe
