#include "experiment/auto_values.hpp"

#include <algorithm>
#include <cmath>

#include "experiment/number_text.hpp"

namespace wsmoe {
namespace {

/// The mean over columns of each column's (population) variance, tr Cov / columns; 1 for fewer than two rows.
double mean_variance(const Matrix& values) {
  if (values.rows() < 2) return 1.0;
  const Matrix centered = values.rowwise() - values.colwise().mean();
  const double variance = centered.squaredNorm() / static_cast<double>(values.rows() * values.cols());
  return variance > 0.0 ? variance : 1.0;
}

double auto_gate_variance(const AutoInputs& inputs, const OnlineOptions&) {
  const Data& day = inputs.first_day;
  const auto d = static_cast<double>(day.input_dim());
  const double experts = std::max(1.0, static_cast<double>(day.size()) / (kPointsPerParameter * (d + 1.0)));
  return mean_variance(day.inputs) * std::pow(experts, -2.0 / d);
}

double auto_expert_variance(const AutoInputs& inputs, const OnlineOptions&) {
  return kExpertVarianceShare * mean_variance(inputs.first_day.targets);
}

double auto_p_init(const AutoInputs&, const OnlineOptions& resolved) {
  return 1.0 / (kPriorPoints * resolved.gate_variance);
}

double auto_window(const AutoInputs& inputs, const OnlineOptions&) {
  return std::max(1.0, static_cast<double>(inputs.first_day.size()) * static_cast<double>(inputs.days));
}

}  // namespace

const std::vector<AutoKey>& auto_keys() {
  static const std::vector<AutoKey> keys{
      {"online.gate_variance", "gate_variance", &OnlineOptions::gate_variance, &AutoOnline::gate_variance,
       "v̄·K^(−2/D), K = max(1, N/(" + format_number(kPointsPerParameter) +
           "·(D+1))): a gate per " + format_number(kPointsPerParameter) + " points per parameter of a line",
       auto_gate_variance},
      {"online.expert_variance", "expert_variance", &OnlineOptions::expert_variance, &AutoOnline::expert_variance,
       format_number(kExpertVarianceShare) + "·s̄², a share of the outputs' mean variance", auto_expert_variance},
      {"online.p_init", "p_init", &OnlineOptions::p_init, &AutoOnline::p_init,
       "1/(" + format_number(kPriorPoints) + "·gate_variance): an RLS prior worth " + format_number(kPriorPoints) +
           " point(s)",
       auto_p_init},
      {"online.window", "window", &OnlineOptions::window, &AutoOnline::window,
       "N·T, the first day's points times the days: α averages over the whole run", auto_window},
  };
  return keys;
}

OnlineOptions resolve_online(const RunConfig& config, const AutoInputs& inputs, const OnlineOptions* carried) {
  OnlineOptions online = config.online;
  for (const AutoKey& key : auto_keys()) {
    if (!(config.online_auto.*key.automatic)) continue;
    online.*key.value = carried != nullptr ? carried->*key.value : key.resolve(inputs, online);
  }
  return online;
}

}  // namespace wsmoe
