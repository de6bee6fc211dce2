// JsonReader and its helpers (experiment/json_reader.hpp): typed reads and their messages, ranges,
// required keys, unknown keys with did-you-mean or the list of known keys, exclusive keys, the error kinds
// and the parser's own FieldError subclass thrown through Raise; dotted key paths in documents.
#include <doctest/doctest.h>

#include <cstdint>
#include <string>

#include "experiment/json_reader.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

/// A parser's own error type, as ConfigError, SweepError and ModelFormatError are.
class TestError : public FieldError {
 public:
  using FieldError::FieldError;
};

[[noreturn]] void raise_test_error(FieldErrorKind kind, const std::string& field, const std::string& message) {
  throw TestError(field, message, kind);
}

enum class Colour { red, green, blue };
inline constexpr EnumName<Colour> kColourNames[] = {
    {Colour::red, "red"}, {Colour::green, "green"}, {Colour::blue, "blue"}};
constexpr std::span<const EnumName<Colour>> enum_names(Colour) { return kColourNames; }

/// What `read(JsonReader&)` over `document` (at path "section") raises: its field, message and kind.
struct Raised {
  std::string field;
  std::string message;
  FieldErrorKind kind = FieldErrorKind::invalid;
};

template <class Read>
Raised raised(const json& document, Read read) {
  try {
    JsonReader reader(document, "section", raise_test_error);
    read(reader);
    reader.finish();
  } catch (const TestError& e) {  // the subclass, not only a FieldError
    return {e.field(), e.what(), e.kind()};
  }
  FAIL("nothing raised for " << document.dump());
  return {};
}

}  // namespace

TEST_CASE("typed reads take the value, leave the default when absent and name the field when wrong") {
  const json document = {{"flag", true}, {"rate", 0.5}, {"count", 7}, {"name", "sine"}, {"colour", "green"}};
  JsonReader reader(document, "section", raise_test_error);
  bool flag = false;
  double rate = 0.0, absent = 2.5;
  int count = 0;
  std::string name;
  Colour colour = Colour::red;
  reader.read_bool("flag", flag);
  reader.read_number("rate", rate, positive());
  reader.read_number("absent", absent, positive());
  reader.read_integer("count", count, between(1, 10));
  reader.read_string("name", name);
  reader.read_enum("colour", colour);
  reader.finish();
  CHECK(flag);
  CHECK(rate == 0.5);
  CHECK(absent == 2.5);
  CHECK(count == 7);
  CHECK(name == "sine");
  CHECK(colour == Colour::green);
  CHECK(reader.path("rate") == "section.rate");

  const auto read_bool = [](JsonReader& r) {
    bool out = false;
    r.read_bool("flag", out);
  };
  CHECK(raised({{"flag", 1}}, read_bool).message == "section.flag must be true or false (got 1)");
  const auto read_number = [](JsonReader& r) {
    double out = 0.0;
    r.read_number("rate", out, left_open_interval(0.0, 1.0));
  };
  const Raised text = raised({{"rate", "0.5"}}, read_number);
  CHECK(text.field == "section.rate");
  CHECK(text.message == "section.rate must be a number (got \"0.5\")");
  CHECK(text.kind == FieldErrorKind::invalid);
  CHECK(raised({{"rate", json::array({1})}}, read_number).message == "section.rate must be a number (got an array)");
  CHECK(raised({{"rate", 0.0}}, read_number).message == "section.rate must be in (0, 1] (got 0.0)");
  CHECK(raised({{"rate", std::nan("")}}, read_number).message == "section.rate must be a finite number (got nan)");
  const auto read_string = [](JsonReader& r) {
    std::string out;
    r.read_string("name", out);
  };
  CHECK(raised({{"name", ""}}, read_string).message == "section.name must be a non-empty string (got \"\")");
  CHECK(raised({{"name", {{"a", 1}}}}, read_string).message == "section.name must be a non-empty string (got an object)");
  const auto read_enum = [](JsonReader& r) {
    Colour out = Colour::red;
    r.read_enum("colour", out);
  };
  CHECK(raised({{"colour", "gren"}}, read_enum).message ==
        R"(section.colour must be "red", "green" or "blue" (got "gren"); did you mean 'green'?)");
  CHECK(raised({{"colour", 3}}, read_enum).message == R"(section.colour must be "red", "green" or "blue" (got 3))");
}

