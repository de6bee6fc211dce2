#include "core/online.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/rls.hpp"

namespace wsmoe {

namespace {

constexpr double kLog2Pi = 1.8378770664093454835606594728112;  // log(2π)

/// The largest d² with log P(χ²_dof > d²) ≥ log threshold (the χ² tail falls with d²): −∞ for a threshold
/// above 1, where nothing covers, +∞ for 0.
double chi2_bound(double threshold, int dof) {
  const double log_threshold = std::log(threshold);
  const auto covers = [&](double d2) { return log_chi2_survival(d2, dof) >= log_threshold; };
  if (!covers(0.0)) return -std::numeric_limits<double>::infinity();
  double low = 0.0, high = 1.0;  // bracket the crossing, then bisect to adjacent doubles
  while (covers(high) && high < std::numeric_limits<double>::max() / 2) low = high, high *= 2.0;
  if (covers(high)) return std::numeric_limits<double>::infinity();
  for (double mid = low + 0.5 * (high - low); mid > low && mid < high; mid = low + 0.5 * (high - low))
    (covers(mid) ? low : high) = mid;
  return low;
}

}  // namespace

double OnlineLearner::split_chi2_bound(int dof) {
  if (options_.split_test != SplitTest::mahalanobis) return 0.0;  // not used
  if (dof != chi2_dof_) {
    chi2_bound_ = chi2_bound(options_.splitting_threshold, dof);
    chi2_dof_ = dof;
  }
  return chi2_bound_;
}

bool OnlineLearner::covered(OnlineExperts& experts, const double* x, double chi2_limit,
                            Eigen::ArrayXd& distance) const {
  if (experts.size() == 0) return false;
  const int d = experts.input_dim();
  const bool initial = options_.split_covariance == SplitCovariance::initial;
  const double v = options_.gate_variance;
  if (initial) {
    experts.squared_distances(x, distance);
    distance /= v;  // d² measured with gate_variance·I
  } else {
    experts.mahalanobis2(x, distance);
  }
  if (options_.split_test == SplitTest::mahalanobis) return (distance <= chi2_limit).any();
  const double half_log_2pi_d = 0.5 * static_cast<double>(d) * kLog2Pi;
  if (initial) {  // log N(x; μ_k, v I) ≥ log threshold
    const double log_norm = -0.5 * static_cast<double>(d) * log_gate_variance_ - half_log_2pi_d;
    return (log_norm - 0.5 * distance >= log_threshold_).any();
  }
  return (experts.half_neg_log_det() - half_log_2pi_d - 0.5 * distance >= log_threshold_).any();
}

void OnlineLearner::add_expert(OnlineExperts& experts, const double* x, const double* y, Rng& rng) const {
  const int d = experts.input_dim();
  const int m = experts.output_dim();
  const Eigen::Map<const Vector> point(x, d);
  Expert expert;
  expert.gate = Gaussian(point, options_.gate_variance * Matrix::Identity(d, d));
  expert.variance = options_.expert_variance;
  expert.rls_p = options_.p_init * Matrix::Identity(d + 1, d + 1);
  expert.rls_denominator = 1.0;
  expert.age = 1.0;
  expert.swa = 0.0;
  expert.beta = Matrix::Zero(d + 1, m);
  NewExpert start = options_.new_expert;
  if (start == NewExpert::nearest && experts.size() == 0) start = NewExpert::own_point;
  switch (start) {
    case NewExpert::own_point:
      expert.beta.row(d) = Eigen::Map<const Vector>(y, m).transpose();
      break;
    case NewExpert::nearest: {
      Eigen::ArrayXd distance;
      experts.mahalanobis2(x, distance);
      int nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (int j = 0; j < experts.size(); ++j)
        if (distance(j) < best) best = distance(j), nearest = j;
      expert.beta = experts.expert(nearest).beta;
      break;
    }
    case NewExpert::random:
      for (Eigen::Index i = 0; i < expert.beta.size(); ++i)
        expert.beta.data()[i] = rng.uniform(-options_.expert_init_range, options_.expert_init_range);
      break;
  }
  const double k = experts.size();
  experts.alpha() *= k / (k + 1.0);
  expert.alpha = 1.0 / (k + 1.0);
  experts.add(std::move(expert));
}

bool OnlineLearner::learn(OnlineExperts& experts, const double* x, const double* y, Rng& rng, bool force_new) {
  const bool created = force_new || !covered(experts, x, split_chi2_bound(experts.input_dim()), distance_);
  if (created) add_expert(experts, x, y, rng);
  update(experts, x, y);
  return created;
}

void OnlineLearner::update(OnlineExperts& experts, const double* x, const double* y) {
  const int d = experts.input_dim();
  const int m = experts.output_dim();
  experts.responsibilities(x, y, h_);  // h_j (2.12)
  const double rate = 1.0 / options_.window;
  experts.alpha() += rate * (h_ - experts.alpha());                   // (4.1)
  experts.denominator() = (1.0 - rate) * experts.denominator() + h_;  // (4.4)
  experts.activity() += h_;                                           // step 5

  const bool weighted = options_.forgetting == Forgetting::weighted;
  const bool centred = options_.rls_centre == RlsCentre::gate;
  x_aug_.resize(d + 1);
  x_aug_.head(d) = Eigen::Map<const Vector>(x, d);
  x_aug_(d) = 1.0;
  const Eigen::Map<const Vector> target(y, m);
  for (int j = 0; j < experts.size(); ++j) {
    const double h = h_(j);
    if (h < options_.active_threshold) continue;
    Expert& e = experts.expert(j);
    if (options_.gate_adaptation != GateAdaptation::fixed) {
      const double step = h / experts.denominator()(j);  // λ_j
      const Vector diff = x_aug_.head(d) - e.gate.mean();
      if (options_.gate_adaptation == GateAdaptation::full)
        e.gate.set_covariance(e.gate.covariance() + step * (diff * diff.transpose() - e.gate.covariance()));  // (4.3)
      e.gate.set_mean(e.gate.mean() + step * diff);  // (4.2)
      if (centred) recentre_rls(e.rls_p, step * diff);  // P_z for the new μ_j (rls.hpp)
      experts.refresh_gate(j);
    }
    const double forgetting = effective_forgetting(options_.forgetting_factor, h, weighted);
    if (centred)
      centred_rls_update(e.beta, e.rls_p, x_aug_, e.gate.mean(), target, h, forgetting);
    else
      rls_update(e.beta, e.rls_p, x_aug_, target, h, forgetting);
    experts.refresh_beta(j);
  }
}

int OnlineLearner::learn_pass(Model& model, const Data& data, std::span<const int> order, Rng& rng, int forced) {
  if (data.input_dim() != model.input_dim() || data.output_dim() != model.output_dim())
    throw std::invalid_argument("online learning: the data's dimensions do not match the model");
  OnlineExperts experts = pack(model);
  x_.resize(data.input_dim());
  y_.resize(data.output_dim());
  int created = 0;
  for (std::size_t s = 0; s < order.size(); ++s) {
    const Eigen::Index row = order[s];
    if (row < 0 || row >= data.size())
      throw std::out_of_range("online learning: sample " + std::to_string(row) + " is not a row of the data");
    x_ = data.inputs.row(row).transpose();
    y_ = data.targets.row(row).transpose();
    if (learn(experts, x_.data(), y_.data(), rng, static_cast<long>(s) < forced)) ++created;
  }
  return created;
}

OnlineExperts OnlineLearner::pack(Model& model) const {
  model.set_rls_centre(options_.rls_centre);  // the coordinates this learner's rls_p are in
  return OnlineExperts(model);
}

bool OnlineLearner::needs_new_expert(const Model& model, const Eigen::Ref<const Vector>& x) const {
  OnlineExperts experts(model);
  Eigen::ArrayXd distance;
  const double chi2_limit =
      options_.split_test == SplitTest::mahalanobis ? chi2_bound(options_.splitting_threshold, model.input_dim()) : 0.0;
  return !covered(experts, x.data(), chi2_limit, distance);
}

void OnlineLearner::add_expert(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y,
                               Rng& rng) const {
  OnlineExperts experts = pack(model);
  add_expert(experts, x.data(), y.data(), rng);
}

bool OnlineLearner::learn(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y,
                          Rng& rng, bool force_new) {
  OnlineExperts experts = pack(model);
  return learn(experts, x.data(), y.data(), rng, force_new);
}

void OnlineLearner::update(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y) {
  OnlineExperts experts = pack(model);
  update(experts, x.data(), y.data());
}

}  // namespace wsmoe
