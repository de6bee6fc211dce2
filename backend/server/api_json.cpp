#include "server/api_json.hpp"

#include <map>

#include "experiment/curve_fields.hpp"
#include "experiment/number_text.hpp"
#include "experiment/summary_fields.hpp"

namespace wsmoe::server {
namespace {

using nlohmann::json;

json text_or_null(const std::string& text) { return text.empty() ? json(nullptr) : json(text); }

}  // namespace

json curve_to_json(const CurveRecord& point) {
  const CurvePoint& p = point.row.point;
  json out = {{"seq", point.seq},
              {"trial", point.row.trial},
              {"step", point.row.step},
              {"day", p.day},
              {"phase", to_string(p.phase)},
              {"iteration", p.iteration},
              {"model_size", p.model_size},
              {"ll", number_to_json(p.ll)},
              {"rmse", number_to_json(p.rmse)},
              {"accepted", p.accepted < 0 ? json(nullptr) : json(p.accepted)}};
  add_validation_json(out, p);
  return out;
}

json progress_to_json(const Progress& progress) {
  json trials = json::array();
  for (const TrialProgress& t : progress.trials)
    trials.push_back({{"trial", t.trial}, {"day", t.day}, {"phase", t.phase}});
  return {{"fraction", progress.fraction}, {"trials", std::move(trials)}};
}

json results_to_json(const RunResult& run) {
  json trials = json::array();
  for (const TrialResult& t : run.trials) trials.push_back(trial_to_json(t));
  return {{"summary", summary_to_json(run.summary)}, {"best_trial", run.best_trial}, {"trials", std::move(trials)}};
}

json status_to_json(std::int64_t id, RunStatus status, const std::string& error) {
  return {{"id", id}, {"status", to_string(status)}, {"error", text_or_null(error)}};
}

json run_to_json(const RunRecord& run, const Progress& progress) {
  json out = {{"id", run.id},
              {"status", to_string(run.status)},
              {"config", run.config},
              {"created", run.created},
              {"started", text_or_null(run.started)},
              {"finished", text_or_null(run.finished)},
              {"progress", progress_to_json(progress)},
              {"error", text_or_null(run.error)},
              {"retry_of", run.retry_of ? json(*run.retry_of) : json(nullptr)},
              {"sweep", run.sweep_id ? json{{"id", *run.sweep_id}, {"cell", run.cell}} : json(nullptr)}};
  if (run.status == RunStatus::finished && run.results.is_object())
    for (const auto& [key, value] : run.results.items()) out[key] = value;
  return out;
}

namespace {

/// A finished cell's sweep.csv row; nothing for the others.
std::optional<SweepRow> finished_row(const RunRecord& cell) {
  if (cell.status != RunStatus::finished || cell.sweep_row.is_null()) return std::nullopt;
  return sweep_row_from_json(cell.sweep_row);
}

json sweep_parameters(const SweepView& view) {
  json parameters = json::array();
  const bool grid = view.spec.kind == SweepKind::grid;
  for (const std::string& key : view.spec.keys) {
    if (grid) parameters.push_back({{"key", key}, {"values", view.body.at("grid").at(key)}});
    else parameters.push_back({{"key", key}, {"range", view.body.at("random").at("ranges").at(key)}});
  }
  return parameters;
}

json sweep_progress(const SweepView& view) {
  std::map<std::string, int> counts;
  for (const RunStatus status : {RunStatus::queued, RunStatus::running, RunStatus::finished, RunStatus::failed,
                                 RunStatus::cancelled, RunStatus::interrupted})
    counts[to_string(status)] = 0;
  for (const RunRecord& cell : view.cells) ++counts[to_string(cell.status)];
  double done = 0.0;
  for (const double fraction : view.fractions) done += fraction;
  json progress = {{"fraction", view.cells.empty() ? 0.0 : done / static_cast<double>(view.cells.size())},
                   {"cells", view.cells.size()}};
  for (const auto& [status, count] : counts) progress[status] = count;
  return progress;
}

json sweep_cell_to_json(const SweepView& view, std::size_t i) {
  const RunRecord& cell = view.cells[i];
  json values = json::object();
  const json& cell_values = view.sweep.values.at(static_cast<std::size_t>(cell.cell - 1));
  for (std::size_t k = 0; k < view.spec.keys.size(); ++k) values[view.spec.keys[k]] = cell_values.at(k);
  const bool finished = cell.status == RunStatus::finished && cell.results.is_object();
  return {{"cell", cell.cell},
          {"run", cell.id},
          {"status", to_string(cell.status)},
          {"values", std::move(values)},
          {"progress", view.fractions[i]},
          {"error", text_or_null(cell.error)},
          {"summary", finished ? cell.results.at("summary") : json(nullptr)}};
}

}  // namespace

json sweep_to_json(const SweepView& view, bool with_cells) {
  const RunStatus status = sweep_status(view.cells);
  std::string started, finished;
  for (const RunRecord& cell : view.cells) {
    if (!cell.started.empty() && (started.empty() || cell.started < started)) started = cell.started;
    if (cell.finished > finished) finished = cell.finished;
  }
  if (!is_terminal(status)) finished.clear();
  std::vector<SweepRow> rows;
  std::map<int, std::int64_t> run_of;
  for (const RunRecord& cell : view.cells) {
    run_of[cell.cell] = cell.id;
    if (auto row = finished_row(cell)) rows.push_back(std::move(*row));
  }
  const std::vector<SweepRow> ranked = rank_rows(rows, view.spec.rank);
  json best = nullptr;
  if (!ranked.empty())
    best = {{"cell", ranked.front().cell},
            {"run", run_of.at(ranked.front().cell)},
            {"value", number_to_json(metric_value(*ranked.front().summary, view.spec.rank))}};
  json out = {{"id", view.sweep.id},
              {"status", to_string(status)},
              {"created", view.sweep.created},
              {"started", text_or_null(started)},
              {"finished", text_or_null(finished)},
              {"spec", view.body},
              {"kind", to_string(view.spec.kind)},
              {"keys", view.spec.keys},
              {"rank", view.spec.rank.name},
              {"rank_order", view.spec.rank.descending ? "descending" : "ascending"},
              {"parameters", sweep_parameters(view)},
              {"progress", sweep_progress(view)},
              {"best", std::move(best)}};
  if (with_cells) {
    json cells = json::array();
    for (std::size_t i = 0; i < view.cells.size(); ++i) cells.push_back(sweep_cell_to_json(view, i));
    json order = json::array();
    for (const SweepRow& row : ranked) order.push_back(row.cell);
    out["cells"] = std::move(cells);
    out["ranked"] = std::move(order);
  }
  return out;
}

json dataset_to_json(const DatasetRecord& dataset) {
  return {{"name", dataset.name},       {"builtin", false},           {"outputs", dataset.outputs},
          {"rows", dataset.rows},       {"columns", dataset.columns}, {"bytes", dataset.bytes},
          {"created", dataset.created},
          {"day_column", dataset.day_column.empty() ? json(nullptr) : json(dataset.day_column)}};
}

}  // namespace wsmoe::server
