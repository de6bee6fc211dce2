#include "experiment/model_json.hpp"

#include "experiment/auto_values.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "experiment/json_reader.hpp"

namespace wsmoe {
namespace {

using nlohmann::json;

/// Priors whose sum is this close to 1 are kept as they are (so a round trip is exact)...
constexpr double kPriorSumExact = 1e-12;
/// ...within this they are renormalised; beyond it the file is rejected.
constexpr double kPriorSumTolerance = 1e-6;
/// Largest |C_ij − C_ji| accepted, relative to the largest |C_ij|.
constexpr double kSymmetryTolerance = 1e-9;

// -------------------------------------------------------------------- writing

json vector_to_json(const Vector& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

/// A list of rows.
json matrix_to_json(const Matrix& m) {
  json out = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) out.push_back(vector_to_json(m.row(r).transpose()));
  return out;
}

// -------------------------------------------------------------------- reading

[[noreturn]] void raise_model_error(FieldErrorKind kind, const std::string& field, const std::string& message) {
  throw ModelFormatError(field, message, kind);
}

/// The object at `path`: a reader that names its members' paths.
JsonReader object_at(const json& value, const std::string& path) {
  return JsonReader(value, path, raise_model_error, "the model");
}

/// A finite number in `range`; `reader` raises (any reader will do: messages carry the path).
double number_at(const JsonReader& reader, const json& value, const std::string& path, const Range& range = {}) {
  if (!value.is_number()) {
    reader.raise(FieldErrorKind::invalid, path, path + " must be a number, found " + value.type_name());
  }
  return reader.number(value, path, range);
}

/// The required number at `key`.
double number(JsonReader& reader, std::string_view key, const Range& range = {}) {
  return number_at(reader, reader.required(key), reader.path(key), range);
}

/// The required integer at `key`, at least `minimum` and within int.
int count(JsonReader& reader, std::string_view key, int minimum) {
  const json& value = reader.required(key);
  if (!value.is_number_integer()) reader.fail(reader.path(key), "an integer", value);
  const auto n = value.get<std::int64_t>();
  if (n < minimum || n > std::numeric_limits<int>::max())
    reader.fail(reader.path(key), "an integer of at least " + std::to_string(minimum), value);
  return static_cast<int>(n);
}

/// `value` is an array of `size` items (`items` names them: "numbers", "rows").
void check_array(const JsonReader& reader, const json& value, const std::string& path, Eigen::Index size,
                 const char* items) {
  if (!value.is_array()) reader.fail(path, "an array", value);
  if (static_cast<Eigen::Index>(value.size()) != size) {
    reader.raise(FieldErrorKind::invalid, path,
                 path + " must have " + std::to_string(size) + " " + items + ", found " + std::to_string(value.size()));
  }
}

Vector vector_at(const JsonReader& reader, const json& value, const std::string& path, Eigen::Index size) {
  check_array(reader, value, path, size, "numbers");
  Vector out(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    const auto index = static_cast<std::size_t>(i);
    out(i) = number_at(reader, value[index], index_path(path, index));
  }
  return out;
}

/// The required vector of `size` numbers at `key`.
Vector vector(JsonReader& reader, std::string_view key, Eigen::Index size) {
  return vector_at(reader, reader.required(key), reader.path(key), size);
}

/// The required `rows`×`cols` matrix at `key`, a list of rows.
Matrix matrix(JsonReader& reader, std::string_view key, Eigen::Index rows, Eigen::Index cols) {
  const json& value = reader.required(key);
  const std::string path = reader.path(key);
  check_array(reader, value, path, rows, "rows");
  // Every row's length before the allocation, so that a short file cannot ask for a huge matrix.
  for (std::size_t r = 0; r < static_cast<std::size_t>(rows); ++r)
    check_array(reader, value[r], index_path(path, r), cols, "numbers");
  Matrix out(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const auto index = static_cast<std::size_t>(r);
    out.row(r) = vector_at(reader, value[index], index_path(path, index), cols);
  }
  return out;
}

/// A gate covariance must be symmetric (within kSymmetryTolerance) and positive definite with a finite
/// inverse: every pivot L_ii² of its Cholesky factor at least the smallest normal double, so that the
/// precision Σ⁻¹ the densities use cannot overflow.
void check_covariance(const Matrix& covariance, const std::string& path) {
  const double scale = covariance.cwiseAbs().maxCoeff();
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * scale)
    raise_model_error(FieldErrorKind::invalid, path, path + " must be symmetric");
  const Eigen::LLT<Matrix> llt(0.5 * (covariance + covariance.transpose()));
  const auto pivots = llt.matrixLLT().diagonal().array().square();
  if (llt.info() != Eigen::Success || !(pivots >= std::numeric_limits<double>::min()).all() ||
      !pivots.isFinite().all())
    raise_model_error(FieldErrorKind::invalid, path, path + " must be positive definite (with a finite inverse)");
}

/// The required vector at `key`, every entry positive.
Vector positive_vector(JsonReader& reader, std::string_view key, Eigen::Index size) {
  Vector out = vector(reader, key, size);
  for (Eigen::Index i = 0; i < size; ++i)
    if (!(out(i) > 0.0)) reader.fail(index_path(reader.path(key), static_cast<std::size_t>(i)), "positive", out(i));
  return out;
}

/// The `standardize` statistics, each entry finite and the stds positive.
Standardizer read_standardizer(JsonReader& in, int input_dim, int output_dim) {
  Standardizer s;
  s.input_mean = vector(in, "input_mean", input_dim);
  s.input_std = positive_vector(in, "input_std", input_dim);
  s.output_mean = vector(in, "output_mean", output_dim);
  s.output_std = positive_vector(in, "output_std", output_dim);
  return s;
}

/// An expert's remembered evidence (evidence.hpp): centre (D), gram ((D+1)×(D+1), symmetric, positive
/// semidefinite, its last diagonal entry — the weight — positive), cross ((D+1)×M), target_energy ≥ 0.
ExpertStatistics read_evidence(JsonReader& in, int input_dim, int output_dim) {
  ExpertStatistics s;
  s.centre = vector(in, "centre", input_dim);
  s.gram = matrix(in, "gram", input_dim + 1, input_dim + 1);
  const std::string gram_path = in.path("gram");
  const double scale = s.gram.cwiseAbs().maxCoeff();
  if ((s.gram - s.gram.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * scale)
    raise_model_error(FieldErrorKind::invalid, gram_path, gram_path + " must be symmetric");
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(0.5 * (s.gram + s.gram.transpose()), Eigen::EigenvaluesOnly);
  if (eigen.info() != Eigen::Success || eigen.eigenvalues().minCoeff() < -kSymmetryTolerance * scale)
    raise_model_error(FieldErrorKind::invalid, gram_path, gram_path + " must be positive semidefinite");
  s.weight = s.gram(input_dim, input_dim);
  if (!(s.weight > 0.0))
    raise_model_error(FieldErrorKind::invalid, gram_path,
                      gram_path + ": its last diagonal entry (the weight) must be positive, found " + json(s.weight).dump());
  s.cross = matrix(in, "cross", input_dim + 1, output_dim);
  s.target_energy = number(in, "target_energy", at_least(0.0));
  return s;
}

/// The priors are kept when they sum to 1, renormalised when nearly so, and rejected otherwise.
void check_priors(Model& model) {
  double total = 0.0;
  for (const auto& e : model.experts()) total += e.alpha;
  if (std::abs(total - 1.0) > kPriorSumTolerance)
    raise_model_error(FieldErrorKind::invalid, "gates", "gates: the priors (alpha) sum to " + json(total).dump() + ", not 1");
  if (std::abs(total - 1.0) > kPriorSumExact) model.normalise_priors();
}

}  // namespace

nlohmann::json model_to_json(const Model& model, const std::optional<Standardizer>& standardizer,
                             const std::optional<OnlineOptions>& online) {
  json gates = json::array();
  json experts = json::array();
  for (const Expert& e : model.experts()) {
    gates.push_back({{"alpha", e.alpha},
                     {"mean", vector_to_json(e.gate.mean())},
                     {"covariance", matrix_to_json(e.gate.covariance())},
                     {"age", e.age},
                     {"swa", e.swa}});
    json expert = {{"beta", matrix_to_json(e.beta)}, {"variance", e.variance}};
    if (e.rls_p.size() > 0) expert["rls_p"] = matrix_to_json(e.rls_p);
    expert["rls_denominator"] = e.rls_denominator;
    if (!e.evidence.empty()) {
      expert["evidence"] = {{"centre", vector_to_json(e.evidence.centre)},
                            {"gram", matrix_to_json(e.evidence.gram)},
                            {"cross", matrix_to_json(e.evidence.cross)},
                            {"target_energy", e.evidence.target_energy}};
    }
    experts.push_back(std::move(expert));
  }
  json out = {{"schema_version", kModelSchemaVersion},
              {"input_dim", model.input_dim()},
              {"output_dim", model.output_dim()},
              {"day", model.day()},
              {"rls_centre", to_string(model.rls_centre())},
              {"gates", std::move(gates)},
              {"experts", std::move(experts)}};
  if (standardizer) {
    out["standardize"] = {{"input_mean", vector_to_json(standardizer->input_mean)},
                          {"input_std", vector_to_json(standardizer->input_std)},
                          {"output_mean", vector_to_json(standardizer->output_mean)},
                          {"output_std", vector_to_json(standardizer->output_std)}};
  }
  if (online) {
    json values = json::object();
    for (const AutoKey& key : auto_keys()) values[std::string(key.column)] = (*online).*key.value;
    out["online"] = std::move(values);
  }
  return out;
}

SavedModel model_from_json(const nlohmann::json& document, double p_init, RlsCentre unnamed_centre) {
  if (!(p_init > 0.0) || !std::isfinite(p_init)) throw std::invalid_argument("model_from_json: p_init must be positive");
  JsonReader root = object_at(document, "");
  if (root.has("schema_version")) {
    const int version = count(root, "schema_version", 1);
    if (version > kModelSchemaVersion)
      root.raise(FieldErrorKind::invalid, "schema_version",
                 "schema_version " + std::to_string(version) + " is newer than this wsmoe reads (up to " +
                     std::to_string(kModelSchemaVersion) + "): upgrade wsmoe to load the model");
  }
  const int d = count(root, "input_dim", 1);
  const int m = count(root, "output_dim", 1);
  const json& gates = root.required("gates");
  const json& experts = root.required("experts");
  if (!gates.is_array() || gates.empty()) root.fail("gates", "a non-empty array", gates);
  if (!experts.is_array()) root.fail("experts", "an array", experts);
  if (experts.size() != gates.size()) {
    root.raise(FieldErrorKind::conflict, "experts",
               "experts must have as many entries as gates (" + std::to_string(gates.size()) + "), found " +
                   std::to_string(experts.size()));
  }

  SavedModel saved{Model(d, m), std::nullopt, std::nullopt};
  if (const json* online = root.find("online")) {
    JsonReader values = object_at(*online, "online");
    // Every value or none: a continued run takes each of them in place of its rule.
    saved.online = OnlineOptions{};
    for (const AutoKey& key : auto_keys())
      (*saved.online).*key.value = number(values, std::string(key.column), positive());
    p_init = saved.online->p_init;
  }
  saved.model.set_day(count(root, "day", 0));
  RlsCentre centre = unnamed_centre;
  root.read_enum("rls_centre", centre);
  saved.model.set_rls_centre(centre);
  for (std::size_t k = 0; k < gates.size(); ++k) {
    JsonReader gate = object_at(gates[k], index_path("gates", k));
    JsonReader out = object_at(experts[k], index_path("experts", k));
    Expert e;
    e.alpha = number(gate, "alpha", at_least(0.0));
    const Vector mean = vector(gate, "mean", d);
    const Matrix covariance = matrix(gate, "covariance", d, d);
    check_covariance(covariance, gate.path("covariance"));
    e.gate = Gaussian(mean, covariance);
    e.age = number(gate, "age", at_least(1.0));
    e.swa = number(gate, "swa", at_least(0.0));
    e.beta = matrix(out, "beta", d + 1, m);
    e.variance = number(out, "variance", positive());
    e.rls_p = out.has("rls_p") ? matrix(out, "rls_p", d + 1, d + 1) : Matrix(p_init * Matrix::Identity(d + 1, d + 1));
    e.rls_denominator = out.has("rls_denominator") ? number(out, "rls_denominator", at_least(0.0)) : 1.0;
    if (const json* evidence = out.find("evidence")) {
      JsonReader statistics = object_at(*evidence, out.path("evidence"));
      e.evidence = read_evidence(statistics, d, m);
    }
    saved.model.add_expert(std::move(e));
  }
  check_priors(saved.model);
  if (const json* standardize = root.find("standardize")) {
    JsonReader statistics = object_at(*standardize, "standardize");
    saved.standardizer = read_standardizer(statistics, d, m);
  }
  return saved;
}

}  // namespace wsmoe
