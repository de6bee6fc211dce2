#include "core/online.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/rls.hpp"

namespace wsmoe {

bool OnlineLearner::needs_new_expert(const Model& model, const Eigen::Ref<const Vector>& x) const {
  if (model.empty()) return true;
  const double log_threshold = std::log(options_.splitting_threshold);
  const auto dim = static_cast<double>(x.size());
  const double v = options_.gate_variance;
  const double initial_log_norm = -0.5 * dim * std::log(2.0 * std::numbers::pi * v);
  const bool initial = options_.split_covariance == SplitCovariance::initial;
  for (const auto& e : model.experts()) {
    const double mahalanobis2 = initial ? (x - e.gate.mean()).squaredNorm() / v : e.gate.mahalanobis2(x);
    const double log_score = options_.split_test == SplitTest::density
                                 ? (initial ? initial_log_norm - 0.5 * mahalanobis2 : e.gate.log_density(x))
                                 : log_chi2_survival(mahalanobis2, model.input_dim());
    if (log_score >= log_threshold) return false;
  }
  return true;
}

void OnlineLearner::add_expert(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y,
                               Rng& rng) const {
  const auto d = x.size();
  const auto m = y.size();
  Expert expert;
  expert.gate = Gaussian(x, options_.gate_variance * Matrix::Identity(d, d));
  expert.variance = options_.expert_variance;
  expert.rls_p = options_.p_init * Matrix::Identity(d + 1, d + 1);
  expert.rls_denominator = 1.0;
  expert.age = 1.0;
  expert.swa = 0.0;
  expert.beta = Matrix::Zero(d + 1, m);
  NewExpert start = options_.new_expert;
  if (start == NewExpert::nearest && model.empty()) start = NewExpert::own_point;
  switch (start) {
    case NewExpert::own_point:
      expert.beta.row(d) = y.transpose();
      break;
    case NewExpert::nearest: {
      int nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (int j = 0; j < model.size(); ++j) {
        const double dist = model.expert(j).gate.mahalanobis2(x);
        if (dist < best) best = dist, nearest = j;
      }
      expert.beta = model.expert(nearest).beta;
      break;
    }
    case NewExpert::random:
      for (Eigen::Index i = 0; i < expert.beta.size(); ++i)
        expert.beta.data()[i] = rng.uniform(-options_.expert_init_range, options_.expert_init_range);
      break;
  }
  const double k = model.size();
  for (auto& e : model.experts()) e.alpha *= k / (k + 1.0);
  expert.alpha = 1.0 / (k + 1.0);
  model.add_expert(std::move(expert));
}

bool OnlineLearner::learn(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y,
                          Rng& rng, bool force_new) {
  const bool created = force_new || needs_new_expert(model, x);
  if (created) add_expert(model, x, y, rng);
  update(model, x, y);
  return created;
}

void OnlineLearner::update(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y) {
  // (2.12) for every expert, as Model::log_responsibilities computes it, into reused arrays, with the
  // K logs and exps vectorised.
  constexpr double kLog2Pi = 1.8378770664093454835606594728112;
  const int k = model.size();
  const Eigen::Index d = x.size();
  const Eigen::Index m = y.size();
  alpha_.resize(k);
  variance_.resize(k);
  log_h_.resize(k);
  for (int j = 0; j < k; ++j) {
    const Expert& e = model.expert(j);
    double squared_error = 0.0;
    for (Eigen::Index o = 0; o < m; ++o) {
      const double r = y(o) - (e.beta.col(o).head(d).dot(x) + e.beta(d, o));  // y − β_jᵀx̃
      squared_error += r * r;
    }
    alpha_(j) = e.alpha;
    variance_(j) = e.variance;
    log_h_(j) = -0.5 * (e.gate.log_det() + e.gate.mahalanobis2(x) + squared_error / e.variance);
  }
  log_h_ += alpha_.max(std::numeric_limits<double>::min()).log() - (0.5 * static_cast<double>(m)) * variance_.log() -
            0.5 * static_cast<double>(d + m) * kLog2Pi;
  log_h_ -= log_sum_exp(log_h_.matrix());
  alpha_ = log_h_.exp();  // now h_j

  const double rate = 1.0 / options_.window;
  const bool weighted = options_.forgetting == Forgetting::weighted;
  x_aug_.resize(d + 1);
  x_aug_.head(d) = x;
  x_aug_(d) = 1.0;
  for (int j = 0; j < k; ++j) {
    Expert& e = model.expert(j);
    const double h = alpha_(j);
    e.alpha += rate * (h - e.alpha);                            // (4.1)
    e.rls_denominator = (1.0 - rate) * e.rls_denominator + h;   // (4.4)
    e.swa += h;                                                 // step 5
    if (h < options_.active_threshold) continue;
    const double step = h / e.rls_denominator;                  // λ_j
    if (options_.gate_adaptation != GateAdaptation::fixed) {
      const Vector diff = x - e.gate.mean();
      if (options_.gate_adaptation == GateAdaptation::full)
        e.gate.set_covariance(e.gate.covariance() + step * (diff * diff.transpose() - e.gate.covariance()));  // (4.3)
      e.gate.set_mean(e.gate.mean() + step * diff);             // (4.2)
    }
    rls_update(e.beta, e.rls_p, x_aug_, y, h, effective_forgetting(options_.forgetting_factor, h, weighted));
  }
}

}  // namespace wsmoe
