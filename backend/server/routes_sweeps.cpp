/// /api/sweeps: start, list, inspect, cancel and delete sweeps, and their sweep.csv. A sweep's cells
/// are runs (GET /api/runs/{id} and everything under it work for each), queued through the same
/// executor as runs (experiment/sweep.hpp expands the spec and runs each cell).
#include <limits>
#include <map>

#include "experiment/config_json.hpp"
#include "server/api_json.hpp"
#include "server/http_util.hpp"
#include "server/route_groups.hpp"

namespace wsmoe::server {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// ---- starting sweeps ----------------------------------------------------------

/// An error about a key of a config, as an error about that key of the spec's `config`.
template <class Action>
auto in_base_config(Action action) {
  try {
    return action();
  } catch (const ApiError& e) {
    throw ApiError(e.status(), e.what(), "config" + (e.field() ? "." + *e.field() : std::string()));
  } catch (FieldError& e) {
    e.nest_under("config");
    throw;
  }
}

/// A base config naming an uploaded dataset takes the upload's outputs and day column (apply_upload_settings).
void apply_base_upload_settings(ordered_json& body, const Store& store) {
  if (!body.contains("config") || !body["config"].is_object()) return;
  json base = body["config"];
  apply_upload_settings(base, store);
  body["config"] = base;
}

/// Sets the days the cells leave to the data (split: column without days) to the number their trial-0
/// data has, read once per dataset and seed, so that each run's stored config and progress know them. A
/// cell whose data cannot be read keeps them open and fails when it runs, as any cell with bad data.
void count_cell_days(std::vector<SweepCell>& cells, const DatasetLookup& lookup) {
  std::map<std::string, std::optional<int>> counted;  // by dataset and seed
  for (SweepCell& cell : cells) {
    if (cell.config.days) continue;
    const std::string key = config_to_json(cell.config).at("dataset").dump() + " " + std::to_string(cell.config.seed);
    auto found = counted.find(key);
    if (found == counted.end()) {
      std::optional<int> days;
      try {
        days = with_data_days(cell.config, load_trial_data(cell.config.dataset, cell.config.seed, lookup)).days;
      } catch (const FieldError&) {  // the cell's run reports it
      }
      found = counted.emplace(key, days).first;
    }
    cell.config.days = found->second;
  }
}

/// The number of cells the spec asks for, or nothing when the spec is too malformed to tell
/// (parse_sweep_request then names what is wrong).
std::optional<std::size_t> requested_cells(const ordered_json& body) {
  if (body.contains("grid") && body["grid"].is_object()) {
    std::size_t count = 1;
    for (const auto& [key, values] : body["grid"].items()) {
      if (!values.is_array()) return std::nullopt;
      count *= values.size();
      if (count > std::numeric_limits<int>::max()) return count;
    }
    return count;
  }
  if (body.contains("random") && body["random"].is_object() && body["random"].contains("samples") &&
      body["random"]["samples"].is_number_unsigned())
    return body["random"]["samples"].get<std::size_t>();
  return std::nullopt;
}

void start_sweep(ServerContext& context, ordered_json body, httplib::Response& res) {
  const std::size_t limit = context.options.max_sweep_cells;
  if (const auto cells = requested_cells(body); cells && *cells > limit)
    throw ApiError(400,
                   "the sweep has " + std::to_string(*cells) + " cells; this server runs at most " +
                       std::to_string(limit) + " per sweep",
                   body.contains("grid") ? "grid" : "random.samples");
  apply_base_upload_settings(body, context.store);
  const SweepSpec spec = parse_sweep_request(body, ConfigSource::rest);
  // The base dataset must exist and parse; whether each cell's data fits it is the cell's to find out
  // (a `failed` row), as in `wsmoe sweep`.
  in_base_config([&] { return load_trial_data(spec.base_config.dataset, spec.base_config.seed, context.lookup); });
  std::vector<SweepCell> cells = expand_sweep(spec);
  count_cell_days(cells, context.lookup);

  SweepRequest request;
  request.spec = body.dump();
  request.values = json::array();
  std::map<std::pair<std::int64_t, int>, std::optional<SavedModel>> models;  // init models by (run, trial)
  for (const SweepCell& cell : cells) {
    RunRequest run;
    run.config = cell.config;
    if (cell.config.init_model && cell.config.init_model->run) {
      const auto key = std::make_pair(*cell.config.init_model->run, cell.config.init_model->trial);
      if (!models.contains(key)) models[key] = in_base_config([&] { return resolve_init_model(context, cell.config); });
      run.init_model = models[key];
    }
    run.cell = cell;
    request.values.push_back(cell.values);
    request.cells.push_back(std::move(run));
  }
  const std::int64_t id = context.executor.submit_sweep(std::move(request));
  res.set_header("Location", "/api/sweeps/" + std::to_string(id));
  send_json(res, 202, {{"id", id}, {"status", "queued"}, {"cells", cells.size()}});
}

// ---- reading sweeps -----------------------------------------------------------

SweepRecord find_sweep(const ServerContext& context, const std::string& id_text) {
  const auto id = parse_integer(id_text, 1, std::numeric_limits<std::int64_t>::max());
  std::optional<SweepRecord> sweep = id ? context.store.sweep(*id) : std::nullopt;
  if (!sweep) throw ApiError(404, "no sweep " + id_text);
  return std::move(*sweep);
}

/// A stored sweep with its spec parsed again (it was valid when it was stored) and its cells.
struct LoadedSweep {
  SweepRecord record;
  ordered_json body;
  SweepSpec spec;
  std::vector<RunRecord> cells;

