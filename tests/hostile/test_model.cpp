// Hostile model files (cases/model.json) at the loader: each rejected one is a ModelFormatError naming
// its JSON path; each accepted one loads and predicts finite values.
#include <doctest/doctest.h>

#include "experiment/model_json.hpp"
#include "hostile_cases.hpp"

using namespace wsmoe;
using namespace wsmoe::hostile;

TEST_CASE("every hostile model is refused with its JSON path named, or loads and predicts finitely") {
  const json table = read_table("model.json");
  const std::vector<json> cases = cases_of(table.at("cases"));
  CHECK(cases.size() >= 70);
  for (const json& c : cases) {
    INFO(describe(c));
    // Through text, as a file or the store holds it.
    const json document = json::parse(model_document(table, c).dump());
    if (accepted(c)) {
      const SavedModel saved = model_from_json(document, 200.0);
      const Matrix x = Matrix::Constant(4, saved.model.input_dim(), 0.5);
      CHECK(saved.model.predict_rows(x).allFinite());
      continue;
    }
    try {
      (void)model_from_json(document, 200.0);
      FAIL("accepted");
    } catch (const ModelFormatError& e) {
      CHECK(e.field() == c.at("field").get<std::string>());
      CHECK_MESSAGE(contains(e.what(), c.at("message").get<std::string>()), e.what());
      CHECK(std::string(e.what()).starts_with(e.field()));
    }
  }
}
