#pragma once
/// The experts of a model as day learning (online.hpp, Algorithm 1) works on them, one sample after
/// another.
///
/// Every sample reads, for every expert k, the values of its split test and of its responsibility
/// (2.12); OnlineExperts keeps them packed as arrays over the experts, so that those K-loops
/// vectorise and no triangular solve runs per expert and sample:
///   μ_k                      (K×D, column i holds μ_ki for every k)
///   W_k = L_k⁻¹, Σ_k = L_k L_kᵀ (K×D(D+1)/2, W_k's lower triangle row by row)
///   −½ log det Σ_k, log σ_k², 1/σ_k², β_k ((D+1)·M columns, output m's coefficients together)
/// and, authoritative while they are packed, the per-sample state of every expert: α_k, D_k (4.4)
/// and ζ_k. The experts themselves are moved out of the model while it is packed and updated in
/// place for the few (active) experts a sample moves; refresh(k) re-packs one of them.
///
/// With these,  d²_k(x) = ‖W_k (x − μ_k)‖²  and
///   log α_k p_k(x) N(y; β_kᵀx̃, σ_k² I) = log α_k − ½ (D + M) log 2π − ½ log det Σ_k
///                                          − ½ M log σ_k² − ½ d²_k(x) − ‖y − β_kᵀx̃‖² / (2σ_k²).
#include <vector>

#include "core/model.hpp"

namespace wsmoe {

class OnlineExperts {
 public:
  /// Packs `model`: its experts are moved out of it until the OnlineExperts is destroyed, which
  /// moves them back with the packed α, D and ζ written into them. The model must not be used
  /// meanwhile.
  explicit OnlineExperts(Model& model);
  /// Packs a copy of `model`'s experts, for reading only (nothing goes back to the model).
  explicit OnlineExperts(const Model& model);
  ~OnlineExperts();
  OnlineExperts(const OnlineExperts&) = delete;
  OnlineExperts& operator=(const OnlineExperts&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(experts_.size()); }
  [[nodiscard]] int input_dim() const { return d_; }
  [[nodiscard]] int output_dim() const { return m_; }

  /// Expert k; its α, D and ζ are stale while packed (the arrays below hold them). After changing
  /// its gate call refresh_gate(k), after changing β refresh_beta(k); σ² stays as packed.
  [[nodiscard]] Expert& expert(int k) { return experts_[static_cast<std::size_t>(k)]; }
  void refresh_gate(int k);
  void refresh_beta(int k);
  /// Appends `expert` (its α, D and ζ included) and packs it.
  void add(Expert expert);

  /// α_k, D_k of (4.4) and ζ_k for every expert; authoritative while packed.
  [[nodiscard]] Eigen::ArrayXd& alpha() { return alpha_; }
  [[nodiscard]] Eigen::ArrayXd& denominator() { return denominator_; }
  [[nodiscard]] Eigen::ArrayXd& activity() { return swa_; }
  /// −½ log det Σ_k for every expert.
  [[nodiscard]] const Eigen::ArrayXd& half_neg_log_det() const { return half_neg_log_det_; }

  /// out_k = ‖x − μ_k‖² for every expert (x: D values).
  void squared_distances(const double* x, Eigen::ArrayXd& out);
  /// out_k = d²_k(x) = (x − μ_k)ᵀ Σ_k⁻¹ (x − μ_k) for every expert.
  void mahalanobis2(const double* x, Eigen::ArrayXd& out);
  /// out_k = h_k of (2.12) for the sample (x, y) (D and M values), exactly 0 below the smallest
  /// normal double; returns log p(x, y).
  double responsibilities(const double* x, const double* y, Eigen::ArrayXd& out);

 private:
  void resize_packed(int k);
  /// Packs every value of expert k.
  void pack(int k);

  Model* owner_;  ///< where the experts go back to; null for a read-only copy
  int d_, m_;
  std::vector<Expert> experts_;
  Eigen::ArrayXXd mean_;              ///< K×D
  Eigen::ArrayXXd precision_factor_;  ///< K×D(D+1)/2: W_k = L_k⁻¹, lower triangle row by row
  Eigen::ArrayXXd beta_;              ///< K×(D+1)M: column m(D+1)+i holds β_k(i, m)
  Eigen::ArrayXd half_neg_log_det_, log_variance_, inv_variance_;
  Eigen::ArrayXd alpha_, denominator_, swa_;
  Eigen::ArrayXXd difference_;        ///< scratch: K×D, x − μ_k
  Eigen::ArrayXd component_, squared_error_;  ///< scratch
};

}  // namespace wsmoe
