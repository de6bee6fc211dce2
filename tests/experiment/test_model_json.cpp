// model.json: a bit-exact round trip, optional parts, priors and symmetry tolerances. The rejected
// models are the table tests/hostile/cases/model.json (tests/hostile/test_model.cpp).
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "experiment/model_json.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

constexpr double kPInit = 200.0;

/// A random symmetric positive definite n×n matrix with full-precision entries.
Matrix random_spd(Rng& rng, Eigen::Index n) {
  Matrix a(n, n);
  for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = rng.normal();
  Matrix spd = a * a.transpose() + 0.1 * Matrix::Identity(n, n);
  return 0.5 * (spd + spd.transpose());
}

Matrix random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  Matrix m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m(i) = rng.normal() * 3.0;
  return m;
}

/// Three experts on 2 inputs and 2 outputs; priors 0.7, 0.2, 0.1 (whose double sum is not exactly 1).
Model sample_model() {
  Rng rng(2024);
  Model model(2, 2);
  model.set_day(3);
  const double alphas[] = {0.7, 0.2, 0.1};
  for (const double alpha : alphas) {
    Expert e;
    e.alpha = alpha;
    e.gate = Gaussian(random_matrix(rng, 2, 1), random_spd(rng, 2));
    e.beta = random_matrix(rng, 3, 2);
    e.variance = 0.1 + rng.uniform();
    e.rls_p = random_spd(rng, 3);
    e.rls_denominator = rng.uniform(0.5, 3.0);
    e.age = 1.0 + rng.uniform(0.0, 4.0);
    e.swa = rng.uniform(0.0, 50.0);
    model.add_expert(e);
  }
  return model;
}

Standardizer sample_standardizer() {
  Standardizer s;
  s.input_mean = (Vector(2) << 0.3, -7.25).finished();
  s.input_std = (Vector(2) << 1.0 / 3.0, 2.5).finished();
  s.output_mean = (Vector(2) << std::sqrt(2.0), 0.0).finished();
  s.output_std = (Vector(2) << 1e-3, std::acos(-1.0)).finished();
  return s;
}

/// Serialises to text and back, as a file would.
SavedModel through_text(const Model& model, const std::optional<Standardizer>& standardizer) {
  return model_from_json(json::parse(model_to_json(model, standardizer).dump()), kPInit);
}

/// The field named by the ModelFormatError that `document` raises, or "(accepted)".
std::string error_field(const json& document) {
  try {
    model_from_json(document, kPInit);
  } catch (const ModelFormatError& e) {
    CHECK_MESSAGE(std::string(e.what()).find(e.field()) != std::string::npos, e.what());
    return e.field();
  }
  return "(accepted)";
}

/// The sample's JSON with one change applied.
json mutated(const std::function<void(json&)>& change) {
  json document = model_to_json(sample_model(), sample_standardizer());
  change(document);
  return document;
}

}  // namespace

TEST_CASE("a round trip through text is bit-exact") {
  const Model model = sample_model();
  double sum = 0.0;
  for (const Expert& e : model.experts()) sum += e.alpha;
  REQUIRE(sum != 1.0);  // the priors must survive as they are, not renormalised

  const SavedModel saved = through_text(model, sample_standardizer());
  const Model& back = saved.model;
  REQUIRE(back.size() == model.size());
  CHECK(back.input_dim() == 2);
  CHECK(back.output_dim() == 2);
  CHECK(back.day() == 3);
  for (int j = 0; j < model.size(); ++j) {
    const Expert& a = model.expert(j);
    const Expert& b = back.expert(j);
    CHECK(b.alpha == a.alpha);
    CHECK(b.gate.mean() == a.gate.mean());
    CHECK(b.gate.covariance() == a.gate.covariance());
    CHECK(b.gate.cholesky() == a.gate.cholesky());
    CHECK(b.gate.log_det() == a.gate.log_det());
    CHECK(b.beta == a.beta);
    CHECK(b.variance == a.variance);
    CHECK(b.rls_p == a.rls_p);
    CHECK(b.rls_denominator == a.rls_denominator);
    CHECK(b.age == a.age);
    CHECK(b.swa == a.swa);
  }
  // Predictions and likelihoods are identical, not merely close.
  Rng rng(7);
  Matrix x(50, 2);
  Matrix y(50, 2);
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = rng.normal() * 2.0;
  for (Eigen::Index i = 0; i < y.size(); ++i) y(i) = rng.normal() * 2.0;
  CHECK(back.predict_rows(x) == model.predict_rows(x));
  CHECK(back.log_likelihood(Data{x, y}) == model.log_likelihood(Data{x, y}));

  REQUIRE(saved.standardizer.has_value());
  const Standardizer s = sample_standardizer();
  CHECK(saved.standardizer->input_mean == s.input_mean);
  CHECK(saved.standardizer->input_std == s.input_std);
  CHECK(saved.standardizer->output_mean == s.output_mean);
  CHECK(saved.standardizer->output_std == s.output_std);
  // Writing again gives the same text.
  CHECK(model_to_json(back, saved.standardizer).dump() == model_to_json(model, s).dump());
}

