#pragma once
/// REM replay (issue 15 item 3): pseudo-points from the regions today's data does not reach, so that a
/// night's validation sees what the night does to earlier days without any of their data.
///
/// An expert is uncovered when its gate covers less than one of today's points, Σ_n g_k(x_n) < 1 (the
/// coverage `pruning.rule: protected` uses). With U the uncovered experts, n_v validation points and a
/// `weight` w, the night draws
///   n_r = round(w · n_v · Σ_{k∈U} α_k / Σ_{k∉U} α_k)   (at most kMaxReplayPoints)
/// pseudo-inputs, each from the gate N(μ_k, Σ_k) of an expert of U chosen with probability α_k / Σ_U α,
/// and labels each with the mean prediction Σ_j g_j(x) ŷ_j(x) of the model as the night begins. With
/// w = 1 earlier regions then weigh in validation as they weigh in the model's prior (with `window` = the
/// run's points, α_k is the expert's share of everything learned so far). Validation compares the
/// night's figures on today's validation points and these together: the model before the night predicts
/// the pseudo-points exactly, so a night that changes the prediction where only earlier days taught it
/// pays for the change there, and one that ruins an earlier region is rolled back.
#include <Eigen/Core>

#include "core/model.hpp"
#include "core/rng.hpp"

namespace wsmoe {

/// The most pseudo-points one night draws.
inline constexpr Eigen::Index kMaxReplayPoints = 100000;

/// A trial draws its pseudo-points from Rng(seed ^ kReplaySeedStream), a stream apart from the one that
/// orders its days: a night whose model does not change then leaves every later day's online learning
/// bitwise as it would be without replay.
inline constexpr std::uint64_t kReplaySeedStream = 0x7265706c6179ULL;  // "replay"

/// The pseudo-points for a night that starts from `model` on `today`'s points and validates on
/// `validation_points` points; none when `weight` is 0, every expert is covered or none is.
Data replay_points(const Model& model, const Data& today, Eigen::Index validation_points, double weight, Rng& rng);

}  // namespace wsmoe
