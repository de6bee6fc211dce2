#pragma once
/// Merging at night (issue 15, `pruning.rule: merge`): two neighbouring experts become one when one
/// explains their points almost as well, so the model's size follows the evidence.
///
/// Every quantity comes from each expert's weighted sufficient statistics s_k (em.hpp: today's under
/// the current model plus what it remembers, evidence.hpp), never from stored points. The merged expert
/// takes the moment-matched gate (Runnalls 2007)
///   μ = (n_a μ_a + n_b μ_b)/n,   Σ = Σ_{i ∈ {a,b}} (n_i/n) (Σ_i + (μ_i − μ)(μ_i − μ)ᵀ),  n = n_a + n_b,
/// which covers both regions, and the line β_ab of s_a + s_b along the directions those statistics
/// determine in that gate's whitened coordinates, the n-weighted mean of the two lines along the others
/// (em.hpp determined_line): a day's points along a trajectory through both gates say nothing of the
/// slopes across it, and a least squares line would take those from the noise. With RSS_k the residual
/// Σ h ‖y − β̂ᵀz‖² of s_k's own least squares line and RSS_ab that of β_ab on s_a + s_b, the pair merges
/// when a likelihood-ratio test cannot tell the one line from two (the Chow test):
///   T = (RSS_ab − RSS_a − RSS_b) / σ̂²,   merge when T < q,  P(χ²_p > q) = level,
/// p = (D+1)·M the coefficients the second line adds, σ̂² = Σ_k RSS_k / (M Σ_k n_k) the model's pooled
/// residual variance (the test does not depend on the output units nor on the expert variance the model
/// was given). β_ab fits no better than least squares does, so T is never below Chow's and the test
/// merges no pair the least squares line alone would not. The gates do not enter the test: where each
/// expert is responsible is the gates' business, whether one line explains both regions is the test's.
/// Each expert is tested against its nearest neighbour (the Mahalanobis distance of the other's mean
/// under its own gate); pairs merge in order of gain q − T, each expert at most once per call. An expert
/// whose statistics weigh fewer than D + 1 effective points (untouched today and remembering little) is
/// never merged: the test needs each line determined by its own points (as Chow's does), and without that
/// it cannot tell whether the expert is redundant; its residual still counts in σ̂².
#include <vector>

#include "core/expert_statistics.hpp"
#include "core/model.hpp"

namespace wsmoe {

/// q − T for the experts a and b with statistics sa and sb (any centres): positive when the pair merges.
double merge_gain(const Expert& a, const Expert& b, const ExpertStatistics& sa, const ExpertStatistics& sb,
                  double pooled_variance, double level);

/// The expert that replaces a and b: the moment-matched gate, α_a + α_b, the line β_ab above, the RLS
/// information of both, (P_a⁻¹ + P_b⁻¹)⁻¹ (each P first re-expressed for the merged gate's mean when the
/// model's RLS is centred, rls.hpp), the older age, the summed slow wave activity and gating
/// denominators, and both remembered evidences.
Expert merged_expert(const Expert& a, const Expert& b, const ExpertStatistics& sa, const ExpertStatistics& sb,
                     RlsCentre rls_centre);

/// One round of merging at test level `level` with `stats` (the experts' statistics, in the model's
/// order); `zeta` (normalised ζ) follows: a merged expert's is the sum of the two. Returns how many
/// experts were removed.
int merge_experts(Model& model, Vector& zeta, const std::vector<ExpertStatistics>& stats, double level);

}  // namespace wsmoe