TEST_CASE("the written document follows the schema of docs/experiments.md") {
  const json document = model_to_json(sample_model(), std::nullopt);
  CHECK(document.at("input_dim") == 2);
  CHECK(document.at("output_dim") == 2);
  CHECK(document.at("day") == 3);
  CHECK_FALSE(document.contains("standardize"));
  REQUIRE(document.at("gates").size() == 3);
  REQUIRE(document.at("experts").size() == 3);
  const json& gate = document["gates"][0];
  for (const char* key : {"alpha", "mean", "covariance", "age", "swa"}) CHECK_MESSAGE(gate.contains(key), key);
  CHECK(gate["alpha"] == 0.7);
  CHECK(gate["mean"].size() == 2);
  CHECK(gate["covariance"].size() == 2);
  CHECK(gate["covariance"][1].size() == 2);
  const json& expert = document["experts"][2];
  for (const char* key : {"beta", "variance", "rls_p", "rls_denominator"}) CHECK_MESSAGE(expert.contains(key), key);
  CHECK(expert["beta"].size() == 3);     // D inputs, then the bias
  CHECK(expert["beta"][0].size() == 2);  // M outputs
  const Model model = sample_model();
  CHECK(expert["beta"][2][1] == model.expert(2).beta(2, 1));
  CHECK(document["gates"][1]["covariance"][0][1] == model.expert(1).gate.covariance()(0, 1));
  CHECK_FALSE(through_text(model, std::nullopt).standardizer.has_value());
}

TEST_CASE("without RLS state a model restarts RLS at P = p_init·I, D = 1; unknown keys are ignored") {
  json document = model_to_json(sample_model(), std::nullopt);
  for (json& expert : document["experts"]) {
    expert.erase("rls_p");
    expert.erase("rls_denominator");
    expert["epsilon"] = 0.5;  // snapshots carry extra keys
  }
  document["accepted"] = true;
  const SavedModel saved = model_from_json(document, 50.0);
  for (const Expert& e : saved.model.experts()) {
    CHECK(e.rls_p == 50.0 * Matrix::Identity(3, 3));
    CHECK(e.rls_denominator == 1.0);
  }
  CHECK_THROWS_AS(model_from_json(document, 0.0), std::invalid_argument);
}

TEST_CASE("rls_centre names the coordinates of rls_p; a file without it is read in the reader's") {
  Model model = sample_model();
  model.set_rls_centre(RlsCentre::gate);
  json document = model_to_json(model, std::nullopt);
  CHECK(document.at("rls_centre") == "gate");
  // The file's value wins over the reader's; the saved P is kept as written (the learner re-expresses it).
  const SavedModel saved = model_from_json(document, kPInit, RlsCentre::origin);
  CHECK(saved.model.rls_centre() == RlsCentre::gate);
  CHECK(saved.model.expert(1).rls_p == model.expert(1).rls_p);
  CHECK(model_to_json(sample_model(), std::nullopt).at("rls_centre") == "origin");
  // Written before the key: the reader names the coordinates, the continuing run's own.
  document.erase("rls_centre");
  CHECK(model_from_json(document, kPInit, RlsCentre::gate).model.rls_centre() == RlsCentre::gate);
  CHECK(model_from_json(document, kPInit).model.rls_centre() == RlsCentre::origin);
  // A value outside the enum is an error that names the field.
  document["rls_centre"] = "centre";
  try {
    (void)model_from_json(document, kPInit);
    FAIL("accepted rls_centre \"centre\"");
  } catch (const ModelFormatError& e) {
    CHECK(e.field() == "rls_centre");
    CHECK(std::string(e.what()).find("origin") != std::string::npos);  // the allowed values
  }
}

