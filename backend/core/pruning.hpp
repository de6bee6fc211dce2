#pragma once
/// NREM 1–2: pruning (§4.1.2, §6.1.3; docs/design.md §4 step 1).
///
/// ζ_k is normalised to sum 1 over the experts. Rules:
///  - `swa` (the thesis, §6.1.3): prune k when ζ_k / t_k² < threshold. On a contiguous
///    split this deletes every expert not used today, i.e. earlier days' knowledge.
///  - `protected` (default, §4.1.2 "prune all experts that are not protected"): prune k
///    only when its gate covers some of today's data, Σ_n g_k(x_n) ≥ 1 (g ignores y), and
///    ζ_k < threshold; an expert whose region today's data never reached is kept.
///  - `merge` (issue 15): no expert is deleted; neighbours whose points one expert explains almost as
///    well are merged into one (merging.hpp), on today's statistics plus the remembered ones.
/// The last expert is never pruned; α is renormalised over the survivors.
#include <vector>

#include "core/model.hpp"
#include "core/options.hpp"

namespace wsmoe {

/// ζ / Σζ; uniform when Σζ is 0.
Vector normalise_activity(const Vector& zeta);
/// The day's accumulated slow wave activity, ζ_k of every expert.
Vector slow_wave_activity(const Model& model);
/// Σ_n h_nk on `data` (the ζ of a later cycle).
Vector responsibility_mass(const Model& model, const Data& data);
/// Σ_n g_k(x_n) on `data`.
Vector gate_coverage(const Model& model, const Data& data);

/// Flags of the experts the rule prunes (never all of them).
std::vector<bool> experts_to_prune(const Model& model, const Vector& zeta, const Data& today,
                                   const PruningOptions& options);

/// Prunes in place; `zeta` is restricted to the survivors and renormalised. Returns how many were removed.
int prune(Model& model, Vector& zeta, const Data& today, const PruningOptions& options);

}  // namespace wsmoe
