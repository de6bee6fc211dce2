// Standardisation: training statistics, the round trip, and metrics back in the original units.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "experiment/standardize.hpp"

using namespace wsmoe;

namespace {

/// Four points; input column 1 and nothing else is constant. Two outputs.
Data sample() {
  Data data;
  data.inputs.resize(4, 2);
  data.targets.resize(4, 2);
  data.inputs << 1, 5,  //
      2, 5,             //
      3, 5,             //
      6, 5;
  data.targets << 0, -1,  //
      2, -1,              //
      4, 3,               //
      10, 3;
  return data;
}

/// One expert (gating 1 everywhere) in z units: ŷ_z = β ᵀ [x_z; 1], noise σ² = 0.5.
Model one_expert_model() {
  Model model(2, 2);
  Expert e;
  e.gate = Gaussian(Vector::Zero(2), Matrix::Identity(2, 2));
  e.beta.resize(3, 2);
  e.beta << 0.9, -0.2,  //
      0.3, 0.1,         //
      0.05, 0.4;
  e.variance = 0.5;
  model.add_expert(e);
  return model;
}

}  // namespace

TEST_CASE("fit takes column means and population standard deviations; a constant column gets 1") {
  const Standardizer s = Standardizer::fit(sample());
  CHECK(s.input_mean(0) == doctest::Approx(3.0));
  CHECK(s.input_mean(1) == 5.0);
  CHECK(s.input_std(0) == doctest::Approx(std::sqrt(3.5)));  // (4 + 1 + 0 + 9) / 4
  CHECK(s.input_std(1) == 1.0);
  CHECK(s.output_mean(0) == doctest::Approx(4.0));
  CHECK(s.output_mean(1) == doctest::Approx(1.0));
  CHECK(s.output_std(0) == doctest::Approx(std::sqrt(14.0)));  // (16 + 4 + 0 + 36) / 4
  CHECK(s.output_std(1) == doctest::Approx(2.0));
  CHECK(s.log_jacobian() == doctest::Approx(-std::log(std::sqrt(14.0)) - std::log(2.0)));
  CHECK_THROWS_AS(Standardizer::fit(Data{Matrix(0, 2), Matrix(0, 1)}), std::invalid_argument);
}

TEST_CASE("apply gives z-scores and outputs_back undoes them") {
  const Data data = sample();
  const Standardizer s = Standardizer::fit(data);
  const Data z = s.apply(data);
  CHECK(z.inputs.col(0).mean() == doctest::Approx(0.0));
  CHECK(z.inputs.col(0).squaredNorm() / 4.0 == doctest::Approx(1.0));
  CHECK(z.inputs.col(1).cwiseAbs().maxCoeff() == 0.0);  // constant column: x − mean, unscaled
  CHECK(z.targets(3, 0) == doctest::Approx(6.0 / std::sqrt(14.0)));
  CHECK(z.targets(0, 1) == doctest::Approx(-1.0));
  CHECK((s.inputs(data.inputs) - z.inputs).cwiseAbs().maxCoeff() == 0.0);
  CHECK((s.outputs_back(z.targets) - data.targets).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("predictions and metrics in original units equal a hand computation") {
  const Data data = sample();
  const Standardizer s = Standardizer::fit(data);
  const Model model = one_expert_model();
  const Expert& e = model.expert(0);

  // By hand: ŷ = μ_y + s_y ⊙ ŷ_z, and with a single expert
  // log p(y|x) = Σ_m log N(y_m; ŷ_m, s_m² σ²).
  double ll = 0.0;
  double squared = 0.0;
  Matrix expected(4, 2);
  for (Eigen::Index n = 0; n < 4; ++n) {
    Vector xz(2);
    for (Eigen::Index d = 0; d < 2; ++d) xz(d) = (data.inputs(n, d) - s.input_mean(d)) / s.input_std(d);
    for (Eigen::Index m = 0; m < 2; ++m) {
      const double yz = e.beta(0, m) * xz(0) + e.beta(1, m) * xz(1) + e.beta(2, m);
      const double y_hat = s.output_mean(m) + s.output_std(m) * yz;
      const double variance = s.output_std(m) * s.output_std(m) * e.variance;
      const double r = data.targets(n, m) - y_hat;
      expected(n, m) = y_hat;
      ll += -0.5 * std::log(2.0 * std::numbers::pi * variance) - r * r / (2.0 * variance);
      squared += r * r;
    }
  }
  const Matrix predicted = predict_original(model, &s, data.inputs);
  CHECK((predicted - expected).cwiseAbs().maxCoeff() < 1e-12);

  const Evaluation result = evaluate_original(model, &s, data);
  CHECK(result.log_likelihood == doctest::Approx(ll).epsilon(1e-12));
  CHECK(result.mse == doctest::Approx(squared / 8.0).epsilon(1e-12));
  CHECK(result.rmse == doctest::Approx(std::sqrt(squared / 8.0)).epsilon(1e-12));
  // The identity it rests on: LL in original units = LL_z + N·log_jacobian.
  CHECK(result.log_likelihood ==
        doctest::Approx(model.log_likelihood(s.apply(data)) + 4.0 * s.log_jacobian()).epsilon(1e-12));
}

TEST_CASE("without a standardizer the plain predictions and metrics are used") {
  const Data data = sample();
  const Model model = one_expert_model();
  CHECK(predict_original(model, nullptr, data.inputs) == model.predict_rows(data.inputs));
  const Evaluation plain = evaluate(model, data);
  const Evaluation result = evaluate_original(model, nullptr, data);
  CHECK(result.log_likelihood == plain.log_likelihood);
  CHECK(result.rmse == plain.rmse);
  CHECK(result.mse == plain.mse);
  // ...which differ from the standardised ones on this data.
  const Standardizer s = Standardizer::fit(data);
  CHECK(evaluate_original(model, &s, data).rmse != doctest::Approx(plain.rmse));
}

TEST_CASE("data with other columns than the statistics is rejected") {
  const Standardizer s = Standardizer::fit(sample());
  CHECK_THROWS_AS((void)s.inputs(Matrix::Zero(3, 3)), std::invalid_argument);
  CHECK_THROWS_AS((void)s.outputs_back(Matrix::Zero(3, 1)), std::invalid_argument);
  CHECK_THROWS_AS((void)s.apply(Data{Matrix::Zero(2, 2), Matrix::Zero(2, 3)}), std::invalid_argument);
}