  LoadedSweep(const ServerContext& context, SweepRecord sweep)
      : record(std::move(sweep)),
        body(ordered_json::parse(record.spec)),
        spec(parse_sweep_request(body, ConfigSource::rest)),
        cells(context.store.sweep_cells(record.id)) {}

  [[nodiscard]] std::vector<std::int64_t> run_ids() const {
    std::vector<std::int64_t> ids;
    for (const RunRecord& cell : cells) ids.push_back(cell.id);
    return ids;
  }
};

json loaded_to_json(const ServerContext& context, const LoadedSweep& sweep, bool with_cells) {
  std::vector<double> fractions;
  for (const RunRecord& cell : sweep.cells)
    fractions.push_back(cell.status == RunStatus::finished ? 1.0 : progress_of(context, cell).fraction);
  return sweep_to_json({sweep.record, sweep.spec, sweep.body, sweep.cells, fractions}, with_cells);
}

void list_sweeps(ServerContext& context, const httplib::Request& req, httplib::Response& res) {
  const Page page = page_of(req);
  json sweeps = json::array();
  for (SweepRecord& record : context.store.sweeps(static_cast<int>(page.limit), page.offset))
    sweeps.push_back(loaded_to_json(context, LoadedSweep(context, std::move(record)), false));
  send_json(res, 200,
            {{"sweeps", std::move(sweeps)},
             {"total", context.store.count_sweeps()},
             {"limit", page.limit},
             {"offset", page.offset}});
}

/// sweep.csv of the cells that finished or failed so far, as `wsmoe sweep` writes it.
void get_sweep_csv(const LoadedSweep& sweep, httplib::Response& res) {
  std::vector<SweepCell> cells;
  for (std::size_t i = 0; i < sweep.record.values.size(); ++i) {
    SweepCell cell;
    cell.cell = static_cast<int>(i) + 1;
    cell.values = sweep.record.values[i].get<std::vector<json>>();
    cells.push_back(std::move(cell));
  }
  std::vector<SweepRow> rows;
  for (const RunRecord& run : sweep.cells)
    if (!run.sweep_row.is_null()) rows.push_back(sweep_row_from_json(run.sweep_row));
  res.set_header("Content-Disposition", "attachment; filename=\"sweep-" + std::to_string(sweep.record.id) + ".csv\"");
  res.set_content(sweep_csv(sweep.spec, cells, std::move(rows)), "text/csv; charset=utf-8");
}

// ---- cancelling and deleting --------------------------------------------------

void cancel_sweep(ServerContext& context, const LoadedSweep& sweep, httplib::Response& res) {
  const auto outcomes = context.executor.cancel(sweep.run_ids());
  const auto count = [&outcomes](Executor::CancelOutcome outcome) {
    return std::count(outcomes.begin(), outcomes.end(), outcome);
  };
  const auto id = sweep.record.id;
  if (count(Executor::CancelOutcome::stopping) > 0) send_json(res, 202, {{"id", id}, {"status", "running"}});
  else if (count(Executor::CancelOutcome::dequeued) > 0) send_json(res, 200, {{"id", id}, {"status", "cancelled"}});
  else
    throw ApiError(409, "sweep " + std::to_string(id) + " is " + to_string(sweep_status(sweep.cells)) +
                            "; only a queued or running sweep can be cancelled");
}

void delete_sweep(ServerContext& context, const LoadedSweep& sweep, httplib::Response& res) {
  const std::vector<std::int64_t> ids = sweep.run_ids();
  const auto outcomes = context.executor.cancel(ids);
  const auto deadline = std::chrono::steady_clock::now() + context.options.delete_wait;
  bool stopped = true;
  for (std::size_t i = 0; i < ids.size() && stopped; ++i) {
    if (outcomes[i] != Executor::CancelOutcome::stopping) continue;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    stopped = context.executor.wait_inactive(ids[i], std::max(left, std::chrono::milliseconds(0)));
  }
  if (stopped) context.store.delete_sweep(sweep.record.id);
  else context.executor.discard_sweep_when_done(sweep.record.id, ids);  // still stopping: it goes when it ends
  res.status = 204;
}

/// Wraps a handler of one sweep: looks the sweep up (404) from the first capture.
template <class Handler>
Router::Handler for_sweep(ServerContext& context, Handler handler) {
  return [&context, handler](const httplib::Request&, httplib::Response& res, const Router::Captures& c) {
    const LoadedSweep sweep(context, find_sweep(context, c.at(0)));
    handler(sweep, res);
  };
}

}  // namespace

void add_sweep_routes(Router& router, ServerContext& context) {
  using Req = const httplib::Request&;
  using Res = httplib::Response&;
  using Caps = const Router::Captures&;
  router.add("POST", "/api/sweeps", [&context](Req req, Res res, Caps) {
    start_sweep(context, ordered_json_body(req, context.options.max_body_bytes), res);
  });
  router.add("GET", "/api/sweeps", [&context](Req req, Res res, Caps) { list_sweeps(context, req, res); });

  const std::string sweep = R"(/api/sweeps/(\d+))";
  router.add("GET", sweep, for_sweep(context, [&context](const LoadedSweep& s, Res res) {
               send_json(res, 200, loaded_to_json(context, s, true));
             }));
  router.add("DELETE", sweep,
             for_sweep(context, [&context](const LoadedSweep& s, Res res) { delete_sweep(context, s, res); }));
  router.add("POST", sweep + "/cancel",
             for_sweep(context, [&context](const LoadedSweep& s, Res res) { cancel_sweep(context, s, res); }));
  router.add("GET", sweep + "/sweep\\.csv", for_sweep(context, [](const LoadedSweep& s, Res res) { get_sweep_csv(s, res); }));
}

}  // namespace wsmoe::server
