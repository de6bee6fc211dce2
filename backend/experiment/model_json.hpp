#pragma once
/// model.json ⇄ Model, the schema of DESIGN.md §8:
///   {"input_dim", "output_dim", "day",
///    "gates":   [{"alpha", "mean", "covariance", "age", "swa"}],
///    "experts": [{"beta", "variance"}],
///    "standardize": {"input_mean", "input_std", "output_mean", "output_std"}   (when used)}
/// gates[k] and experts[k] describe expert k; covariance is a D×D list of rows,
/// beta a (D+1)×M list of rows (inputs, then bias). Extensions: experts[k]
/// may carry "rls_p" ((D+1)×(D+1)) and "rls_denominator"; a model read without
/// them restarts RLS at P = p_init·I, D_j = 1.
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "core/model.hpp"
#include "experiment/standardize.hpp"

namespace wsmoe {

/// A model file that does not fit the schema; `field` is the JSON path ("gates[3].covariance").
class ModelFormatError : public std::runtime_error {
 public:
  ModelFormatError(std::string field, const std::string& message)
      : std::runtime_error(message), field_(std::move(field)) {}
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  std::string field_;
};

struct SavedModel {
  Model model;
  std::optional<Standardizer> standardizer;
};

nlohmann::json model_to_json(const Model& model, const std::optional<Standardizer>& standardizer);
/// Validates shapes, finiteness, α ≥ 0, σ² > 0 and positive definite covariances.
SavedModel model_from_json(const nlohmann::json& document, double p_init);

}  // namespace wsmoe
