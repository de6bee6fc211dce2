#pragma once
/// The groups of routes that register_routes() puts together (internal to backend/server).
#include <cstdint>
#include <string>

#include "server/router.hpp"
#include "server/routes.hpp"

namespace wsmoe::server {

/// /api/datasets…
void add_dataset_routes(Router& router, ServerContext& context);
/// /api/runs… except the event stream.
void add_run_routes(Router& router, ServerContext& context);
/// /api/runs/{id}/events
void add_event_routes(Router& router, ServerContext& context);

/// The run named by a path's id capture; ApiError 404 when there is none.
RunRecord find_run(const ServerContext& context, const std::string& id_text);

}  // namespace wsmoe::server
