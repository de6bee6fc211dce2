/// /api/runs: start, list, inspect, cancel, retry and delete runs; their curves,
/// models, predictions and output files.
#include <cmath>
#include <limits>

#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "server/api_json.hpp"
#include "server/http_util.hpp"
#include "server/route_groups.hpp"

namespace wsmoe::server {
namespace {

using nlohmann::json;

constexpr int kMaxListLimit = 1000;

}  // namespace

Page page_of(const httplib::Request& req) {
  return {query_integer(req, "limit", 50, 1, kMaxListLimit),
          query_integer(req, "offset", 0, 0, std::numeric_limits<std::int64_t>::max())};
}

// ---- starting runs ------------------------------------------------------------

void apply_upload_settings(json& document, const Store& store) {
  if (!document.contains("dataset")) return;
  json& dataset = document["dataset"];
  std::string name;
  if (dataset.is_string()) name = dataset.get<std::string>();
  else if (dataset.is_object() && dataset.contains("name") && dataset["name"].is_string())
    name = dataset["name"].get<std::string>();
  if (name.empty()) return;
  const auto upload = store.dataset(name, false);
  if (!upload) return;
  const auto lacks = [&dataset](const char* key) { return !dataset.is_object() || !dataset.contains(key); };
  const bool outputs = upload->outputs != 1 && lacks("outputs");
  const bool day_column = !upload->day_column.empty() && lacks("day_column");
  if (!outputs && !day_column) return;
  if (dataset.is_string()) dataset = json{{"name", name}};
  if (outputs) dataset["outputs"] = upload->outputs;
  if (day_column) dataset["day_column"] = upload->day_column;
}

std::optional<SavedModel> resolve_init_model(const ServerContext& context, const RunConfig& config) {
  if (!config.init_model || !config.init_model->run) return std::nullopt;
  const std::int64_t run_id = *config.init_model->run;
  const int trial = config.init_model->trial;
  const auto source = context.store.run(run_id);
  if (!source) throw ApiError(400, "init_model.run: there is no run " + std::to_string(run_id), "init_model.run");
  if (source->status != RunStatus::finished)
    throw ApiError(409,
                   "init_model.run: run " + std::to_string(run_id) + " is " + to_string(source->status) +
                       "; a model comes from a finished run",
                   "init_model.run");
  const auto text = context.store.model(run_id, trial);
  if (!text)
    throw ApiError(400, "init_model.trial: run " + std::to_string(run_id) + " has no trial " + std::to_string(trial),
                   "init_model.trial");
  return model_from_json(json::parse(*text), config.online.p_init, config.online.rls_centre);
}

namespace {

/// Loads trial 0's data, so that an unknown dataset, a bad outputs count or day column, or days /
/// split / split_column / em.experts / an init_model that do not fit the data are a 400 now, not a
/// failed run. Returns `config` with the days its data gives (with_data_days), as the run will store it.
RunConfig checked_against_data(const ServerContext& context, const RunConfig& config,
                               const std::optional<SavedModel>& init_model) {
  const TrialData data = load_trial_data(config.dataset, config.seed, context.lookup);
  RunConfig resolved = with_data_days(config, data);
  check_data_fits(resolved, data, init_model ? &init_model->model : nullptr);
  return resolved;
}

/// Validates a config document and queues it; answers 202 with the new id.
void start_run(ServerContext& context, json document, std::optional<std::int64_t> retry_of, httplib::Response& res) {
  apply_upload_settings(document, context.store);
  RunRequest request;
  request.config = parse_config(document, ConfigSource::rest);
  request.init_model = resolve_init_model(context, request.config);
  request.config = checked_against_data(context, request.config, request.init_model);
  request.retry_of = retry_of;
  const std::int64_t id = context.executor.submit(std::move(request));
  res.set_header("Location", "/api/runs/" + std::to_string(id));
  json body = {{"id", id}, {"status", "queued"}};
  if (retry_of) body["retry_of"] = *retry_of;
  send_json(res, 202, body);
}

}  // namespace

// ---- reading runs -------------------------------------------------------------

Progress progress_of(const ServerContext& context, const RunRecord& run) {
  if (const auto live = context.executor.live(run.id)) return live->progress();
  return {run.progress, {}};
}

namespace {

/// The model of a trial: live while the run runs, the stored final one once it finished.
/// `trial` absent: trial 0 while running, the best trial once finished.
SavedModel run_model(const ServerContext& context, const RunRecord& run, std::optional<std::int64_t> trial) {
  // The stored config is the resolved one (config.json): every key present.
  const RunConfig config = parse_config(run.config, ConfigSource::rest);
  const int trials = config.trials;
  if (trial && *trial >= trials)
    throw ApiError(400, "trial must be below " + std::to_string(trials) + " (got " + std::to_string(*trial) + ")",
                   "trial");
  if (const auto live = context.executor.live(run.id)) {
    const int t = static_cast<int>(trial.value_or(0));
    if (auto model = live->model(t)) return std::move(*model);
    throw ApiError(409, "trial " + std::to_string(t) + " of run " + std::to_string(run.id) + " has no model yet",
                   "trial");
  }
  if (run.status != RunStatus::finished)
    throw ApiError(409, "run " + std::to_string(run.id) + " is " + to_string(run.status) + " and has no model");
  const int t = static_cast<int>(trial.value_or(run.results.value("best_trial", 0)));
  const auto text = context.store.model(run.id, t);
  if (!text) throw ApiError(409, "trial " + std::to_string(t) + " has no stored model", "trial");
  return model_from_json(json::parse(*text), config.online.p_init, config.online.rls_centre);
}

/// The rows of `x`, checked: an array of arrays of `dim` finite numbers.
Matrix predict_inputs(const json& x, int dim, std::int64_t max_rows) {
  if (!x.is_array()) throw ApiError(400, "x must be an array of rows", "x");
  if (static_cast<std::int64_t>(x.size()) > max_rows)
    throw ApiError(413, "x has more than " + std::to_string(max_rows) + " rows", "x");
  Matrix inputs(static_cast<Eigen::Index>(x.size()), dim);
  for (std::size_t n = 0; n < x.size(); ++n) {
    const std::string row = "x[" + std::to_string(n) + "]";
    if (!x[n].is_array() || static_cast<int>(x[n].size()) != dim)
      throw ApiError(400, row + " must be an array of " + std::to_string(dim) + " numbers (the model's inputs)", row);
    for (int d = 0; d < dim; ++d) {
      const json& value = x[n][static_cast<std::size_t>(d)];
      const std::string cell = row + "[" + std::to_string(d) + "]";
      if (!value.is_number() || !std::isfinite(value.get<double>()))
        throw ApiError(400, cell + " must be a finite number", cell);
      inputs(static_cast<Eigen::Index>(n), d) = value.get<double>();
    }
  }
  return inputs;
}

json matrix_rows(const Matrix& values) {
  json rows = json::array();
  for (Eigen::Index n = 0; n < values.rows(); ++n) {
    json row = json::array();
    for (Eigen::Index m = 0; m < values.cols(); ++m) row.push_back(values(n, m));
    rows.push_back(std::move(row));
  }
  return rows;
}

/// run_file_names() as one alternation for the route pattern: config\.json|summary\.csv|…
std::string file_pattern() {
  std::string pattern;
  for (const std::string& name : run_file_names()) {
    if (!pattern.empty()) pattern += '|';
    for (const char c : name) {
      if (c == '.') pattern += '\\';
      pattern += c;
    }
  }
  return pattern;
}

// ---- handlers -----------------------------------------------------------------

/// The `sweep` filter of a listing: "none" for the runs outside any sweep (0), a sweep's id for its cells.
std::optional<std::int64_t> sweep_filter(const httplib::Request& req) {
  if (!req.has_param("sweep")) return std::nullopt;
  const std::string text = req.get_param_value("sweep");
  if (text == "none") return 0;
  if (auto id = parse_integer(text, 1, std::numeric_limits<std::int64_t>::max())) return id;
  throw ApiError(400, "sweep must be 'none' or a sweep's id (got '" + text.substr(0, 40) + "')", "sweep");
}

void list_runs(ServerContext& context, const httplib::Request& req, httplib::Response& res) {
  const Page page = page_of(req);
  const std::optional<std::int64_t> sweep = sweep_filter(req);
  std::optional<RunStatus> status;
  if (req.has_param("status")) {
    status = enum_from_name<RunStatus>(req.get_param_value("status"));
    if (!status)
      throw ApiError(400,
                     "status must be one of " + enum_names_joined<RunStatus>() + " (got '" +
                         req.get_param_value("status").substr(0, 40) + "')",
                     "status");
  }
  json runs = json::array();
  for (const RunRecord& run : context.store.runs(static_cast<int>(page.limit), page.offset, status, sweep))
    runs.push_back(run_to_json(run, progress_of(context, run)));
  send_json(res, 200,
            {{"runs", std::move(runs)},
             {"total", context.store.count_runs(status, sweep)},
             {"limit", page.limit},
             {"offset", page.offset}});
}

void cancel_run(ServerContext& context, const RunRecord& run, httplib::Response& res) {
  switch (context.executor.cancel(run.id)) {
    case Executor::CancelOutcome::dequeued: send_json(res, 200, {{"id", run.id}, {"status", "cancelled"}}); return;
    case Executor::CancelOutcome::stopping: send_json(res, 202, {{"id", run.id}, {"status", "running"}}); return;
    case Executor::CancelOutcome::inactive: break;
  }
  throw ApiError(409, "run " + std::to_string(run.id) + " is " + to_string(context.store.run(run.id)->status) +
                          "; only a queued or running run can be cancelled");
}

void retry_run(ServerContext& context, const RunRecord& run, httplib::Response& res) {
  if (run.status != RunStatus::failed && run.status != RunStatus::cancelled && run.status != RunStatus::interrupted)
    throw ApiError(409, "run " + std::to_string(run.id) + " is " + to_string(run.status) +
                            "; only a failed, cancelled or interrupted run can be retried");
  start_run(context, run.config, run.id, res);
}

void delete_run(ServerContext& context, const RunRecord& run, httplib::Response& res) {
  if (run.sweep_id)
    throw ApiError(409, "run " + std::to_string(run.id) + " is cell " + std::to_string(run.cell) + " of sweep " +
                            std::to_string(*run.sweep_id) + "; delete the sweep (DELETE /api/sweeps/" +
                            std::to_string(*run.sweep_id) + ")");
  if (context.executor.cancel(run.id) == Executor::CancelOutcome::stopping &&
      !context.executor.wait_inactive(run.id, context.options.delete_wait)) {
    context.executor.discard_when_done(run.id);  // still stopping: it goes when it ends
  } else {
    context.store.delete_run(run.id);
  }
  res.status = 204;
}

void get_curves(ServerContext& context, const RunRecord& run, const httplib::Request& req, httplib::Response& res) {
  const auto after = query_integer(req, "after", 0, 0, std::numeric_limits<std::int64_t>::max());
  const auto limit = query_integer(req, "limit", context.options.max_points, 1, context.options.max_points);
  const std::vector<CurveRecord> points = context.store.curves(run.id, after, limit + 1);
  const bool more = static_cast<std::int64_t>(points.size()) > limit;
  json list = json::array();
  std::int64_t last = after;
  for (std::size_t i = 0; i < points.size() && static_cast<std::int64_t>(i) < limit; ++i) {
    list.push_back(curve_to_json(points[i]));
    last = points[i].seq;
  }
  send_json(res, 200,
            {{"id", run.id}, {"status", to_string(run.status)}, {"points", std::move(list)}, {"last_seq", last},
             {"more", more}});
}

void get_model(ServerContext& context, const RunRecord& run, const httplib::Request& req, httplib::Response& res) {
  const auto trial = optional_query_integer(req, "trial", 0, std::numeric_limits<int>::max());
  const SavedModel saved = run_model(context, run, trial);
  send_json(res, 200, model_to_json(saved.model, saved.standardizer, saved.online));
}

void predict(ServerContext& context, const RunRecord& run, const httplib::Request& req, httplib::Response& res) {
  const json body = json_body(req, context.options.max_body_bytes);
  for (const auto& [key, value] : body.items())
    if (key != "trial" && key != "x") throw ApiError(400, "unknown key '" + key + "' (expected trial and x)", key);
  std::optional<std::int64_t> trial;
  if (body.contains("trial") && !body["trial"].is_null()) {
    if (!body["trial"].is_number_integer() || body["trial"].get<std::int64_t>() < 0)
      throw ApiError(400, "trial must be an integer ≥ 0", "trial");
    trial = body["trial"].get<std::int64_t>();
  }
  if (!body.contains("x")) throw ApiError(400, "x is required: the input rows", "x");
  const SavedModel saved = run_model(context, run, trial);
  const Matrix inputs = predict_inputs(body["x"], saved.model.input_dim(), context.options.max_predict_rows);
  const Matrix y = predict_original(saved.model, saved.standardizer ? &*saved.standardizer : nullptr, inputs);
  if (const auto row = first_non_finite_row(y)) {
    const std::string field = "x[" + std::to_string(*row) + "]";
    throw ApiError(400, "the prediction for " + field + " is not finite (an input too far outside the model's data)",
                   field);
  }
  send_json(res, 200, {{"y", matrix_rows(y)}});
}

void get_file(ServerContext& context, const RunRecord& run, const std::string& name, httplib::Response& res) {
  if (run.status != RunStatus::finished)
    throw ApiError(409, "run " + std::to_string(run.id) + " is " + to_string(run.status) +
                            "; its files exist once it has finished");
  const auto content = context.store.run_file(run.id, name);
  if (!content) throw ApiError(404, "run " + std::to_string(run.id) + " has no " + name);
  res.set_header("Content-Disposition", "attachment; filename=\"run-" + std::to_string(run.id) + "-" + name + "\"");
  res.set_content(*content, name.ends_with(".json") ? "application/json" : "text/csv; charset=utf-8");
}

/// Wraps a handler of one run: looks the run up (404) from the first capture.
template <class Handler>
Router::Handler for_run(ServerContext& context, Handler handler) {
  return [&context, handler](const httplib::Request& req, httplib::Response& res, const Router::Captures& c) {
    const RunRecord run = find_run(context, c.at(0));
    handler(run, req, res, c);
  };
}

}  // namespace

void add_run_routes(Router& router, ServerContext& context) {
  using Req = const httplib::Request&;
  using Res = httplib::Response&;
  using Caps = const Router::Captures&;
  router.add("POST", "/api/runs", [&context](Req req, Res res, Caps) {
    start_run(context, json_body(req, context.options.max_body_bytes), std::nullopt, res);
  });
  router.add("GET", "/api/runs", [&context](Req req, Res res, Caps) { list_runs(context, req, res); });

  const std::string run = R"(/api/runs/(\d+))";
  router.add("GET", run, for_run(context, [&context](const RunRecord& r, Req, Res res, Caps) {
               send_json(res, 200, run_to_json(r, progress_of(context, r)));
             }));
  router.add("DELETE", run, for_run(context, [&context](const RunRecord& r, Req, Res res, Caps) {
               delete_run(context, r, res);
             }));
  router.add("POST", run + "/cancel", for_run(context, [&context](const RunRecord& r, Req, Res res, Caps) {
               cancel_run(context, r, res);
             }));
  router.add("POST", run + "/retry", for_run(context, [&context](const RunRecord& r, Req, Res res, Caps) {
               retry_run(context, r, res);
             }));
  router.add("GET", run + "/curves", for_run(context, [&context](const RunRecord& r, Req req, Res res, Caps) {
               get_curves(context, r, req, res);
             }));
  router.add("GET", run + "/model", for_run(context, [&context](const RunRecord& r, Req req, Res res, Caps) {
               get_model(context, r, req, res);
             }));
  router.add("POST", run + "/predict", for_run(context, [&context](const RunRecord& r, Req req, Res res, Caps) {
               predict(context, r, req, res);
             }));
  router.add("GET", run + "/(" + file_pattern() + ")",
             for_run(context, [&context](const RunRecord& r, Req, Res res, Caps c) { get_file(context, r, c.at(1), res); }));
}

}  // namespace wsmoe::server
