#pragma once
/// Day learning (§4.1.1, Algorithm 1; DESIGN.md §3): one sample at a time.
///
/// For a sample (x, y):
///  1. split test: when no gate covers x (density ≥ threshold, or χ² tail probability ≥ threshold,
///     measured with the covariance SplitCovariance names), add an expert at μ = x, Σ = gate_variance·I,
///     P = p_init·I, D_j = 1, age 1, α_new = 1/(K+1) and the others scaled by K/(K+1);
///  2. responsibilities h_j (2.12);
///  3. gating, for every expert
///       α_j += (1/L)(h_j − α_j)                                  (4.1)
///       D_j  = (1 − 1/L) D_j + h_j,  λ_j = h_j / D_j              (4.4)
///     and, as GateAdaptation allows, for the active ones
///       Σ_j += λ_j ((x − μ_j)(x − μ_j)ᵀ − Σ_j)   with the old μ_j (4.3)
///       μ_j += λ_j (x − μ_j)                                      (4.2)
///  4. RLS (3.7)–(3.8) with weight h_j for the active experts;
///  5. ζ_j += h_j.
/// "Active" means h_j ≥ active_threshold.
#include "core/model.hpp"
#include "core/options.hpp"
#include "core/rng.hpp"

namespace wsmoe {

class OnlineLearner {
 public:
  explicit OnlineLearner(OnlineOptions options) : options_(options) {}

  [[nodiscard]] const OnlineOptions& options() const { return options_; }

  /// Whether the split test of step 1 asks for a new expert at x.
  [[nodiscard]] bool needs_new_expert(const Model& model, const Eigen::Ref<const Vector>& x) const;
  /// Adds the expert of step 1 for the sample (x, y).
  void add_expert(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y,
                  Rng& rng) const;
  /// Steps 1–5 for one sample. `force_new` creates an expert whatever the split test says
  /// (the first `init_experts` samples). Returns whether an expert was created.
  bool learn(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y, Rng& rng,
             bool force_new = false);
  /// Steps 2–5 only: updates the existing experts with (x, y).
  void update(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y);

 private:
  OnlineOptions options_;
  // Scratch reused across samples (no allocation unless K or D changed).
  Eigen::ArrayXd log_h_, alpha_, variance_;
  Vector x_aug_;
};

}  // namespace wsmoe
