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

/// A value as messages quote it (compact JSON, shortened).
std::string quote(const json& value) {
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  constexpr std::size_t max_length = 60;
  if (text.size() > max_length) text = text.substr(0, max_length - 3) + "...";
  return text;
}

std::string kind_name(ordered_json::value_t type) {
  switch (type) {
    case ordered_json::value_t::object: return "an object";
    case ordered_json::value_t::array: return "an array";
    case ordered_json::value_t::string: return "a string";
    case ordered_json::value_t::boolean: return "a boolean";
    case ordered_json::value_t::null: return "null";
    default: return "a number";
  }
}

[[noreturn]] void fail(const std::string& field, const std::string& requirement, const ordered_json& value) {
  throw SweepError(field, field + " must be " + requirement + " (got " + kind_name(value.type()) +
                              (value.is_primitive() ? " " + quote(to_plain(value)) : "") + ")");
}

std::vector<std::string> split_path(const std::string& key) {
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (dot == std::string::npos) return parts;
    begin = dot + 1;
  }
}

const json* find_path(const json& document, const std::vector<std::string>& parts) {
  const json* node = &document;
  for (const std::string& part : parts) {
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
  }
  return node;
}

/// Sets `parts` in `document` to `value`, creating missing objects; false when a non-object is in the way.
bool set_path(json& document, const std::vector<std::string>& parts, json value) {
  json* node = &document;
  for (const std::string& part : parts) {
    if (node->is_null()) *node = json::object();
    if (!node->is_object()) return false;
    node = &(*node)[part];
  }
  *node = std::move(value);
  return true;
}

/// `key` is a prefix path of `other` ("online" of "online.window") or equal to it.
bool covers(const std::string& key, const std::string& other) {
  return other == key || (other.size() > key.size() && other.starts_with(key) && other[key.size()] == '.');
}

// ---- the spec -------------------------------------------------------------------

/// Checks that `key` (at `field`) names a key of the resolved base config.
void check_key(const SweepSpec& spec, const std::string& key, const std::string& field,
               const std::vector<std::string>& earlier) {
  const std::vector<std::string> parts = split_path(key);
  if (key.empty() || std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    throw SweepError(field, field + ": \"" + key + "\" is not a dotted config key path");
  for (const std::string& other : earlier)
    if (covers(other, key) || covers(key, other))
      throw SweepError(field, field + " overlaps the key '" + other + "': vary each key once");
  if (find_path(config_to_json(spec.base_config), parts) != nullptr) return;
  // Let the config parser word it (with its "did you mean"), when it calls the key unknown.
  json probe = json::object();
  std::string message = "'" + key + "' is not a key of the config";
  if (set_path(probe, parts, json::object())) {
    try {
      parse_config(probe, spec.source);
    } catch (const ConfigError& e) {
      if (std::string_view(e.what()).starts_with("unknown key")) message = e.what();
    }
  }
  throw SweepError(field, field + ": " + message);
}

/// The object members of `value` (at `field`), rejecting names not in `allowed`.
void check_members(const ordered_json& value, const std::string& field, const std::vector<std::string>& allowed) {
  if (!value.is_object()) fail(field, "an object", value);
  for (const auto& item : value.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) != allowed.end()) continue;
    std::string list;
    for (std::size_t i = 0; i < allowed.size(); ++i)
      list += (i == 0 ? "" : i + 1 == allowed.size() ? " or " : ", ") + allowed[i];
    const std::string path = field.empty() ? item.key() : field + "." + item.key();
    throw SweepError(path, "unknown key '" + path + "'" + (field.empty() ? "; a sweep takes " : "; " + field + " takes ") +
                               list);
  }
}

double finite_number(const ordered_json& value, const std::string& field) {
  if (!value.is_number() || !std::isfinite(value.get<double>())) fail(field, "a finite number", value);
  return value.get<double>();
}

std::int64_t integer(const ordered_json& value, const std::string& field) {
  if (!value.is_number_integer() ||
      (value.is_number_unsigned() &&
       value.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())))
    fail(field, "an integer", value);
  return value.get<std::int64_t>();
}

void parse_grid(SweepSpec& spec, const ordered_json& grid) {
  if (!grid.is_object() || grid.empty()) fail("grid", "a non-empty object {\"key.path\": [values...]}", grid);
  std::int64_t cells = 1;
  for (const auto& item : grid.items()) {
    const std::string field = "grid." + item.key();
    check_key(spec, item.key(), field, spec.keys);
    if (!item.value().is_array() || item.value().empty()) fail(field, "a non-empty array of values", item.value());
    cells *= static_cast<std::int64_t>(item.value().size());
    if (cells > kMaxSweepCells)
      throw SweepError(field, "grid has more than " + std::to_string(kMaxSweepCells) + " cells");
    std::vector<json> values;
    for (const auto& value : item.value()) values.push_back(to_plain(value));
    spec.keys.push_back(item.key());
    spec.grid.push_back(std::move(values));
  }
}