TEST_CASE("priors off 1 by at most 1e-6 are renormalised, further off rejected") {
  const json close = mutated([](json& d) { d["gates"][2]["alpha"] = 0.1000005; });
  const SavedModel saved = model_from_json(close, kPInit);
  double sum = 0.0;
  for (const Expert& e : saved.model.experts()) sum += e.alpha;
  CHECK(sum == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(saved.model.expert(2).alpha < 0.1000005);
  CHECK(error_field(mutated([](json& d) { d["gates"][2]["alpha"] = 0.11; })) == "gates");
  CHECK(error_field(mutated([](json& d) {
          for (json& g : d["gates"]) g["alpha"] = 0.0;
        })) == "gates");
}

TEST_CASE("a covariance within 1e-9 of symmetric is accepted and symmetrised") {
  const json nearly = mutated([](json& d) {
    json& c = d["gates"][0]["covariance"];
    c[0][1] = c[0][1].get<double>() * (1.0 + 1e-12);
  });
  const SavedModel saved = model_from_json(nearly, kPInit);
  const Matrix& c = saved.model.expert(0).gate.covariance();
  CHECK(c(0, 1) == c(1, 0));
}


TEST_CASE("remembered evidence round-trips bit-exactly; the schema version is written") {
  Model model = sample_model();
  Rng rng(99);
  for (Expert& e : model.experts()) {
    e.evidence.centre = random_matrix(rng, 2, 1);
    e.evidence.gram = random_spd(rng, 3);
    e.evidence.weight = e.evidence.gram(2, 2);
    e.evidence.cross = random_matrix(rng, 3, 2);
    e.evidence.target_energy = rng.uniform(0.0, 10.0);
  }
  model.expert(1).evidence = ExpertStatistics{};  // an expert created today remembers nothing
  const json document = model_to_json(model, std::nullopt);
  CHECK(document.at("schema_version") == kModelSchemaVersion);
  CHECK_FALSE(document["experts"][1].contains("evidence"));
  const SavedModel saved = model_from_json(json::parse(document.dump()), kPInit);
  for (int j = 0; j < model.size(); ++j) {
    const ExpertStatistics& a = model.expert(j).evidence;
    const ExpertStatistics& b = saved.model.expert(j).evidence;
    CHECK(b.empty() == a.empty());
    if (a.empty()) continue;
    CHECK(b.centre == a.centre);
    CHECK(b.gram == a.gram);
    CHECK(b.weight == a.weight);
    CHECK(b.cross == a.cross);
    CHECK(b.target_energy == a.target_energy);
  }
  CHECK(model_to_json(saved.model, std::nullopt).dump() == document.dump());
}

TEST_CASE("a model written before schema_version existed loads and predicts what it predicted then") {
  // tests/golden/models: a run's model.json and predictions.csv as the version before issue 15 wrote them.
  std::ifstream model_file("tests/golden/models/v1-sine-standardized.json");
  REQUIRE(model_file.good());
  const json document = json::parse(model_file);
  REQUIRE_FALSE(document.contains("schema_version"));
  const SavedModel saved = model_from_json(document, kPInit);
  REQUIRE(saved.standardizer.has_value());

  std::ifstream predictions("tests/golden/models/v1-sine-standardized-predictions.csv");
  std::string line;
  std::getline(predictions, line);
  REQUIRE(line == "x,y,pred_y");
  std::vector<double> x, recorded;
  while (std::getline(predictions, line)) {
    const auto first = line.find(','), second = line.rfind(',');
    x.push_back(std::stod(line.substr(0, first)));
    recorded.push_back(std::stod(line.substr(second + 1)));
  }
  REQUIRE(x.size() == 200);
  const Matrix inputs = Eigen::Map<const Vector>(x.data(), static_cast<Eigen::Index>(x.size()));
  const Matrix predicted = predict_original(saved.model, &*saved.standardizer, inputs);
  for (std::size_t i = 0; i < x.size(); ++i) {
    CAPTURE(i);
    CHECK(predicted(static_cast<Eigen::Index>(i), 0) == doctest::Approx(recorded[i]).epsilon(1e-12));  // round-off only
  }
}
