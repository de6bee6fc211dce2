#include "core/rls.hpp"

namespace wsmoe {

void rls_update(Matrix& beta, Matrix& p, const Eigen::Ref<const Vector>& x_aug,
                const Eigen::Ref<const Vector>& y, double weight, double forgetting) {
  const Vector error = y - beta.transpose() * x_aug;       // e_cv of (3.8), with the old β
  const Vector px = p * x_aug;
  const double denominator = forgetting / weight + x_aug.dot(px);
  p = (p - (px * px.transpose()) / denominator) / forgetting;  // (3.8)
  p = 0.5 * (p + p.transpose());                               // keep P symmetric under rounding
  beta.noalias() += weight * (p * x_aug) * error.transpose();  // (3.7)
}

double effective_forgetting(double lambda, double weight, bool weighted) {
  return weighted ? 1.0 - (1.0 - lambda) * weight : lambda;
}

}  // namespace wsmoe
