#pragma once
/// The mixture of experts of docs/design.md §2.
///
/// Input x ∈ R^D, output y ∈ R^M, K experts, x̃ = [x; 1]. Expert j has
///  - a gate: prior α_j, Gaussian N(x; μ_j, Σ_j) (2.5);
///  - a linear model β_j ∈ R^{(D+1)×M} (rows: the D inputs, then the bias;
///    columns: the outputs) with isotropic noise σ_j²;
///  - online state: the RLS matrix P_j and the gating denominator D_j (4.4); P_j is in the coordinates
///    the model's rls_centre() names (rls.hpp);
///  - bookkeeping: age t_j in days (≥ 1) and slow wave activity ζ_j;
///  - the evidence it remembers of earlier nights (evidence.hpp; empty unless that option is on).
///
///   g_j(x)   = α_j p_j(x) / Σ_i α_i p_i(x)                          (2.3, 2.6)
///   ŷ(x)     = Σ_j g_j(x) β_jᵀ x̃
///   p(y|x)   = Σ_j g_j(x) N(y; β_jᵀ x̃, σ_j² I)                      (2.7)
///   p(x, y)  = Σ_j α_j p_j(x) N(y; β_jᵀ x̃, σ_j² I)
///   h_j      = α_j p_j(x) N(y; β_jᵀx̃, σ_j² I) / p(x, y)             (2.12)
///
/// Everything is computed in log space.
#include <vector>

#include "core/expert_statistics.hpp"
#include "core/gaussian.hpp"
#include "core/options.hpp"
#include "core/types.hpp"

namespace wsmoe {

struct Expert {
  double alpha = 1.0;       ///< gate prior α_j
  Gaussian gate;            ///< N(x; μ_j, Σ_j)
  Matrix beta;              ///< (D+1)×M linear map
  double variance = 0.1;    ///< output noise σ_j²
  Matrix rls_p;             ///< (D+1)×(D+1) RLS matrix P_j (3.8), in the model's rls_centre() coordinates
  double rls_denominator = 1.0;  ///< D_j of (4.4)
  double age = 1.0;         ///< t_j in days
  double swa = 0.0;         ///< slow wave activity ζ_j, accumulated during the day
  ExpertStatistics evidence;  ///< what the nights so far fitted it to (evidence.hpp); empty: nothing

  /// β_jᵀ x̃.
  [[nodiscard]] Vector predict(const Eigen::Ref<const Vector>& x) const;
};

class Model {
 public:
  Model() = default;
  Model(int input_dim, int output_dim) : input_dim_(input_dim), output_dim_(output_dim) {}

  [[nodiscard]] int input_dim() const { return input_dim_; }
  [[nodiscard]] int output_dim() const { return output_dim_; }
  [[nodiscard]] int size() const { return static_cast<int>(experts_.size()); }
  [[nodiscard]] bool empty() const { return experts_.empty(); }
  /// Days completed so far (a model that has slept through one night has day 1).
  [[nodiscard]] int day() const { return day_; }
  void set_day(int day) { day_ = day; }
  /// The coordinates every expert's rls_p is in: x̃ = [x; 1] (origin) or z = [x − μ_j; 1] for the gate's
  /// current mean μ_j (gate). Day learning sets it to its online.rls_centre; whatever moves a gate's mean
  /// keeps it true with follow_gate_mean (rls.hpp).
  [[nodiscard]] RlsCentre rls_centre() const { return rls_centre_; }
  void set_rls_centre(RlsCentre centre) { rls_centre_ = centre; }

  [[nodiscard]] const std::vector<Expert>& experts() const { return experts_; }
  [[nodiscard]] std::vector<Expert>& experts() { return experts_; }
  [[nodiscard]] const Expert& expert(int j) const { return experts_[static_cast<std::size_t>(j)]; }
  [[nodiscard]] Expert& expert(int j) { return experts_[static_cast<std::size_t>(j)]; }
  void add_expert(Expert expert) { experts_.push_back(std::move(expert)); }
  /// Removes the experts whose flag is set and rescales the priors of the rest to sum 1.
  void remove_experts(const std::vector<bool>& remove);
  /// Rescales α to sum 1.
  void normalise_priors();

