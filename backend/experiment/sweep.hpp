#pragma once
/// Hyperparameter sweeps: a base config plus a grid or a random search over
/// config key paths, expanded into cells (one configuration each) that run
/// through run_experiment like any `wsmoe run`, and sweep.csv with one row
/// per cell. No HTTP, no MPI and no files here: the CLI (`wsmoe sweep`,
/// serially or under mpirun) and the server build on this module.
///
/// Spec (the REST body; the CLI reads `config`, `grid` and `random` from
/// three files and sets `rank` from --rank):
///   { "config": { base config, docs/config.md; default {} },
///     "grid":   { "<key.path>": [v1, v2, ...], ... }            — exactly one of grid and random
///     "random": { "samples": S,
///                 "ranges": { "<key.path>": {"log_uniform": [a, b]} | {"uniform": [a, b]}
///                                         | {"int_uniform": [a, b]} | {"choice": [v1, v2, ...]}, ... } },
///     "rank":   "rmse_avg" }                                   — optional, see RankMetric
///
/// Rules and the choices made:
/// - Key paths are dotted config keys ("online.splitting_threshold", "days", "dataset") that the
///   resolved base config has. A varied value replaces that key of the base document as a whole.
///   No key may contain another ("online" and "online.window").
/// - The base config must be valid on its own (its errors are "config.<key>").
/// - Grid: cells are the cartesian product in the order of the spec's keys, the last key varying
///   fastest (key order is kept: pass the spec as nlohmann::ordered_json). At most kMaxSweepCells.
/// - Random: S points (1 ≤ S ≤ kMaxSweepCells). One Rng (core/rng.hpp, portable) seeded with
///   base seed XOR kSweepSeedStream draws, point after point, one value per range in spec order:
///     uniform [a, b]      a + (b − a)·u, u ∈ [0, 1)                       (a < b, finite)
///     log_uniform [a, b]  exp(ln a + (ln b − ln a)·u), clamped to [a, b] (0 < a < b): drawn in log space
///     int_uniform [a, b]  an integer in {a, …, b}, each equally likely    (integers, a ≤ b)
///     choice [v…]         one of the values, each equally likely          (non-empty)
///   so the same spec gives the same points on every machine.
/// - Every cell's config is parsed with parse_config up front: an invalid cell is a SweepError
///   before anything runs, naming the value that made it ("grid.days[1]",
///   "random.ranges.days.uniform") or, when the combination is at fault, "config.<key>".
///   What only the data can tell (days beyond the training set, a missing CSV) fails when the cell
///   runs: that cell becomes a `failed` row and the other cells still run.
/// - Errors are SweepError with `field` a JSON path into the REST body: "config.online.window",
///   "grid.days[1]", "random.samples", "random.ranges.online.splitting_threshold.log_uniform",
///   "rank"; "" for the body itself.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/named_enum.hpp"
#include "experiment/config.hpp"
#include "experiment/config_json.hpp"
#include "experiment/field_error.hpp"
#include "experiment/runner.hpp"

