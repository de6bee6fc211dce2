#include "core/em_init.hpp"

#include <stdexcept>

namespace wsmoe {
namespace {

/// Each input's population variance, with 1 standing in for a constant input.
Vector input_variances(const Matrix& inputs) {
  const Eigen::RowVectorXd mean = inputs.colwise().mean();
  Vector var = ((inputs.rowwise() - mean).array().square().colwise().sum() / static_cast<double>(inputs.rows()))
                   .transpose();
  for (Eigen::Index d = 0; d < var.size(); ++d)
    if (!(var(d) > 0.0)) var(d) = 1.0;
  return var;
}

Matrix even_centres(const Matrix& inputs, int k) {
  const double lo = inputs.col(0).minCoeff();
  const double hi = inputs.col(0).maxCoeff();
  Matrix centres(k, 1);
  for (int j = 0; j < k; ++j) centres(j, 0) = k == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * j / (k - 1.0);
  return centres;
}

Matrix random_centres(const Matrix& inputs, int k, Rng& rng) {
  const auto n = static_cast<int>(inputs.rows());
  const std::vector<int> order = rng.permutation(n);
  Matrix centres(k, inputs.cols());
  for (int j = 0; j < k; ++j) centres.row(j) = inputs.row(order[static_cast<std::size_t>(j % n)]);
  return centres;
}

}  // namespace

Matrix kmeanspp_centres(const Matrix& inputs, int k, Rng& rng) {
  const auto n = inputs.rows();
  const Eigen::RowVectorXd scale = input_variances(inputs).cwiseSqrt().cwiseInverse().transpose();
  const Matrix scaled = inputs.array().rowwise() * scale.array();
  Matrix centres(k, inputs.cols());
  auto first = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n)));
  centres.row(0) = inputs.row(first);
  Vector nearest = (scaled.rowwise() - scaled.row(first)).rowwise().squaredNorm();
  for (int j = 1; j < k; ++j) {
    const double total = nearest.sum();
    Eigen::Index pick = 0;
    if (total > 0.0) {
      double target = rng.uniform() * total;
      for (pick = 0; pick < n - 1; ++pick) {
        target -= nearest(pick);
        if (target < 0.0) break;
      }
    } else {
      pick = static_cast<Eigen::Index>(rng.below(static_cast<std::uint64_t>(n)));
    }
    centres.row(j) = inputs.row(pick);
    nearest = nearest.cwiseMin((scaled.rowwise() - scaled.row(pick)).rowwise().squaredNorm());
  }
  return centres;
}

Model initial_em_model(const Data& data, const EmOptions& options, Rng& rng) {
  if (data.size() == 0) throw std::invalid_argument("em: no training data");
  if (options.experts < 1) throw std::invalid_argument("em.experts must be at least 1");
  const int k = options.experts;
  const auto d = data.input_dim();
  const auto m = data.output_dim();
  Matrix centres;
  switch (options.init) {
    case EmInit::even: centres = d == 1 ? even_centres(data.inputs, k) : kmeanspp_centres(data.inputs, k, rng); break;
    case EmInit::kmeanspp: centres = kmeanspp_centres(data.inputs, k, rng); break;
    case EmInit::random: centres = random_centres(data.inputs, k, rng); break;
  }
  Vector gate_var;
  if (const auto* rule = std::get_if<GateVarianceRule>(&options.gate_variance)) {
    const double divisor = *rule == GateVarianceRule::auto_ ? k : static_cast<double>(d);
    gate_var = input_variances(data.inputs) / divisor;
  } else {
    gate_var = Vector::Constant(d, std::get<double>(options.gate_variance));
  }
  Model model(static_cast<int>(d), static_cast<int>(m));
  for (int j = 0; j < k; ++j) {
    Expert e;
    e.alpha = 1.0 / k;
    e.gate = Gaussian(centres.row(j).transpose(), gate_var.asDiagonal().toDenseMatrix());
    e.beta.resize(d + 1, m);
    for (Eigen::Index i = 0; i < e.beta.size(); ++i)
      e.beta.data()[i] = rng.uniform(-options.expert_init_range, options.expert_init_range);
    e.variance = options.expert_variance;
    e.rls_p = Matrix::Identity(d + 1, d + 1);
    model.add_expert(std::move(e));
  }
  return model;
}

}  // namespace wsmoe
