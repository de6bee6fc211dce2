#include "core/rls.hpp"

namespace wsmoe {
namespace {

/// (3.7)–(3.8) with p in the coordinates of z and beta in those of x_aug (the same array for `origin`);
/// with a centre (D values) the gain P z is mapped back to x̃ coordinates by S⁻¹ (rls.hpp).
///
/// Plain loops over the (D+1)² values, without temporaries: this runs for every active expert on
/// every sample of the day, where Eigen's general kernels cost more in set-up than in arithmetic.
void rls_step(Matrix& beta, Matrix& p, const double* z, const double* x, const double* centre, Eigen::Index n,
              const Eigen::Ref<const Vector>& y, double weight, double forgetting) {
  thread_local Vector p_z;
  p_z.resize(n);
  double* pz = p_z.data();
  double* pm = p.data();  // column-major, symmetric
  double quadratic = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double sum = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) sum += pm[i + j * n] * z[j];
    pz[i] = sum;
    quadratic += z[i] * sum;
  }
  const double denominator = forgetting / weight + quadratic;
  // (3.8) on the lower triangle, mirrored: P stays exactly symmetric.
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j; i < n; ++i)
      pm[i + j * n] = pm[j + i * n] = (pm[i + j * n] - pz[i] * pz[j] / denominator) / forgetting;
  if (centre != nullptr) {  // S⁻¹ P z: the bias row less cᵀ times the slope rows
    double shift = 0.0;
    for (Eigen::Index i = 0; i + 1 < n; ++i) shift += centre[i] * pz[i];
    pz[n - 1] -= shift;
  }
  // (3.7): w P⁺z = w (P z − P z (zᵀP z) / den) / λ = P z / den, since den − zᵀP z = λ / w.
  for (Eigen::Index m = 0; m < y.size(); ++m) {
    double* b = beta.col(m).data();
    double predicted = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) predicted += b[i] * x[i];
    const double error = (y(m) - predicted) / denominator;  // e_cv of (3.8), with the old β
    for (Eigen::Index i = 0; i < n; ++i) b[i] += error * pz[i];
  }
}

}  // namespace

void rls_update(Matrix& beta, Matrix& p, const Eigen::Ref<const Vector>& x_aug,
                const Eigen::Ref<const Vector>& y, double weight, double forgetting) {
  rls_step(beta, p, x_aug.data(), x_aug.data(), nullptr, x_aug.size(), y, weight, forgetting);
}

void centred_rls_update(Matrix& beta, Matrix& p, const Eigen::Ref<const Vector>& x_aug,
                        const Eigen::Ref<const Vector>& centre, const Eigen::Ref<const Vector>& y, double weight,
                        double forgetting) {
  thread_local Vector z;
  const Eigen::Index d = centre.size();
  z.resize(d + 1);
  z.head(d) = x_aug.head(d) - centre;
  z(d) = 1.0;
  rls_step(beta, p, z.data(), x_aug.data(), centre.data(), d + 1, y, weight, forgetting);
}

void recentre_rls(Matrix& p, const Eigen::Ref<const Vector>& shift) {
  const Eigen::Index d = shift.size();
  // R P Rᵀ with R = I + e_bias [shiftᵀ 0]: the bias row and column gain shiftᵀ times the slope block.
  const Vector slope_bias = p.topLeftCorner(d, d) * shift;  // P_xx s
  const double bias = p(d, d) + 2.0 * shift.dot(p.col(d).head(d)) + shift.dot(slope_bias);
  p.col(d).head(d) += slope_bias;
  p.row(d).head(d) = p.col(d).head(d).transpose();
  p(d, d) = bias;
}

void follow_gate_mean(const Model& model, Expert& e, const Vector& old_mean) {
  if (model.rls_centre() == RlsCentre::gate && e.rls_p.size() > 0) recentre_rls(e.rls_p, e.gate.mean() - old_mean);
}

void express_rls_in(Model& model, RlsCentre centre) {
  if (model.rls_centre() != centre) {
    const double sign = centre == RlsCentre::gate ? 1.0 : -1.0;  // origin → gate adds μ_j to the bias row
    for (Expert& e : model.experts())
      if (e.rls_p.size() > 0) recentre_rls(e.rls_p, sign * e.gate.mean());
  }
  model.set_rls_centre(centre);
}

double effective_forgetting(double lambda, double weight, bool weighted) {
  return weighted ? 1.0 - (1.0 - lambda) * weight : lambda;
}

}  // namespace wsmoe