TEST_CASE("integers: JSON integers only, within the range or the type's limit") {
  const auto read_count = [](JsonReader& r) {
    int out = 0;
    r.read_integer("count", out, between(1, 10));
  };
  CHECK(raised({{"count", 2.0}}, read_count).message == "section.count must be an integer (got 2.0)");
  CHECK(raised({{"count", 0}}, read_count).message == "section.count must be between 1 and 10 (got 0)");
  CHECK(raised({{"count", 11}}, read_count).message == "section.count must be between 1 and 10 (got 11)");
  const auto read_small = [](JsonReader& r) {
    std::int16_t out = 0;
    r.read_integer("small", out, from(0));
  };
  CHECK(raised({{"small", -1}}, read_small).message == "section.small must be at least 0 (got -1)");
  CHECK(raised({{"small", 40000}}, read_small).message == "section.small must be at most 32767 (got 40000)");
  const auto read_wide = [](JsonReader& r) {
    std::int64_t out = 0;
    r.read_integer("wide", out, from(0));
  };
  CHECK(raised({{"wide", std::uint64_t{1} << 63}}, read_wide).message ==
        "section.wide must be at most 9223372036854775807 (got 9223372036854775808)");
}

TEST_CASE("ranges describe themselves as messages say them") {
  CHECK(at_least(1.0).text() == "at least 1");
  CHECK(positive().text() == "greater than 0");
  CHECK(open_interval(0.0, 1.0).text() == "in (0, 1)");
  CHECK(left_open_interval(0.0, 1.0).text() == "in (0, 1]");
  CHECK(Range{}.contains(-1e300));
  CHECK_FALSE(positive().contains(0.0));
  CHECK(left_open_interval(0.0, 1.0).contains(1.0));
  CHECK_FALSE(open_interval(0.0, 1.0).contains(1.0));
  CHECK(from(0).text() == "at least 0");
  CHECK(between(1, 5).text() == "between 1 and 5");
}

TEST_CASE("required keys raise kind missing; a document that is not an object is named as its parser calls it") {
  const Raised missing = raised(json::object(), [](JsonReader& r) { (void)r.required("run", "the id of a run"); });
  CHECK(missing.field == "section.run");
  CHECK(missing.message == "section.run is required (the id of a run)");
  CHECK(missing.kind == FieldErrorKind::missing);
  CHECK(raised(json::object(), [](JsonReader& r) { (void)r.required("day"); }).message == "section.day is required");

  try {
    const json array = json::array();
    JsonReader reader(array, "", raise_test_error, "the model");
    FAIL("an array was read as an object");
  } catch (const TestError& e) {
    CHECK(e.field().empty());
    CHECK(std::string(e.what()) == "the model must be an object (got an array)");
  }
  const json three = 3;
  const json null = nullptr;
  CHECK_THROWS_WITH_AS(JsonReader(three, "", raise_test_error), "the config must be an object (got 3)", TestError);
  CHECK_THROWS_WITH_AS(JsonReader(null, "gates[2]", raise_test_error),
                       "gates[2] must be an object (got null)", TestError);
}

TEST_CASE("unknown keys: kind unknown_key, with the nearest known key or the list of them") {
  const auto read_window = [](JsonReader& r) {
    double out = 0.0;
    r.read_number("window", out, positive());
    r.read_number("threshold", out, positive());
  };
  const Raised near = raised({{"windw", 3}}, read_window);
  CHECK(near.field == "section.windw");
  CHECK(near.message == "unknown key 'section.windw'; did you mean 'section.window'?");
  CHECK(near.kind == FieldErrorKind::unknown_key);
  CHECK(raised({{"Window", 3}}, read_window).message == "unknown key 'section.Window'; did you mean 'section.window'?");
  CHECK(raised({{"colour", 3}}, read_window).message == "unknown key 'section.colour'");

  try {
    const json random = {{"sample", 1}};
    JsonReader reader(random, "random", raise_test_error);
    (void)reader.find("samples");
    (void)reader.find("ranges");
    reader.finish(UnknownKeyHint::all);
    FAIL("an unknown key was accepted");
  } catch (const TestError& e) {
    CHECK(e.kind() == FieldErrorKind::unknown_key);
    CHECK(e.field() == "random.sample");
    CHECK(std::string(e.what()) == "unknown key 'random.sample'; random takes samples or ranges");
  }
  try {
    const json sweep = {{"grids", 1}};
    JsonReader reader(sweep, "", raise_test_error, "the sweep");
    for (const char* key : {"config", "grid", "random", "rank"}) (void)reader.find(key);
    reader.finish(UnknownKeyHint::all);
    FAIL("an unknown key was accepted");
  } catch (const TestError& e) {
    CHECK(std::string(e.what()) == "unknown key 'grids'; the sweep takes config, grid, random or rank");
  }
}

