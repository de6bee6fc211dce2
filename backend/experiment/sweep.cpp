/// Sweeps: spec parsing, expansion, running a cell, sweep.csv and ranking (see sweep.hpp).
#include "experiment/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string_view>

#include "core/learner.hpp"
#include "core/rng.hpp"
#include "experiment/csv_writer.hpp"
#include "experiment/json_reader.hpp"
#include "experiment/outputs.hpp"
#include "experiment/summary_fields.hpp"

namespace wsmoe {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// ---- JSON helpers ---------------------------------------------------------------

/// The same value as an unordered json (objects keep their keys, not their order).
json to_plain(const ordered_json& value) {
  switch (value.type()) {
    case ordered_json::value_t::object: {
      json object = json::object();
      for (const auto& item : value.items()) object[item.key()] = to_plain(item.value());
      return object;
    }
    case ordered_json::value_t::array: {
      json array = json::array();
      for (const auto& item : value) array.push_back(to_plain(item));
      return array;
    }
    case ordered_json::value_t::string: return value.get<std::string>();
    case ordered_json::value_t::boolean: return value.get<bool>();
    case ordered_json::value_t::number_integer: return value.get<std::int64_t>();
    case ordered_json::value_t::number_unsigned: return value.get<std::uint64_t>();
    case ordered_json::value_t::number_float: return value.get<double>();
    default: return nullptr;
  }
}

[[noreturn]] void raise_sweep_error(FieldErrorKind kind, const std::string& field, const std::string& message) {
  throw SweepError(field, message, kind);
}

/// "<field> must be <requirement> (got <value>)" about a value no reader holds (the maps of key paths).
[[noreturn]] void fail(const std::string& field, const std::string& requirement, const json& value) {
  raise_sweep_error(FieldErrorKind::invalid, field, must_be(field, requirement, value));
}

/// `key` is a prefix path of `other` ("online" of "online.window") or equal to it.
bool covers(const std::string& key, const std::string& other) {
  return other == key || (other.size() > key.size() && other.starts_with(key) && other[key.size()] == '.');
}

// ---- the spec -------------------------------------------------------------------

/// Checks that `key` (at `field`) names a key of the resolved base config.
void check_key(const SweepSpec& spec, const std::string& key, const std::string& field,
               const std::vector<std::string>& earlier) {
  const std::vector<std::string> parts = split_key_path(key);
  if (std::ranges::any_of(parts, [](const std::string& part) { return part.empty(); }))
    raise_sweep_error(FieldErrorKind::invalid, field, field + ": \"" + key + "\" is not a dotted config key path");
  for (const std::string& other : earlier)
    if (covers(other, key) || covers(key, other))
      raise_sweep_error(FieldErrorKind::conflict, field, field + " overlaps the key '" + other + "': vary each key once");
  if (find_key_path(config_to_json(spec.base_config), parts) != nullptr) return;
  // Let the config parser word it (with its "did you mean"), when it calls the key unknown.
  json probe = json::object();
  *walk_key_path(probe, parts).node = json::object();  // nothing is in the way in an empty document
  std::string message = "'" + key + "' is not a key of the config";
  try {
    parse_config(probe, spec.source);
  } catch (const ConfigError& e) {
    if (e.kind() == FieldErrorKind::unknown_key) message = e.what();
  }
  raise_sweep_error(FieldErrorKind::unknown_key, field, field + ": " + message);
}

void parse_grid(SweepSpec& spec, const ordered_json& grid) {
  if (!grid.is_object() || grid.empty()) fail("grid", "a non-empty object {\"key.path\": [values...]}", to_plain(grid));
  std::int64_t cells = 1;
  for (const auto& item : grid.items()) {
    const std::string field = join_path("grid", item.key());
    check_key(spec, item.key(), field, spec.keys);
    if (!item.value().is_array() || item.value().empty())
      fail(field, "a non-empty array of values", to_plain(item.value()));
    cells *= static_cast<std::int64_t>(item.value().size());
    if (cells > kMaxSweepCells)
      raise_sweep_error(FieldErrorKind::invalid, field, "grid has more than " + std::to_string(kMaxSweepCells) + " cells");
    std::vector<json> values;
    for (const auto& value : item.value()) values.push_back(to_plain(value));
    spec.keys.push_back(item.key());
    spec.grid.push_back(std::move(values));
  }
}

/// {"<kind>": bounds or choices}, exactly one kind of RangeKind's names.
SweepRange parse_range(const json& value, const std::string& field) {
  JsonReader reader(value, field, raise_sweep_error);
  for (const EnumName<RangeKind>& kind : enum_names(RangeKind{})) (void)reader.find(kind.name);
  reader.finish(UnknownKeyHint::all);
  if (value.size() != 1) reader.fail(field, "an object with exactly one of " + join_or(enum_name_list<RangeKind>()), value);
  const auto item = value.items().begin();
  const std::string kind_field = join_path(field, item.key());
  const json& bounds = item.value();
  const auto bad_bounds = [&](const std::string& rule) {
    raise_sweep_error(FieldErrorKind::invalid, kind_field,
                      kind_field + " must have " + rule + " (got " + shortened_json(bounds) + ")");
  };
  SweepRange range;
  range.kind = *enum_from_name<RangeKind>(item.key());  // finish() let no other key through
  if (range.kind == RangeKind::choice) {
    if (!bounds.is_array() || bounds.empty()) reader.fail(kind_field, "a non-empty array of values", bounds);
    range.choices.assign(bounds.begin(), bounds.end());
    return range;
  }
  if (!bounds.is_array() || bounds.size() != 2) reader.fail(kind_field, "[low, high]", bounds);
  if (range.kind == RangeKind::int_uniform) {
    constexpr std::int64_t int64_max = std::numeric_limits<std::int64_t>::max();
    const IntRange any_int64{std::numeric_limits<std::int64_t>::min(), std::nullopt};
    range.int_low = reader.integer(bounds[0], index_path(kind_field, 0), any_int64, int64_max);
    range.int_high = reader.integer(bounds[1], index_path(kind_field, 1), any_int64, int64_max);
    if (range.int_low > range.int_high) bad_bounds("low <= high");
    return range;
  }
  range.low = reader.number(bounds[0], index_path(kind_field, 0), Range{});
  range.high = reader.number(bounds[1], index_path(kind_field, 1), Range{});
  if (range.kind == RangeKind::log_uniform && !(range.low > 0.0)) bad_bounds("0 < low");
  if (!(range.low < range.high)) bad_bounds("low < high");
  return range;
}

void parse_random(SweepSpec& spec, const ordered_json& random) {
  const json plain = to_plain(random);
  JsonReader reader(plain, "random", raise_sweep_error);
  for (const char* key : {"samples", "ranges"}) (void)reader.find(key);
  reader.finish(UnknownKeyHint::all);
  const json& samples = reader.required("samples", "the number of points");
  (void)reader.required("ranges");
  spec.samples = static_cast<int>(
      reader.integer(samples, reader.path("samples"), between(1, kMaxSweepCells), std::numeric_limits<int>::max()));
  const ordered_json& ranges = random.at("ranges");  // in the spec's order
  if (!ranges.is_object() || ranges.empty())
    fail(reader.path("ranges"), "a non-empty object {\"key.path\": {\"uniform\": [low, high]}, ...}", to_plain(ranges));
  for (const auto& item : ranges.items()) {
    const std::string field = join_path(reader.path("ranges"), item.key());
    check_key(spec, item.key(), field, spec.keys);
    spec.ranges.push_back(parse_range(to_plain(item.value()), field));
    spec.keys.push_back(item.key());
  }
}

// ---- expansion ------------------------------------------------------------------

json draw(const SweepRange& range, Rng& rng) {
  switch (range.kind) {
    case RangeKind::uniform: return rng.uniform(range.low, range.high);
    case RangeKind::log_uniform: {
      const double log_value = rng.uniform(std::log(range.low), std::log(range.high));
      return std::clamp(std::exp(log_value), range.low, range.high);
    }
    case RangeKind::int_uniform: {
      const std::uint64_t span =
          static_cast<std::uint64_t>(range.int_high) - static_cast<std::uint64_t>(range.int_low) + 1;
      const std::uint64_t offset = span == 0 ? rng.next_u64() : rng.below(span);
      return static_cast<std::int64_t>(static_cast<std::uint64_t>(range.int_low) + offset);
    }
    case RangeKind::choice: break;
  }
  return range.choices[rng.below(range.choices.size())];
}

/// The field an invalid cell's config error points at: the varied value behind it, else the base key.
std::string cell_error_field(const SweepSpec& spec, const std::vector<std::size_t>& grid_index,
                             const std::string& config_field) {
  for (std::size_t k = 0; k < spec.keys.size(); ++k) {
    if (!covers(spec.keys[k], config_field) && !covers(config_field, spec.keys[k])) continue;
    if (spec.kind == SweepKind::grid) return "grid." + spec.keys[k] + "[" + std::to_string(grid_index[k]) + "]";
    return "random.ranges." + spec.keys[k] + "." + to_string(spec.ranges[k].kind);
  }
  return config_field.empty() ? "config" : "config." + config_field;
}

std::string describe_values(const SweepSpec& spec, const std::vector<json>& values) {
  std::string text;
  for (std::size_t k = 0; k < values.size(); ++k)
    text += (k ? ", " : "") + spec.keys[k] + "=" + shortened_json(values[k]);
  return text;
}

SweepCell make_cell(const SweepSpec& spec, int number, std::vector<json> values,
                    const std::vector<std::size_t>& grid_index) {
  SweepCell cell;
  cell.cell = number;
  cell.document = spec.base;
  for (std::size_t k = 0; k < values.size(); ++k) {
    const KeyPathWalk walk = walk_key_path(cell.document, split_key_path(spec.keys[k]));
    if (!walk.reached)
      throw SweepError(cell_error_field(spec, grid_index, spec.keys[k]),
                       "cell " + std::to_string(number) + ": cannot set '" + spec.keys[k] +
                           "' inside the base config's value; vary the enclosing key as a whole",
                       FieldErrorKind::conflict);
    *walk.node = values[k];
  }
  try {
    cell.config = parse_config(cell.document, spec.source);
  } catch (const ConfigError& e) {
    throw SweepError(cell_error_field(spec, grid_index, e.field()),
                     "cell " + std::to_string(number) + " (" + describe_values(spec, values) + "): " + e.what(), e.kind());
  }
  cell.values = std::move(values);
  return cell;
}

}  // namespace

