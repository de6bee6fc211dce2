#include "core/pruning.hpp"

#include <cmath>

#include "core/em.hpp"
#include "core/evidence.hpp"
#include "core/merging.hpp"

namespace wsmoe {

Vector normalise_activity(const Vector& zeta) {
  const double total = zeta.sum();
  if (!(total > 0.0) || !std::isfinite(total)) return Vector::Constant(zeta.size(), 1.0 / static_cast<double>(zeta.size()));
  return zeta / total;
}

Vector slow_wave_activity(const Model& model) {
  Vector zeta(model.size());
  for (int j = 0; j < model.size(); ++j) zeta(j) = model.expert(j).swa;
  return zeta;
}

Vector responsibility_mass(const Model& model, const Data& data) {
  Matrix h;
  e_step(model, data, h);
  return h.colwise().sum().transpose();
}

Vector gate_coverage(const Model& model, const Data& data) {
  Matrix g;
  gating_responsibilities(model, data, g);
  return g.colwise().sum().transpose();
}

std::vector<bool> experts_to_prune(const Model& model, const Vector& zeta, const Data& today,
                                   const PruningOptions& options) {
  const int k = model.size();
  std::vector<bool> remove(static_cast<std::size_t>(k), false);
  const Vector coverage = options.rule == PruneRule::protected_ ? gate_coverage(model, today) : Vector();
  int kept = k;
  for (int j = 0; j < k; ++j) {
    bool prune_it = false;
    if (options.rule == PruneRule::merge) {
      prune_it = false;  // merging removes experts by merging them (merging.hpp)
    } else if (options.rule == PruneRule::swa) {
      const double age = model.expert(j).age;
      prune_it = zeta(j) / (age * age) < options.threshold;
    } else {
      prune_it = coverage(j) >= 1.0 && zeta(j) < options.threshold;
    }
    remove[static_cast<std::size_t>(j)] = prune_it;
    kept -= prune_it ? 1 : 0;
  }
  if (kept == 0 && k > 0) {  // never the last expert: keep the most active one
    Eigen::Index best = 0;
    zeta.maxCoeff(&best);
    remove[static_cast<std::size_t>(best)] = false;
  }
  return remove;
}

int prune(Model& model, Vector& zeta, const Data& today, const PruningOptions& options) {
  if (options.rule == PruneRule::merge) {
    std::vector<ExpertStatistics> stats = streamed_statistics(model, today, Weights::joint);
    add_remembered_evidence(model, stats, 0.0);  // every expert's, reached today or not: the test weighs them all
    return merge_experts(model, zeta, stats, options.merge_level);
  }
  const std::vector<bool> remove = experts_to_prune(model, zeta, today, options);
  Vector survivors(model.size());
  int count = 0;
  for (int j = 0; j < model.size(); ++j)
    if (!remove[static_cast<std::size_t>(j)]) survivors(count++) = zeta(j);
  const int removed = model.size() - count;
  model.remove_experts(remove);
  zeta = normalise_activity(survivors.head(count));
  return removed;
}

}  // namespace wsmoe