TEST_CASE("sections read nested objects under their path; exclusive keys raise kind conflict") {
  const json document = {{"online", {{"window", 5}, {"windw", 1}}}};
  try {
    JsonReader reader(document, "", raise_test_error);
    reader.section("online", [](JsonReader& online) {
      int window = 0;
      online.read_integer("window", window, from(1));
      CHECK(window == 5);
    });
    FAIL("the unknown key in the section was accepted");
  } catch (const TestError& e) {
    CHECK(e.field() == "online.windw");
    CHECK(std::string(e.what()) == "unknown key 'online.windw'; did you mean 'online.window'?");
  }
  const Raised conflict = raised({{"name", "a"}, {"path", "b"}}, [](JsonReader& r) {
    r.exclusive({"name", "path"});
  });
  CHECK(conflict.field == "section.path");
  CHECK(conflict.message == "section.name and section.path are mutually exclusive");
  CHECK(conflict.kind == FieldErrorKind::conflict);
}

TEST_CASE("message helpers: quoting values, listing names, did you mean, paths") {
  CHECK(quote_value(json("a")) == "\"a\"");
  CHECK(quote_value(json::object()) == "an object");
  CHECK(quote_value(json(std::string(100, 'x'))).size() == 60);
  CHECK(shortened_json(json::array({1, 2})) == "[1,2]");
  CHECK(must_be("days", "at least 1", json(0)) == "days must be at least 1 (got 0)");
  CHECK(join_or({"a"}) == "a");
  CHECK(join_or({"a", "b", "c"}) == "a, b or c");
  CHECK(list_names({"auto", "per_input"}, "a positive number") == R"("auto", "per_input" or a positive number)");
  CHECK(did_you_mean("seeed", {"seed", "days"}) == "; did you mean 'seed'?");
  CHECK(did_you_mean("window", {"windowing"}, "online").empty());
  CHECK(did_you_mean("windw", {"window"}, "online") == "; did you mean 'online.window'?");
  CHECK(join_path("", "days") == "days");
  CHECK(join_path("online", "window") == "online.window");
  CHECK(index_path("gates", 3) == "gates[3]");
  CHECK(index_path(index_path("experts[0].beta", 1), 0) == "experts[0].beta[1][0]");
}

TEST_CASE("dotted key paths: split, found, and walked into with missing objects created") {
  CHECK(split_key_path("online.window") == std::vector<std::string>{"online", "window"});
  CHECK(split_key_path("days") == std::vector<std::string>{"days"});
  CHECK(split_key_path("a..b") == std::vector<std::string>{"a", "", "b"});
  CHECK(split_key_path("") == std::vector<std::string>{""});

  const json document = {{"online", {{"window", 5}}}, {"days", 2}};
  REQUIRE(find_key_path(document, {"online", "window"}) != nullptr);
  CHECK(*find_key_path(document, {"online", "window"}) == 5);
  CHECK(find_key_path(document, {"online", "absent"}) == nullptr);
  CHECK(find_key_path(document, {"days", "x"}) == nullptr);

  json target = {{"days", 2}, {"sleep", nullptr}};
  KeyPathWalk walk = walk_key_path(target, {"online", "window"});
  REQUIRE(walk.reached);
  *walk.node = 7;
  walk = walk_key_path(target, {"sleep", "max_cycles"});
  REQUIRE(walk.reached);
  *walk.node = 3;
  CHECK(target == json{{"days", 2}, {"online", {{"window", 7}}}, {"sleep", {{"max_cycles", 3}}}});
  walk = walk_key_path(target, {"days", "x", "y"});
  CHECK_FALSE(walk.reached);
  CHECK(walk.walked == "days");
  CHECK(*walk.node == 2);
  json scalar = 4;
  walk = walk_key_path(scalar, {"a"});
  CHECK_FALSE(walk.reached);
  CHECK(walk.walked.empty());
}