RankMetric parse_rank_metric(const std::string& name, const std::string& field) {
  std::string names;
  for (const SummaryField& metric : summary_fields()) {
    if (metric.better == Better::none) continue;
    if (name == metric.name) return {name, metric.better == Better::higher};
    names += std::string(names.empty() ? "" : ", ") + std::string(metric.name);
  }
  throw SweepError(field, field + " must be one of " + names + " (got \"" + name + "\")");
}

double metric_value(const Summary& summary, const RankMetric& metric) {
  const SummaryField* field = find_summary_field(metric.name);
  if (field == nullptr || field->better == Better::none)
    throw std::invalid_argument("no sweep metric named '" + metric.name + "'");
  return summary_number(summary, *field);
}

SweepSpec parse_sweep_spec(const nlohmann::json& base, SweepKind kind, const nlohmann::ordered_json& spec_json,
                           ConfigSource source, const RankMetric& rank) {
  SweepSpec spec;
  spec.base = base.is_null() ? json::object() : base;
  spec.source = source;
  spec.kind = kind;
  spec.rank = rank;
  if (!spec.base.is_object()) throw SweepError("config", "config must be an object (the base config)");
  try {
    spec.base_config = parse_config(spec.base, source);
  } catch (const ConfigError& e) {
    throw SweepError(e.field().empty() ? "config" : "config." + e.field(), e.what(), e.kind());
  }
  if (kind == SweepKind::grid) parse_grid(spec, spec_json);
  else parse_random(spec, spec_json);
  return spec;
}

