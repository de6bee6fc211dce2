#pragma once
/// A random mixture and data for the tests of the passes (batch.hpp) and what is built on them.
#include <cmath>
#include <cstdint>

#include "core/model.hpp"
#include "core/rng.hpp"
#include "core/types.hpp"

namespace wsmoe::testing {

struct RandomMixture {
  Data data;
  Model model;
};

/// n points in [−1, 1]^D with M outputs (y = sin 3x₁ + N(0, 0.1²)) and k experts on random points, gates
/// of variance `spread` (1e-5: narrow gates, nearly every pair negligible; 10: none), a third correlated;
/// half the experts with σ² = 1e-4, so that their expert terms reach far above 0.
inline RandomMixture random_mixture(Eigen::Index n, int d, int m, int k, double spread, std::uint64_t seed) {
  Rng rng(seed);
  RandomMixture p{{Matrix(n, d), Matrix(n, m)}, Model(d, m)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) p.data.inputs(i, j) = rng.uniform(-1.0, 1.0);
    for (int o = 0; o < m; ++o) p.data.targets(i, o) = std::sin(3.0 * p.data.inputs(i, 0)) + 0.1 * rng.normal();
  }
  for (int j = 0; j < k; ++j) {
    Expert e;
    e.alpha = rng.uniform(0.5, 1.5);
    Matrix a = Matrix::Identity(d, d) * std::sqrt(spread);
    if (j % 3 == 0) a(d - 1, 0) = 0.5 * std::sqrt(spread);
    e.gate = Gaussian(p.data.inputs.row(rng.below(static_cast<std::uint64_t>(n))).transpose(), a * a.transpose());
    e.beta = Matrix(d + 1, m);
    for (Eigen::Index i = 0; i < e.beta.size(); ++i) e.beta.data()[i] = rng.uniform(-1.0, 1.0);
    e.variance = j % 2 == 0 ? 0.2 : 1e-4;
    e.rls_p = Matrix::Identity(d + 1, d + 1);
    p.model.add_expert(e);
  }
  p.model.normalise_priors();
  return p;
}

}  // namespace wsmoe::testing
