#pragma once
/// Batch EM for the mixture of experts (§2.1.2, (2.12)–(2.17)).
///
/// E-step (2.12): h_nk = α_k p_k(x_n) N(y_n; β_kᵀx̃_n, σ_k²I) / p(x_n, y_n).
/// M-step, per expert k with N_k = Σ_n h_nk:
///   α_k = N_k / N                                                        (2.14)
///   μ_k = Σ_n h_nk x_n / N_k                                             (2.16)
///   Σ_k = Σ_n h_nk (x_n − μ_k)(x_n − μ_k)ᵀ / N_k                         (2.17)
///   β_k = (X̃ᵀ H_k X̃)⁻¹ X̃ᵀ H_k Y   (weighted least squares)
///   σ_k² = Σ_n h_nk ‖y_n − β_kᵀx̃_n‖² / (M N_k)   (only when learned)
/// An expert with N_k below `min_weight` keeps μ, Σ, β and α; the others
/// share the remaining prior mass in proportion to N_k (docs/design.md §4). With
/// `min_gate_eigenvalue`, Σ is the constrained maximum of the likelihood (floored_covariance). With
/// `keep_underdetermined`, one with N_k < D + 1 also keeps β and σ² (μ, Σ and α still move). With
/// `keep_undetermined_directions`, β moves only along the directions its points determine
/// (determined_line below).
/// A gate whose new covariance does not factorise (collapsed onto fewer than
/// D+1 points) keeps its Σ while μ moves: a generalised EM step, so the joint
/// likelihood still never falls (a ridge there would let it fall).
///
/// The statistics of an expert are kept in coordinates centred on its current
/// mean c_k, z = [x − c_k; 1], which keeps the covariance free of cancellation
/// however far the data lie from the origin.
#include <vector>

#include "core/expert_statistics.hpp"
#include "core/model.hpp"