SweepRange parse_range(const ordered_json& value, const std::string& field) {
  static const std::vector<std::string> kinds{"uniform", "log_uniform", "int_uniform", "choice"};
  check_members(value, field, kinds);
  if (value.size() != 1) fail(field, "an object with exactly one of uniform, log_uniform, int_uniform or choice", value);
  const auto item = value.items().begin();
  const std::string kind_field = field + "." + item.key();
  const ordered_json& bounds = item.value();
  SweepRange range;
  range.kind = static_cast<RangeKind>(std::find(kinds.begin(), kinds.end(), item.key()) - kinds.begin());
  if (range.kind == RangeKind::choice) {
    if (!bounds.is_array() || bounds.empty()) fail(kind_field, "a non-empty array of values", bounds);
    for (const auto& choice : bounds) range.choices.push_back(to_plain(choice));
    return range;
  }
  if (!bounds.is_array() || bounds.size() != 2) fail(kind_field, "[low, high]", bounds);
  if (range.kind == RangeKind::int_uniform) {
    range.int_low = integer(bounds[0], kind_field + "[0]");
    range.int_high = integer(bounds[1], kind_field + "[1]");
    if (range.int_low > range.int_high)
      throw SweepError(kind_field, kind_field + " must have low <= high (got " + quote(to_plain(bounds)) + ")");
    return range;
  }
  range.low = finite_number(bounds[0], kind_field + "[0]");
  range.high = finite_number(bounds[1], kind_field + "[1]");
  if (range.kind == RangeKind::log_uniform && !(range.low > 0.0))
    throw SweepError(kind_field, kind_field + " must have 0 < low (got " + quote(to_plain(bounds)) + ")");
  if (!(range.low < range.high))
    throw SweepError(kind_field, kind_field + " must have low < high (got " + quote(to_plain(bounds)) + ")");
  return range;
}

void parse_random(SweepSpec& spec, const ordered_json& random) {
  check_members(random, "random", {"samples", "ranges"});
  if (!random.contains("samples")) throw SweepError("random.samples", "random.samples is required (the number of points)");
  if (!random.contains("ranges")) throw SweepError("random.ranges", "random.ranges is required");
  const ordered_json& samples = random.at("samples");
  const std::int64_t count = integer(samples, "random.samples");
  if (count < 1 || count > kMaxSweepCells)
    fail("random.samples", "between 1 and " + std::to_string(kMaxSweepCells), samples);
  spec.samples = static_cast<int>(count);
  const ordered_json& ranges = random.at("ranges");
  if (!ranges.is_object() || ranges.empty())
    fail("random.ranges", "a non-empty object {\"key.path\": {\"uniform\": [low, high]}, ...}", ranges);
  for (const auto& item : ranges.items()) {
    const std::string field = "random.ranges." + item.key();
    check_key(spec, item.key(), field, spec.keys);
    spec.ranges.push_back(parse_range(item.value(), field));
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
  for (std::size_t k = 0; k < values.size(); ++k) text += (k ? ", " : "") + spec.keys[k] + "=" + quote(values[k]);
  return text;
}

SweepCell make_cell(const SweepSpec& spec, int number, std::vector<json> values,
                    const std::vector<std::size_t>& grid_index) {
  SweepCell cell;
  cell.cell = number;
  cell.document = spec.base;
  for (std::size_t k = 0; k < values.size(); ++k)
    if (!set_path(cell.document, split_path(spec.keys[k]), values[k]))
      throw SweepError(cell_error_field(spec, grid_index, spec.keys[k]),
                       "cell " + std::to_string(number) + ": cannot set '" + spec.keys[k] +
                           "' inside the base config's value; vary the enclosing key as a whole");
  try {
    cell.config = parse_config(cell.document, spec.source);
  } catch (const ConfigError& e) {
    throw SweepError(cell_error_field(spec, grid_index, e.field()),
                     "cell " + std::to_string(number) + " (" + describe_values(spec, values) + "): " + e.what());
  }
  cell.values = std::move(values);
  return cell;
}

}  // namespace

const char* to_string(RangeKind kind) {
  switch (kind) {
    case RangeKind::uniform: return "uniform";
    case RangeKind::log_uniform: return "log_uniform";
    case RangeKind::int_uniform: return "int_uniform";
    case RangeKind::choice: return "choice";
  }
  return "uniform";
}

const char* to_string(CellStatus status) { return status == CellStatus::finished ? "finished" : "failed"; }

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
    throw SweepError(e.field().empty() ? "config" : "config." + e.field(), e.what());
  }
  if (kind == SweepKind::grid) parse_grid(spec, spec_json);
  else parse_random(spec, spec_json);
  return spec;
}

SweepSpec parse_sweep_request(const nlohmann::ordered_json& body, ConfigSource source) {
  check_members(body, "", {"config", "grid", "random", "rank"});
  const bool grid = body.contains("grid"), random = body.contains("random");
  if (grid && random) throw SweepError("random", "grid and random are mutually exclusive");
  if (!grid && !random) throw SweepError("", "a sweep needs \"grid\" or \"random\"");
  RankMetric rank;
  if (body.contains("rank")) {
    if (!body.at("rank").is_string()) fail("rank", "a metric name", body.at("rank"));
    rank = parse_rank_metric(body.at("rank").get<std::string>());
  }
  const json base = body.contains("config") ? to_plain(body.at("config")) : json::object();
  return parse_sweep_spec(base, grid ? SweepKind::grid : SweepKind::random, body.at(grid ? "grid" : "random"), source,
                          rank);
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
  row.status = document.at("status").get<std::string>() == "finished" ? CellStatus::finished : CellStatus::failed;
  row.message = document.at("message").get<std::string>();
  if (const json& summary = document.at("summary"); !summary.is_null()) row.summary = summary_from_json(summary);
  return row;
}

}  // namespace wsmoe
