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

/// At most this many of the first day's points measure its neighbour distances (evenly spaced in the day's
/// order), so the rule costs O(kMaxNeighbourPoints² · D) however long the day is.
constexpr Eigen::Index kMaxNeighbourPoints = 1000;

double auto_gate_variance(const AutoInputs& inputs, const OnlineOptions&) {
  const Matrix& x = inputs.first_day.inputs;
  if (x.rows() < 2) return 1.0;
  const Eigen::Index d = x.cols();
  const Eigen::Index step = (x.rows() + kMaxNeighbourPoints - 1) / kMaxNeighbourPoints;
  const Matrix points = x(Eigen::seq(0, x.rows() - 1, step), Eigen::all);
  const Eigen::Index n = points.rows();
  // m: the points one expert gets (kPointsPerParameter per parameter of its line), counted among the sample.
  const double share = kPointsPerParameter * static_cast<double>(d + 1) / static_cast<double>(x.rows());
  const auto m = std::clamp<Eigen::Index>(static_cast<Eigen::Index>(std::lround(share * static_cast<double>(n))), 1,
                                          n - 1);
  std::vector<double> radii(static_cast<std::size_t>(n));
  std::vector<double> distances(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j)
      distances[static_cast<std::size_t>(j)] = (points.row(j) - points.row(i)).squaredNorm();
    // The point itself is at distance 0, so its m-th neighbour is element m.
    std::nth_element(distances.begin(), distances.begin() + m, distances.end());
    radii[static_cast<std::size_t>(i)] = distances[static_cast<std::size_t>(m)];
  }
  std::nth_element(radii.begin(), radii.begin() + n / 2, radii.end());
  const double r2 = radii[static_cast<std::size_t>(n / 2)];
  // A ball of radius r in D dimensions has second moment D·r²/(D+2), a Gaussian of variance v·I has D·v.
  const double variance = r2 / static_cast<double>(d + 2);
  return variance > 0.0 ? variance : mean_variance(x);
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
       "r²/(D+2), r² the median squared distance from a point of the first day to its m-th nearest neighbour, m = " +
           format_number(kPointsPerParameter) + "·(D+1): a gate as wide as a ball holding " +
           format_number(kPointsPerParameter) + " points per parameter of a line",
       auto_gate_variance},
      {"online.expert_variance", "expert_variance", &OnlineOptions::expert_variance, &AutoOnline::expert_variance,
       format_number(kExpertVarianceShare) + "·s̄², s̄² the first day's mean output variance", auto_expert_variance},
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
