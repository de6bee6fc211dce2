#pragma once
/// The groups of routes that register_routes() puts together (internal to backend/server).
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/model_json.hpp"
#include "server/router.hpp"
#include "server/routes.hpp"

namespace wsmoe::server {

/// /api/datasets…
void add_dataset_routes(Router& router, ServerContext& context);
/// /api/runs… except the event stream.
void add_run_routes(Router& router, ServerContext& context);
/// /api/runs/{id}/events
void add_event_routes(Router& router, ServerContext& context);
/// /api/sweeps…
void add_sweep_routes(Router& router, ServerContext& context);

/// A page of a listing: `limit` 1–1000 (default 50) and `offset` ≥ 0 from the query.
struct Page {
  std::int64_t limit = 50, offset = 0;
};
Page page_of(const httplib::Request& req);

/// A config naming an uploaded dataset takes the upload's number of outputs and day column for the ones
/// its `dataset` does not give (`outputs`, `day_column`).
void apply_upload_settings(nlohmann::json& document, const Store& store);
/// The model a config's init_model names: a finished run's trial (ApiError 400/409 naming init_model.*).
std::optional<SavedModel> resolve_init_model(const ServerContext& context, const RunConfig& config);
/// The progress of a run: live while it runs, as stored otherwise.
Progress progress_of(const ServerContext& context, const RunRecord& run);

/// The run named by a path's id capture; ApiError 404 when there is none.
RunRecord find_run(const ServerContext& context, const std::string& id_text);

}  // namespace wsmoe::server
