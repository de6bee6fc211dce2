#include "core/replay.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/pruning.hpp"

namespace wsmoe {

Data replay_points(const Model& model, const Data& today, Eigen::Index validation_points, double weight, Rng& rng) {
  Data none{Matrix(0, model.input_dim()), Matrix(0, model.output_dim())};
  if (!(weight > 0.0) || model.empty() || validation_points <= 0 || today.size() == 0) return none;
  const Vector coverage = gate_coverage(model, today);
  std::vector<int> uncovered;
  std::vector<double> cumulative;  // α summed over the uncovered experts so far, for drawing one
  double uncovered_mass = 0.0, covered_mass = 0.0;
  for (int k = 0; k < model.size(); ++k) {
    if (coverage(k) < 1.0) {
      uncovered.push_back(k);
      cumulative.push_back(uncovered_mass += model.expert(k).alpha);
    } else {
      covered_mass += model.expert(k).alpha;
    }
  }
  if (uncovered.empty() || !(uncovered_mass > 0.0) || !(covered_mass > 0.0)) return none;
  const double wanted = weight * static_cast<double>(validation_points) * uncovered_mass / covered_mass;
  const auto count = static_cast<Eigen::Index>(std::min(std::round(wanted), static_cast<double>(kMaxReplayPoints)));
  if (count <= 0) return none;

  const int d = model.input_dim();
  Matrix inputs(count, d);
  Vector z(d);
  for (Eigen::Index i = 0; i < count; ++i) {
    const double u = rng.uniform() * uncovered_mass;  // the expert whose share of the mass u falls in
    const auto above = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    const std::size_t pick = std::min(static_cast<std::size_t>(above - cumulative.begin()), uncovered.size() - 1);
    const Gaussian& gate = model.expert(uncovered[pick]).gate;
    for (int j = 0; j < d; ++j) z(j) = rng.normal();
    inputs.row(i) = (gate.mean() + gate.cholesky() * z).transpose();
  }
  Matrix targets = model.predict_rows(inputs);
  return {std::move(inputs), std::move(targets)};
}

}  // namespace wsmoe
