#pragma once
/// The `"auto"` values of the run config: hyperparameters derived per trial from the data the learner has
/// seen when it starts (its first day), in the units the model learns in, so that one rule fits data of
/// any scale (docs/config.md, *Automatic values*).
///
/// With D inputs and N points on the first day and T days (model units: z-scores under `standardize`):
///
///   online.gate_variance   = r² / (D + 2), r² the median over the day's points of the squared distance to
///                            the m-th nearest neighbour, m = kPointsPerParameter · (D + 1)
///   online.expert_variance = kExpertVarianceShare · s̄²,  s̄² = tr Cov(y) / M over the day
///   online.p_init          = 1 / (kPriorPoints · gate_variance)
///   online.window          = N · T
///
/// - Gate variance: a Gaussian gate with the second moment of a ball around a point that holds m of the
///   day's points (a ball of radius r in D dimensions has D·r²/(D+2), the gate D·v), so each expert has
///   kPointsPerParameter points per parameter of its line, whatever the scale of the inputs and however
///   they are spread: measured by neighbours, not by the covariance, a task whose inputs lie along
///   trajectories (a robot's) gets gates as narrow as its trajectories need.
/// - Expert variance: σ² of every expert, the outputs' mean variance: the responsibilities h_j then
///   follow the gates more than the experts' errors, so an expert is fitted to its own region (a locally
///   weighted fit) instead of losing its points to a neighbour whose line happens to be closer.
/// - p_init: P = p_init·I is the RLS prior's covariance; its precision 1/p_init against the Gram matrix a
///   point adds to a slope (≈ gate_variance for inputs spread as the gate) is a prior worth kPriorPoints
///   points, whatever the scale of the inputs: a tenth of a point only keeps RLS well posed until the
///   expert's own points determine its line.
/// - Window: α_j of (4.1) averages h_j over the last L points; over a run of T days like the first, L = N·T
///   makes it the share of everything the run learns, so the experts of earlier days keep their prior
///   (with L = 25, the thesis' value, they lose it within a day of 400 points and are forgotten).
#include <string>
#include <string_view>
#include <vector>

#include "core/options.hpp"
#include "core/types.hpp"
#include "experiment/config.hpp"

namespace wsmoe {

/// The rules' constants, chosen on the suite's tasks (docs/config.md, *Automatic values*).
inline constexpr double kPointsPerParameter = 3.0;
inline constexpr double kExpertVarianceShare = 1.0;
inline constexpr double kPriorPoints = 0.1;

/// What the rules see: the first day's data in model units and the number of days of the run.
struct AutoInputs {
  const Data& first_day;
  int days = 1;
};

/// One key that may be "auto".
struct AutoKey {
  std::string_view path;        ///< its config path ("online.gate_variance")
  std::string_view column;      ///< its column in trials.csv and key in model.json's "online" object
  double OnlineOptions::*value; ///< the number it resolves to
  bool AutoOnline::*automatic;  ///< whether the config leaves it "auto"
  std::string rule;             ///< the rule, as the schema and docs/config.md state it
  /// The value from what the run knows at its start and the keys resolved before it.
  double (*resolve)(const AutoInputs& inputs, const OnlineOptions& resolved);
};

/// The keys that may be "auto", in the order they resolve (p_init depends on the gate variance).
const std::vector<AutoKey>& auto_keys();

/// `config.online` with each of its "auto" keys resolved from `inputs` and the others as set. A value from
/// `carried` (a continued run's model: what that model learned with) takes the place of a rule, so a
/// continued run keeps its model's values.
OnlineOptions resolve_online(const RunConfig& config, const AutoInputs& inputs, const OnlineOptions* carried = nullptr);

}  // namespace wsmoe