namespace wsmoe {

/// A bad sweep spec; `field` is a JSON path into the REST body (see above).
class SweepError : public FieldError {
 public:
  using FieldError::FieldError;
};

inline constexpr int kMaxSweepCells = 10000;
/// XOR-ed into the base seed for the random search's generator (ASCII "sweep").
inline constexpr std::uint64_t kSweepSeedStream = 0x7377656570ULL;

enum class SweepKind { grid, random };
inline constexpr EnumName<SweepKind> kSweepKindNames[] = {{SweepKind::grid, "grid"}, {SweepKind::random, "random"}};
constexpr std::span<const EnumName<SweepKind>> enum_names(SweepKind) { return kSweepKindNames; }

enum class RangeKind { uniform, log_uniform, int_uniform, choice };
inline constexpr EnumName<RangeKind> kRangeKindNames[] = {{RangeKind::uniform, "uniform"},
                                                          {RangeKind::log_uniform, "log_uniform"},
                                                          {RangeKind::int_uniform, "int_uniform"},
                                                          {RangeKind::choice, "choice"}};
constexpr std::span<const EnumName<RangeKind>> enum_names(RangeKind) { return kRangeKindNames; }

enum class CellStatus { finished, failed };
inline constexpr EnumName<CellStatus> kCellStatusNames[] = {{CellStatus::finished, "finished"},
                                                            {CellStatus::failed, "failed"}};
constexpr std::span<const EnumName<CellStatus>> enum_names(CellStatus) { return kCellStatusNames; }

/// A random-search range (see the header comment for the draws).
struct SweepRange {
  RangeKind kind = RangeKind::uniform;
  double low = 0.0, high = 0.0;              ///< uniform, log_uniform
  std::int64_t int_low = 0, int_high = 0;    ///< int_uniform
  std::vector<nlohmann::json> choices;       ///< choice
};

/// The metric cells are ranked by: a summary field that has a `better` (summary_fields.hpp), descending
/// where higher is better (ll_best, ll_avg), ascending for the others. Default rmse_avg.
struct RankMetric {
  std::string name = "rmse_avg";
  bool descending = false;
};

/// Parses a metric name; throws SweepError(field, …) listing the metrics for another name.
RankMetric parse_rank_metric(const std::string& name, const std::string& field = "rank");
/// The metric's value in a summary.
double metric_value(const Summary& summary, const RankMetric& metric);

/// A parsed, validated spec.
struct SweepSpec {
  nlohmann::json base;                 ///< the base config document, as given
  RunConfig base_config;               ///< base parsed (validated)
  ConfigSource source = ConfigSource::rest;
  SweepKind kind = SweepKind::grid;
  std::vector<std::string> keys;       ///< varied key paths, in spec order
  std::vector<std::vector<nlohmann::json>> grid;  ///< grid: the values of keys[i]
  int samples = 0;                     ///< random: number of points
  std::vector<SweepRange> ranges;      ///< random: the range of keys[i]
  RankMetric rank;
};

/// One configuration of a sweep.
struct SweepCell {
  int cell = 1;                        ///< 1-based, in expansion order; its folder is cell_directory(cell)
  std::vector<nlohmann::json> values;  ///< the value of each spec key, in spec.keys order
  nlohmann::json document;             ///< base document with the values set
  RunConfig config;                    ///< document parsed
};

/// The result of one cell: the summary when finished, the error message when failed.
struct SweepRow {
  int cell = 1;
  CellStatus status = CellStatus::finished;
  std::string message;                 ///< failed: why ("" when finished)
  std::optional<Summary> summary;      ///< finished only
};

/// A finished cell's run (for its own output files) and its row.
struct CellOutcome {
  SweepRow row;
  std::optional<RunResult> run;        ///< finished only
};

/// Parses the grid (`grid` = {"key": [values]}) or random (`random` = {"samples", "ranges"}) part of a
/// spec over `base`; throws SweepError. `rank` defaults to rmse_avg.
SweepSpec parse_sweep_spec(const nlohmann::json& base, SweepKind kind, const nlohmann::ordered_json& spec,
                           ConfigSource source, const RankMetric& rank = {});
/// Parses a whole REST body {"config", "grid" | "random", "rank"?}; throws SweepError.
SweepSpec parse_sweep_request(const nlohmann::ordered_json& body, ConfigSource source = ConfigSource::rest);

/// Expands a spec into its cells (grid: product, last key fastest; random: drawn from the seed),
/// parsing each cell's config; throws SweepError for an invalid cell (see the header comment).
std::vector<SweepCell> expand_sweep(const SweepSpec& spec);

/// Runs one cell through run_experiment. Any failure but Cancelled (which propagates) becomes a
/// `failed` row with the error's message (a ConfigError's message is prefixed with its key).
/// `options` are passed as they are (the caller resolves the cell's init_model and lookup).
CellOutcome run_sweep_cell(const SweepCell& cell, const RunOptions& options);

/// A varied value as sweep.csv prints it: numbers as format_number, strings as they are, anything
/// else as compact JSON.
std::string sweep_value_text(const nlohmann::json& value);

/// "cell-0001" … (four digits at least).
std::string cell_directory(int cell);

/// sweep.csv: a header `cell, param.<key>…, the summary.csv columns, status, message`, then one
/// row per element of `rows` in cell order (rows not yet run are simply absent). Parameter values
/// are printed with sweep_value_text; a failed row leaves the summary columns empty; fields are quoted as RFC 4180 when needed.
std::string sweep_csv(const SweepSpec& spec, const std::vector<SweepCell>& cells, std::vector<SweepRow> rows);

/// The finished rows ordered best first by `metric` (NaN last, ties by lower cell number).
std::vector<SweepRow> rank_rows(const std::vector<SweepRow>& rows, const RankMetric& metric);

/// A row as JSON and back, exact for every double (non-finite values as "nan", "inf", "-inf", the JSON rule
/// of number_text.hpp): {"cell", "status", "message", "summary": summary_to_json | null}.
nlohmann::json sweep_row_to_json(const SweepRow& row);
SweepRow sweep_row_from_json(const nlohmann::json& json);

}  // namespace wsmoe
