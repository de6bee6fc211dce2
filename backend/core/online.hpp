#pragma once
/// Day learning (§4.1.1, Algorithm 1; docs/design.md §3): one sample at a time.
///
/// For a sample (x, y):
///  1. split test: when no gate covers x (density ≥ threshold, or χ² tail probability ≥ threshold,
///     measured with the covariance SplitCovariance names), add an expert at μ = x, Σ = gate_variance·I,
///     P = p_init·I (in step 4's coordinates), D_j = 1, age 1, α_new = 1/(K+1) and the others scaled by K/(K+1);
///  2. responsibilities h_j (2.12);
///  3. gating, for every expert
///       α_j += (1/L)(h_j − α_j)                                  (4.1)
///       D_j  = (1 − 1/L) D_j + h_j,  λ_j = h_j / D_j              (4.4)
///     and, as GateAdaptation allows, for the active ones
///       Σ_j += λ_j ((x − μ_j)(x − μ_j)ᵀ − Σ_j)   with the old μ_j (4.3)
///       μ_j += λ_j (x − μ_j)                                      (4.2)
///  4. RLS (3.7)–(3.8) with weight h_j for the active experts, on x̃ = [x; 1] or, with
///     rls_centre = gate, on z = [x − μ_j; 1] (rls.hpp);
///  5. ζ_j += h_j.
/// "Active" means h_j ≥ active_threshold.
///
/// The per-sample work runs on the experts packed by OnlineExperts (online_experts.hpp): step 1's
/// test and step 2 are vectorised over the experts, steps 3–4 touch the active ones only.
#include <cmath>
#include <span>

#include "core/model.hpp"
#include "core/online_experts.hpp"
#include "core/options.hpp"
#include "core/rng.hpp"

namespace wsmoe {

class OnlineLearner {
 public:
  explicit OnlineLearner(OnlineOptions options)
      : options_(options),
        log_threshold_(std::log(options.splitting_threshold)),
        log_gate_variance_(std::log(options.gate_variance)) {}

  [[nodiscard]] const OnlineOptions& options() const { return options_; }

  /// Steps 1–5 for the samples order[0], order[1], … (rows of `data`), one after another, on
  /// `model`; the first `forced` of them create an expert whatever the split test says (the first
  /// init_experts samples of a fresh model). Returns how many experts were created.
  int learn_pass(Model& model, const Data& data, std::span<const int> order, Rng& rng, int forced = 0);

  // The same steps for a single sample. Each call packs the model (O(K D³)), so these are for
  // callers that change the model between samples; a day's samples go through learn_pass.

  /// Whether the split test of step 1 asks for a new expert at x.
  [[nodiscard]] bool needs_new_expert(const Model& model, const Eigen::Ref<const Vector>& x) const;
  /// Adds the expert of step 1 for the sample (x, y).
  void add_expert(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y,
                  Rng& rng) const;
  /// Steps 1–5 for one sample; `force_new` creates an expert whatever the split test says.
  /// Returns whether an expert was created.
  bool learn(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y, Rng& rng,
             bool force_new = false);
  /// Steps 2–5 only: updates the existing experts with (x, y).
  void update(Model& model, const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y);

 private:
  /// Whether some gate covers x (step 1); the χ² test covers where d² ≤ chi2_limit; `distance` is scratch.
  bool covered(OnlineExperts& experts, const double* x, double chi2_limit, Eigen::ArrayXd& distance) const;
  void add_expert(OnlineExperts& experts, const double* x, const double* y, Rng& rng) const;
  bool learn(OnlineExperts& experts, const double* x, const double* y, Rng& rng, bool force_new);
  void update(OnlineExperts& experts, const double* x, const double* y);
  /// Marks `model`'s RLS state as in this learner's rls_centre coordinates and packs it.
  [[nodiscard]] OnlineExperts pack(Model& model) const;
  /// The χ² split test's bound on d² for `dof` inputs (found once per dof, by bisection).
  double split_chi2_bound(int dof);

  OnlineOptions options_;
  double log_threshold_, log_gate_variance_;  // of splitting_threshold and gate_variance: once, not per sample
  int chi2_dof_ = -1;  // split_chi2_bound's last answer
  double chi2_bound_ = 0.0;
  // Scratch reused across samples (no allocation unless K or D changed).
  Eigen::ArrayXd distance_, h_;
  Vector x_, y_, x_aug_;
};

}  // namespace wsmoe