SweepSpec parse_sweep_request(const nlohmann::ordered_json& body, ConfigSource source) {
  const json plain = to_plain(body);
  JsonReader request(plain, "", raise_sweep_error, "the sweep");
  for (const char* key : {"config", "grid", "random", "rank"}) (void)request.find(key);
  request.finish(UnknownKeyHint::all);
  request.exclusive({"grid", "random"});
  const bool grid = request.has("grid");
  if (!grid && !request.has("random")) request.raise(FieldErrorKind::missing, "", "a sweep needs \"grid\" or \"random\"");
  RankMetric rank;
  if (const json* name = request.find("rank")) {
    if (!name->is_string()) request.fail("rank", "a metric name", *name);
    rank = parse_rank_metric(name->get<std::string>());
  }
  const json base = plain.contains("config") ? plain.at("config") : json::object();
  const SweepKind kind = grid ? SweepKind::grid : SweepKind::random;
  return parse_sweep_spec(base, kind, body.at(to_string(kind)), source, rank);
}

std::vector<SweepCell> expand_sweep(const SweepSpec& spec) {
  std::vector<SweepCell> cells;
  if (spec.kind == SweepKind::grid) {
    std::size_t count = 1;
    for (const auto& values : spec.grid) count *= values.size();
    for (std::size_t c = 0; c < count; ++c) {
      std::vector<std::size_t> index(spec.keys.size());
      std::size_t rest = c;
      for (std::size_t k = spec.keys.size(); k-- > 0;) {  // the last key varies fastest
        index[k] = rest % spec.grid[k].size();
        rest /= spec.grid[k].size();
      }
      std::vector<json> values;
      for (std::size_t k = 0; k < spec.keys.size(); ++k) values.push_back(spec.grid[k][index[k]]);
      cells.push_back(make_cell(spec, static_cast<int>(c) + 1, std::move(values), index));
    }
    return cells;
  }
  Rng rng(spec.base_config.seed ^ kSweepSeedStream);
  for (int s = 0; s < spec.samples; ++s) {
    std::vector<json> values;
    for (const SweepRange& range : spec.ranges) values.push_back(draw(range, rng));
    cells.push_back(make_cell(spec, s + 1, std::move(values), {}));
  }
  return cells;
}

