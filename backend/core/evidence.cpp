#include "core/evidence.hpp"

#include "core/em.hpp"

namespace wsmoe {

std::vector<bool> add_remembered_evidence(const Model& model, std::vector<ExpertStatistics>& today,
                                          double min_weight) {
  std::vector<bool> reached(today.size());
  for (int k = 0; k < model.size(); ++k) {
    ExpertStatistics& s = today[static_cast<std::size_t>(k)];
    reached[static_cast<std::size_t>(k)] = s.weight >= min_weight;
    s = sum(s, model.expert(k).evidence);
  }
  return reached;
}

void remember_evidence(Model& model, const Data& data, double decay) {
  const std::vector<ExpertStatistics> today = streamed_statistics(model, data, Weights::joint);
  for (int k = 0; k < model.size(); ++k) {
    Expert& e = model.expert(k);
    e.evidence = sum(today[static_cast<std::size_t>(k)], scaled(e.evidence, decay));
  }
}

}  // namespace wsmoe
