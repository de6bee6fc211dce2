#pragma once
/// Evidence that remembers (issue 15): incremental EM across nights (Neal & Hinton 1998).
///
/// After each night, every expert keeps the weighted sufficient statistics of the points it was
/// responsible for, S_k = Σ h_nk z zᵀ, Σ h_nk z yᵀ, Σ h_nk ‖y‖² with z = [x − c_k; 1] (its N_k is the
/// gram's last diagonal entry), added to what it remembered from earlier nights times `decay`:
///   S_k ← decay · S_k + S_k(today under the night's final model).
/// That is O(K (D+1)(D+1+M)) numbers and no data. With OptimizationOptions::evidence = remembered the
/// night's M-step (em.hpp (2.14)–(2.17), or its bounded form of trust_region.hpp) uses
/// S_k(today) + S_k, so every expert's earlier region keeps pulling on its gate and its line: an
/// expert that today's points reach only at its edge is fitted to both, instead of to today's points
/// alone. The remembered gram of an expert's inputs is the Fisher information of its β (up to σ²),
/// the quantity that EWC approximates; here it is exact for the linear-Gaussian experts.
///
/// `decay` < 1 lets the model track a task that changes: a night's evidence counts decay^t after t
/// further nights. Experts created today remember nothing yet, so the first night is the same as
/// without memory.
#include <vector>

#include "core/expert_statistics.hpp"
#include "core/model.hpp"

namespace wsmoe {

/// Adds each expert's remembered evidence to its statistics of today (same order as the experts), in
/// today's centres, and returns which experts today's points reach with a weight of at least
/// `min_weight`. The M-step moves only those (em.hpp m_step's `refit`): what an expert today does not
/// reach remembers is what the last night already fitted it to, so refitting it changes nothing but
/// would make a night cost O(K) instead of O(experts today reaches) (measured: the same figures to
/// four digits on the suite, four times faster). Its weight still counts for every α (2.14).
std::vector<bool> add_remembered_evidence(const Model& model, std::vector<ExpertStatistics>& today,
                                          double min_weight);

/// S_k ← decay · S_k + S_k(data): one E-step of `model` on `data` (streamed, em.hpp).
void remember_evidence(Model& model, const Data& data, double decay);

}  // namespace wsmoe
