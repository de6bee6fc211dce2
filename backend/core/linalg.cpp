#include "core/linalg.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace wsmoe {
namespace {

bool usable(const Eigen::LLT<Matrix>& llt) {
  if (llt.info() != Eigen::Success) return false;
  const auto diag = llt.matrixLLT().diagonal().array();
  return (diag > 0.0).all() && diag.isFinite().all();
}

}  // namespace

double factorise_with_ridge(Matrix& a, Eigen::LLT<Matrix>& llt) {
  llt.compute(a);
  if (usable(llt)) return 0.0;
  const auto n = a.rows();
  double scale = a.diagonal().cwiseAbs().sum() / static_cast<double>(n);
  if (!(scale > 0.0) || !std::isfinite(scale)) scale = 1.0;
  for (double ridge = 1e-12 * scale; std::isfinite(ridge); ridge *= 10.0) {
    llt.compute(a + ridge * Matrix::Identity(n, n));
    if (usable(llt)) {
      a.diagonal().array() += ridge;
      return ridge;
    }
  }
  throw std::runtime_error("matrix cannot be factorised (non-finite entries?)");
}

Matrix solve_spd(Matrix a, const Matrix& b) {
  Eigen::LLT<Matrix> llt;
  factorise_with_ridge(a, llt);
  return llt.solve(b);
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

bool same_bits(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (!same_bits(a(i, j), b(i, j))) return false;
  return true;
}

}  // namespace wsmoe