CellOutcome run_sweep_cell(const SweepCell& cell, const RunOptions& options) {
  CellOutcome outcome;
  outcome.row.cell = cell.cell;
  try {
    RunResult run = run_experiment(cell.config, options);
    outcome.row.summary = run.summary;
    outcome.run = std::move(run);
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& e) {
    outcome.row.status = CellStatus::failed;
    outcome.row.message = e.what();
  }
  return outcome;
}

std::string sweep_value_text(const nlohmann::json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return format_number(value.get<double>());
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string cell_directory(int cell) {
  std::string digits = std::to_string(cell);
  if (digits.size() < 4) digits.insert(0, 4 - digits.size(), '0');
  return "cell-" + digits;
}

std::string sweep_csv(const SweepSpec& spec, const std::vector<SweepCell>& cells, std::vector<SweepRow> rows) {
  std::vector<std::string> header{"cell"};
  for (const std::string& key : spec.keys) header.push_back("param." + key);
  header.insert(header.end(), summary_columns().begin(), summary_columns().end());
  header.emplace_back("status");
  header.emplace_back("message");
  std::sort(rows.begin(), rows.end(), [](const SweepRow& a, const SweepRow& b) { return a.cell < b.cell; });
  CsvWriter csv(header);
  for (const SweepRow& row : rows) {
    const SweepCell& cell = cells.at(static_cast<std::size_t>(row.cell - 1));
    std::vector<std::string> fields{std::to_string(row.cell)};
    for (const json& value : cell.values) fields.push_back(sweep_value_text(value));
    if (row.summary) {
      const std::vector<std::string> summary = summary_cells(*row.summary);
      fields.insert(fields.end(), summary.begin(), summary.end());
    } else {
      fields.resize(fields.size() + summary_columns().size());
    }
    fields.emplace_back(to_string(row.status));
    fields.push_back(row.message);
    csv.cells(fields).end_row();
  }
  return csv.text();
}

std::vector<SweepRow> rank_rows(const std::vector<SweepRow>& rows, const RankMetric& metric) {
  std::vector<SweepRow> ranked;
  for (const SweepRow& row : rows)
    if (row.status == CellStatus::finished && row.summary) ranked.push_back(row);
  auto key = [&metric](const SweepRow& row) { return metric_value(*row.summary, metric); };
  std::sort(ranked.begin(), ranked.end(), [&](const SweepRow& a, const SweepRow& b) {
    const double x = key(a), y = key(b);
    if (std::isnan(x) || std::isnan(y)) return std::isnan(x) == std::isnan(y) ? a.cell < b.cell : std::isnan(y);
    if (x != y) return metric.descending ? x > y : x < y;
    return a.cell < b.cell;
  });
  return ranked;
}

nlohmann::json sweep_row_to_json(const SweepRow& row) {
  return {{"cell", row.cell},
          {"status", to_string(row.status)},
          {"message", row.message},
          {"summary", row.summary ? summary_to_json(*row.summary) : json(nullptr)}};
}

SweepRow sweep_row_from_json(const nlohmann::json& document) {
  SweepRow row;
  row.cell = document.at("cell").get<int>();
  const std::string status = document.at("status").get<std::string>();
  const std::optional<CellStatus> parsed = enum_from_name<CellStatus>(status);
  if (!parsed) throw std::invalid_argument("a stored sweep row has an unknown status '" + status + "'");
  row.status = *parsed;
  row.message = document.at("message").get<std::string>();
  if (const json& summary = document.at("summary"); !summary.is_null()) row.summary = summary_from_json(summary);
  return row;
}

}  // namespace wsmoe
