#pragma once
/// The starting model of method `em` (§5, Table 6.3): K experts with
///  - gate means by `init`: `even` (evenly spaced over the range for D = 1, k-means++ for D > 1),
///    `kmeans++` (k-means++ seeding, distances in units of each input's std), `random` (K distinct inputs);
///  - gate covariances diagonal: `auto` each input's variance / K, `per_input` each input's variance / D,
///    or a number times I;
///  - α = 1/K; β uniform in [−expert_init_range, expert_init_range]; σ² = expert_variance.
#include "core/model.hpp"
#include "core/options.hpp"
#include "core/rng.hpp"

namespace wsmoe {

Model initial_em_model(const Data& data, const EmOptions& options, Rng& rng);

/// K centres by k-means++ seeding (Arthur & Vassilvitskii 2007) on the rows of `inputs`,
/// with each input scaled by its std.
Matrix kmeanspp_centres(const Matrix& inputs, int k, Rng& rng);

}  // namespace wsmoe