namespace wsmoe {

/// The E-step: fills `responsibilities` (N×K) with h_nk and returns Σ_n log p(x_n, y_n)
/// under the model as it was (the joint log likelihood EM ascends).
double e_step(const Model& model, const Data& data, Matrix& responsibilities);

/// Fills `responsibilities` (N×K) with the gate posteriors g_k(x_n) (2.6), ignoring y.
void gating_responsibilities(const Model& model, const Data& data, Matrix& responsibilities);

/// The statistics of every expert from the responsibilities of an E-step.
std::vector<ExpertStatistics> expert_statistics(const Model& model, const Data& data, const Matrix& responsibilities);

/// Which weights a streamed pass gives point n for expert k.
enum class Weights {
  joint,   ///< h_nk of the E-step (2.12)
  gating,  ///< g_k(x_n) (2.6), ignoring y
};

/// The E-step and every expert's statistics in one pass over blocks of points (batch.hpp), without
/// an N×K matrix: the same as expert_statistics() of e_step() (or of gating_responsibilities()), up to
/// the order of summation, and bitwise the same on any number of threads. `log_likelihood`, when
/// given, receives Σ_n log p(x_n, y_n) (joint) or Σ_n log p(x_n) (gating) under the model as it was.
std::vector<ExpertStatistics> streamed_statistics(const Model& model, const Data& data, Weights weights,
                                                  double* log_likelihood = nullptr);

/// Σ_n z zᵀ with z = [x − centre; 1] (no weights): X̃ᵀX̃ in those coordinates.
Matrix input_gram(const Data& data, const Vector& centre);

/// β (rows: inputs, then bias) for x̃ = [x; 1] ↔ β' for z = [x − centre; 1].
Matrix beta_to_centred(const Matrix& beta, const Vector& centre);
Matrix beta_from_centred(const Matrix& beta_centred, const Vector& centre);

/// The weighted mean and covariance (2.16)–(2.17), in original coordinates.
Vector weighted_mean(const ExpertStatistics& stats);
/// Scatter around the weighted mean, Σ_n h_nk (x_n − m)(x_n − m)ᵀ (not divided by N_k).
Matrix weighted_scatter(const ExpertStatistics& stats);
/// Σ_n h_nk ‖y_n − β_kᵀ x̃_n‖² for a β given in original coordinates.
double weighted_residual(const ExpertStatistics& stats, const Matrix& beta);

struct MStepOptions {
  bool learn_expert_variance = false;
  double min_weight = 1e-8;          ///< N_k below this: the expert keeps its parameters and α
  double min_expert_variance = 1e-10;  ///< floor for a learned σ²
  /// An expert with N_k < D + 1 (fewer effective points than its line has coefficients) keeps β and
  /// σ²: its weighted least squares is underdetermined, and the points that reach it with tiny weights
  /// (far from its gate) would set its whole line. Keeping them is a generalised EM step, as for a Σ
  /// that does not factorise, so the joint likelihood still cannot fall.
  bool keep_underdetermined = false;
  /// β moves only along the directions the expert's points determine; along the others it keeps its
  /// values (determined_line). The residual still cannot rise, so this too is a generalised EM step.
  bool keep_undetermined_directions = false;
  /// No eigenvalue of a gate's new Σ below this (0: none): the covariance of (2.17) has its eigenvalues
  /// raised to it, eigenvectors kept (floored_covariance). A gate fitted to points along a trajectory
  /// otherwise collapses onto it and leaves the prediction across it to whichever gate is widest.
  double min_gate_eigenvalue = 0.0;
  /// Adds each expert's remembered evidence to today's statistics before the M-step (evidence.hpp).
  bool remembered_evidence = false;
};

/// The weighted least squares line of `stats`, moved from `old_beta` only along the directions the
/// statistics determine. In the gate-whitened coordinates u = [L⁻¹(x − c); 1] (Σ = L Lᵀ the gate's
/// covariance, `gate_cholesky`), the line's coefficients are γ = Tᵀβ' with T = diag(L, 1) and β' the
/// line in z = [x − c; 1]; the weighted gram there is G_u = T⁻¹ G T⁻ᵀ = Σ_i λ_i v_i v_iᵀ. Along v_i the
/// data pin the prediction one gate standard deviation away to a variance σ²/λ_i: a direction is
/// determined when λ_i ≥ 1, i.e. when the points say as much about it as one point there would. Then
///   γ = γ_old + Σ_{λ_i ≥ 1} v_i v_iᵀ (C_u − G_u γ_old) / λ_i,   C_u = T⁻¹ C,
/// the least squares solution over γ_old + span{v_i : λ_i ≥ 1}; with every λ_i ≥ 1 it is the plain
/// weighted least squares line. Points along a robot's trajectory vary in fewer directions than the
/// gate spans, and a plain refit sets the slopes across the trajectory from the noise: lines that
/// predict 10² a gate width away (docs/reliability.md). Returns β for x̃ = [x; 1].
Matrix determined_line(const ExpertStatistics& stats, const Matrix& old_beta, const Matrix& gate_cholesky);

/// The maximum-likelihood covariance under the constraint Σ ⪰ floor·I: the eigenvectors of `covariance`
/// with its eigenvalues raised to at least `floor`. (For a Gaussian, the likelihood of a scatter S over
/// {Σ ⪰ floor·I} is maximised there, so while the gate's old Σ satisfies the constraint the M-step is
/// still a generalised EM step.) Symmetric by construction.
Matrix floored_covariance(const Matrix& covariance, double floor);

/// α of (2.14) with the keep rule for experts under `min_weight`.
void update_priors(Model& model, const std::vector<ExpertStatistics>& stats, double min_weight);

/// The plain M-step (2.14)–(2.17) with weighted least squares for β. With `refit`, only the experts it
/// flags move their gate and line (α follows (2.14) for all): evidence.hpp's experts today reaches.
void m_step(Model& model, const std::vector<ExpertStatistics>& stats, const MStepOptions& options,
            const std::vector<bool>* refit = nullptr);

/// One EM iteration (E then M, streamed: no N×K matrix) in place; returns the joint log likelihood of
/// `data` before it (the remembered evidence, when used, is not in it).
double em_iteration(Model& model, const Data& data, const MStepOptions& options);

}  // namespace wsmoe
