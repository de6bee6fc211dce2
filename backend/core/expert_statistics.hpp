#pragma once
/// The weighted sufficient statistics of one expert: all the M-step of EM (em.hpp) needs of the points
/// that reach it, and what a model remembers of earlier nights (evidence.hpp).
#include "core/types.hpp"

namespace wsmoe {

/// Σ_n h_nk z zᵀ and friends for one expert, z = [x − centre; 1].
struct ExpertStatistics {
  Vector centre;  ///< c_k
  double weight = 0.0;  ///< N_k
  Matrix gram;    ///< Σ h z zᵀ, (D+1)×(D+1); its last diagonal entry is N_k
  Matrix cross;   ///< Σ h z yᵀ, (D+1)×M
  double target_energy = 0.0;  ///< Σ h ‖y‖²

  /// Whether the statistics hold any weight (a default-constructed one holds none and has no shape).
  [[nodiscard]] bool empty() const { return !(weight > 0.0); }
};

/// Re-expresses a gram matrix of z = [x − from; 1] in the coordinates z' = [x − to; 1].
Matrix recentre_gram(const Matrix& gram, const Vector& from, const Vector& to);

/// The same statistics in the coordinates z' = [x − to; 1]: gram' = T gram Tᵀ, cross' = T cross with
/// T = [[I, c − to], [0, 1]]. Exact: no point is needed.
ExpertStatistics recentred(const ExpertStatistics& stats, const Vector& to);

/// `factor`·`stats` (a decayed memory): every sum scaled, the centre kept.
ExpertStatistics scaled(const ExpertStatistics& stats, double factor);

/// a + b in the centre of `a` (b is recentred first); either may be empty.
ExpertStatistics sum(const ExpertStatistics& a, const ExpertStatistics& b);

}  // namespace wsmoe
