#pragma once
/// model.json ⇄ Model, the schema of docs/experiments.md:
///   {"schema_version", "input_dim", "output_dim", "day", "rls_centre",
///    "gates":   [{"alpha", "mean", "covariance", "age", "swa"}],
///    "experts": [{"beta", "variance"}],
///    "standardize": {"input_mean", "input_std", "output_mean", "output_std"}   (when used),
///    "online": {"gate_variance", "expert_variance", "p_init"}   (what the model learned with)}
/// gates[k] and experts[k] describe expert k; covariance is a D×D list of rows,
/// beta a (D+1)×M list of rows (inputs, then bias). Extensions: experts[k]
/// may carry "rls_p" ((D+1)×(D+1)) and "rls_denominator"; a model read without
/// them restarts RLS at P = p_init·I, D_j = 1. rls_p is P_j in the coordinates "rls_centre" names, the
/// online.rls_centre of the run that wrote it (rls.hpp): x̃ = [x; 1] for `origin`, z = [x − μ_j; 1] with μ_j the
/// gate's "mean" in the same file for `gate`; a file without "rls_centre" (written before it) is read in the
/// coordinates the reader names, the continuing run's own. A run continued from the file re-expresses each P
/// in its own value's coordinates (express_rls_in), exactly. experts[k] may
/// carry "evidence" {"centre", "gram", "cross", "target_energy"}, what the expert remembers of earlier
/// nights (evidence.hpp).
///
/// Schema versions: 1, the files before "schema_version" existed (read as version 1); 2 adds
/// "schema_version" and "evidence". Every version-1 file is a valid version-2 file.
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/field_error.hpp"

#include "core/model.hpp"
#include "core/options.hpp"
#include "experiment/standardize.hpp"

namespace wsmoe {

/// A model file that does not fit the schema; `field` is the JSON path ("gates[3].covariance").
class ModelFormatError : public FieldError {
 public:
  using FieldError::FieldError;
};

/// The schema version model_to_json writes and the newest model_from_json reads.
inline constexpr int kModelSchemaVersion = 2;

struct SavedModel {
  Model model;
  std::optional<Standardizer> standardizer;
  /// The values of the keys that may be "auto" (auto_values.hpp) the model learned with, which a run
  /// continued from it takes for its own "auto" keys; only those members are meaningful.
  std::optional<OnlineOptions> online;
};

/// Numbers are written with round-trip precision, so writing and reading gives back the same bits.
/// rls_p is written when the expert has one. A non-finite number is written as null (nlohmann's
/// rule), which model_from_json rejects, as it does a model without experts.
nlohmann::json model_to_json(const Model& model, const std::optional<Standardizer>& standardizer,
                             const std::optional<OnlineOptions>& online = std::nullopt);
/// Validates shapes, finiteness, α ≥ 0, σ² > 0 and positive definite covariances.
///
/// Optional: schema_version (an integer from 1 to kModelSchemaVersion; a newer one is refused).
/// Required: input_dim, output_dim ≥ 1, day ≥ 0 (integers); gates and experts, arrays of the
/// same length ≥ 1; per gate alpha ≥ 0, mean (D), covariance (D×D, symmetric within 1e-9 of
/// its largest entry, positive definite), age ≥ 1, swa ≥ 0; per expert beta ((D+1)×M) and
/// variance > 0. Optional: rls_p ((D+1)×(D+1); absent: p_init·I), rls_denominator (≥ 0;
/// absent: 1), standardize (every std > 0), online (all four values, each > 0; its p_init
/// replaces the argument for experts without rls_p), per expert evidence (centre (D), gram
/// ((D+1)×(D+1), symmetric, positive semidefinite, last diagonal entry > 0), cross ((D+1)×M),
/// target_energy ≥ 0), rls_centre ("origin" or "gate"; absent: `unnamed_centre`, the model's tag either
/// way). Priors summing to within 1e-12 of 1 are kept as
/// they are, within 1e-6 renormalised, otherwise rejected (field "gates"). Keys the schema
/// does not know (a snapshot's epsilon, accepted) are ignored. Throws ModelFormatError with
/// the JSON path of the first bad field ("" for the document itself, "gates[2].covariance",
/// "experts[0].beta[1][0]"), a what() that starts with it (but for the document itself) and the
/// kind missing for an absent required field, conflict for experts that do not match the gates;
/// std::invalid_argument for p_init ≤ 0.
SavedModel model_from_json(const nlohmann::json& document, double p_init,
                           RlsCentre unnamed_centre = RlsCentre::origin);

}  // namespace wsmoe
