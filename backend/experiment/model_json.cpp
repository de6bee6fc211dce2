#include "experiment/model_json.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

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

std::string member_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw ModelFormatError(field, field.empty() ? message : field + ": " + message);
}

/// A JSON object with the path it was found at; reads its members with their paths.
class ObjectReader {
 public:
  ObjectReader(const json& value, std::string path) : value_(value), path_(std::move(path)) {
    if (!value_.is_object()) fail(path_, "must be an object");
  }

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string path_of(const std::string& key) const { return member_path(path_, key); }
  [[nodiscard]] bool has(const std::string& key) const { return value_.contains(key); }

  [[nodiscard]] const json& required(const std::string& key) const {
    const auto it = value_.find(key);
    if (it == value_.end()) fail(path_of(key), "is required");
    return *it;
  }

  /// A finite number.
  [[nodiscard]] double number(const std::string& key) const { return read_number(required(key), path_of(key)); }

  /// A finite number that is at least `minimum` (or above it, when `strict`).
  [[nodiscard]] double number_at_least(const std::string& key, double minimum, bool strict = false) const {
    const double value = number(key);
    if (strict ? !(value > minimum) : !(value >= minimum))
      fail(path_of(key), std::string("must be ") + (strict ? "greater than " : "at least ") + json(minimum).dump());
    return value;
  }

  [[nodiscard]] int integer_at_least(const std::string& key, int minimum) const {
    const json& value = required(key);
    if (!value.is_number_integer()) fail(path_of(key), "must be an integer");
    const auto n = value.get<std::int64_t>();
    if (n < minimum || n > std::numeric_limits<int>::max())
      fail(path_of(key), "must be an integer of at least " + std::to_string(minimum));
    return static_cast<int>(n);
  }

  [[nodiscard]] Vector vector(const std::string& key, Eigen::Index size) const {
    return read_vector(required(key), path_of(key), size);
  }

  [[nodiscard]] Matrix matrix(const std::string& key, Eigen::Index rows, Eigen::Index cols) const {
    const json& value = required(key);
    const std::string path = path_of(key);
    check_array(value, path, rows, "rows");
    // Every row's length before the allocation, so that a short file cannot ask for a huge matrix.
    for (Eigen::Index r = 0; r < rows; ++r)
      check_array(value[static_cast<std::size_t>(r)], index_path(path, static_cast<std::size_t>(r)), cols, "numbers");
    Matrix out(rows, cols);
    for (Eigen::Index r = 0; r < rows; ++r)
      out.row(r) = read_vector(value[static_cast<std::size_t>(r)], index_path(path, static_cast<std::size_t>(r)), cols);
    return out;
  }

  static double read_number(const json& value, const std::string& path) {
    if (!value.is_number()) fail(path, "must be a number, found " + std::string(value.type_name()));
    const auto x = value.get<double>();
    if (!std::isfinite(x)) fail(path, "must be finite");
    return x;
  }

  static void check_array(const json& value, const std::string& path, Eigen::Index size, const char* items) {
    if (!value.is_array()) fail(path, "must be an array");
    if (static_cast<Eigen::Index>(value.size()) != size)
      fail(path, "must have " + std::to_string(size) + " " + items + ", found " + std::to_string(value.size()));
  }

  static Vector read_vector(const json& value, const std::string& path, Eigen::Index size) {
    check_array(value, path, size, "numbers");
    Vector out(size);
    for (Eigen::Index i = 0; i < size; ++i)
      out(i) = read_number(value[static_cast<std::size_t>(i)], index_path(path, static_cast<std::size_t>(i)));
    return out;
  }

 private:
  const json& value_;
  std::string path_;
};

/// A gate covariance must be symmetric (within kSymmetryTolerance) and positive definite with a finite
/// inverse: every pivot L_ii² of its Cholesky factor at least the smallest normal double, so that the
/// precision Σ⁻¹ the densities use cannot overflow.
void check_covariance(const Matrix& covariance, const std::string& path) {
  const double scale = covariance.cwiseAbs().maxCoeff();
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * scale)
    fail(path, "must be symmetric");
  const Eigen::LLT<Matrix> llt(0.5 * (covariance + covariance.transpose()));
  const auto pivots = llt.matrixLLT().diagonal().array().square();
  if (llt.info() != Eigen::Success || !(pivots >= std::numeric_limits<double>::min()).all() ||
      !pivots.isFinite().all())
    fail(path, "must be positive definite (with a finite inverse)");
}