  /// out_j = log α_j + log p_j(x); returns log Σ_j α_j p_j(x).
  double log_gate_terms(const Eigen::Ref<const Vector>& x, Vector& out) const;
  /// The gating g(x) (2.6).
  [[nodiscard]] Vector gating(const Eigen::Ref<const Vector>& x) const;
  /// ŷ(x).
  [[nodiscard]] Vector predict(const Eigen::Ref<const Vector>& x) const;
  /// log p(y|x) (2.7).
  [[nodiscard]] double log_conditional(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y) const;
  /// log h_j for every j (2.12); returns log p(x, y).
  double log_responsibilities(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y,
                              Vector& out) const;

  /// N×K matrix of log α_k + log p_k(x_n) for every row x_n of `inputs`.
  [[nodiscard]] Matrix log_gate_terms(const Matrix& inputs) const;
  /// N×K matrix of log α_k + log p_k(x_n) + log N(y_n; β_kᵀx̃_n, σ_k² I): row n's log-sum-exp is log p(x_n, y_n).
  [[nodiscard]] Matrix log_joint_terms(const Data& data) const;
  /// Every expert's predictions β_kᵀ x̃_n for the rows of `inputs` (N×M).
  [[nodiscard]] Matrix expert_predictions(int k, const Matrix& inputs) const;

  /// Predictions for every row of `inputs` (N×M).
  [[nodiscard]] Matrix predict_rows(const Eigen::Ref<const Matrix>& inputs) const;
  /// Σ_n log p(y_n | x_n): the test log likelihood.
  [[nodiscard]] double log_likelihood(const Data& data) const;
  /// Σ_n log p(x_n, y_n): the joint log likelihood that EM ascends.
  [[nodiscard]] double joint_log_likelihood(const Data& data) const;

 private:
  int input_dim_ = 0;
  int output_dim_ = 0;
  int day_ = 0;
  RlsCentre rls_centre_ = RlsCentre::origin;
  std::vector<Expert> experts_;
};

/// Squared error averaged over points and outputs of `predicted` against `targets`.
double mean_squared_error(const Matrix& predicted, const Matrix& targets);

/// The figures of a model on a data set, as §6 defines them.
struct Evaluation {
  double log_likelihood = 0.0;  ///< Σ_n log p(y_n | x_n)
  double rmse = 0.0;            ///< sqrt of the mean squared error over points and outputs
  double mse = 0.0;
};
Evaluation evaluate(const Model& model, const Data& data);

/// Per row n of a data set, what evaluate() sums and compares.
struct RowFigures {
  Vector log_joint;  ///< log p(x_n, y_n)
  Vector log_gate;   ///< log Σ_j α_j p_j(x_n), so that log p(y_n | x_n) = log_joint − log_gate
  Matrix predicted;  ///< ŷ(x_n), N×M

  /// Σ_n log p(y_n | x_n), summed as every pass sums per-row values (chunk_ordered_sum, batch.hpp).
  [[nodiscard]] double log_likelihood() const;
};
/// The figures of every row of `data` in one pass.
RowFigures row_figures(const Model& model, const Data& data);
/// The evaluation whose rows are `figures`, against the rows' `targets`.
Evaluation evaluate(const RowFigures& figures, const Matrix& targets);

/// Whether the terms of a pass (batch.hpp) read the same bits of both experts: α, the gate, β and σ².
bool same_terms(const Expert& a, const Expert& b);
/// Whether every parameter and every piece of state of both experts has the same bits.
bool same_parameters(const Expert& a, const Expert& b);

/// log max(α, smallest normal double): a prior that decayed to 0 stays finite in log space.
double safe_log(double value);

}  // namespace wsmoe