/// The `standardize` statistics, each entry finite and the stds positive.
Standardizer read_standardizer(const ObjectReader& in, int input_dim, int output_dim) {
  Standardizer s;
  s.input_mean = in.vector("input_mean", input_dim);
  s.input_std = in.vector("input_std", input_dim);
  s.output_mean = in.vector("output_mean", output_dim);
  s.output_std = in.vector("output_std", output_dim);
  for (const auto& [key, stds] : {std::pair{"input_std", &s.input_std}, std::pair{"output_std", &s.output_std}})
    for (Eigen::Index i = 0; i < stds->size(); ++i)
      if (!((*stds)(i) > 0.0)) fail(index_path(in.path_of(key), static_cast<std::size_t>(i)), "must be positive");
  return s;
}

/// The priors are kept when they sum to 1, renormalised when nearly so, and rejected otherwise.
void check_priors(Model& model) {
  double total = 0.0;
  for (const auto& e : model.experts()) total += e.alpha;
  if (std::abs(total - 1.0) > kPriorSumTolerance)
    fail("gates", "the priors (alpha) sum to " + json(total).dump() + ", not 1");
  if (std::abs(total - 1.0) > kPriorSumExact) model.normalise_priors();
}

}  // namespace

nlohmann::json model_to_json(const Model& model, const std::optional<Standardizer>& standardizer) {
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
    experts.push_back(std::move(expert));
  }
  json out = {{"input_dim", model.input_dim()},
              {"output_dim", model.output_dim()},
              {"day", model.day()},
              {"gates", std::move(gates)},
              {"experts", std::move(experts)}};
  if (standardizer) {
    out["standardize"] = {{"input_mean", vector_to_json(standardizer->input_mean)},
                          {"input_std", vector_to_json(standardizer->input_std)},
                          {"output_mean", vector_to_json(standardizer->output_mean)},
                          {"output_std", vector_to_json(standardizer->output_std)}};
  }
  return out;
}

SavedModel model_from_json(const nlohmann::json& document, double p_init) {
  if (!(p_init > 0.0) || !std::isfinite(p_init)) throw std::invalid_argument("model_from_json: p_init must be positive");
  const ObjectReader root(document, "");
  const int d = root.integer_at_least("input_dim", 1);
  const int m = root.integer_at_least("output_dim", 1);
  const json& gates = root.required("gates");
  const json& experts = root.required("experts");
  if (!gates.is_array() || gates.empty()) fail("gates", "must be a non-empty array");
  if (!experts.is_array()) fail("experts", "must be an array");
  if (experts.size() != gates.size())
    fail("experts", "must have as many entries as gates (" + std::to_string(gates.size()) + "), found " +
                        std::to_string(experts.size()));

  SavedModel saved{Model(d, m), std::nullopt};
  saved.model.set_day(root.integer_at_least("day", 0));
  for (std::size_t k = 0; k < gates.size(); ++k) {
    const ObjectReader gate(gates[k], index_path("gates", k));
    const ObjectReader out(experts[k], index_path("experts", k));
    Expert e;
    e.alpha = gate.number_at_least("alpha", 0.0);
    const Vector mean = gate.vector("mean", d);
    const Matrix covariance = gate.matrix("covariance", d, d);
    check_covariance(covariance, gate.path_of("covariance"));
    e.gate = Gaussian(mean, covariance);
    e.age = gate.number_at_least("age", 1.0);
    e.swa = gate.number_at_least("swa", 0.0);
    e.beta = out.matrix("beta", d + 1, m);
    e.variance = out.number_at_least("variance", 0.0, /*strict=*/true);
    e.rls_p = out.has("rls_p") ? out.matrix("rls_p", d + 1, d + 1) : Matrix(p_init * Matrix::Identity(d + 1, d + 1));
    e.rls_denominator = out.has("rls_denominator") ? out.number_at_least("rls_denominator", 0.0) : 1.0;
    saved.model.add_expert(std::move(e));
  }
  check_priors(saved.model);
  if (root.has("standardize"))
    saved.standardizer = read_standardizer(ObjectReader(root.required("standardize"), "standardize"), d, m);
  return saved;
}

}  // namespace wsmoe
