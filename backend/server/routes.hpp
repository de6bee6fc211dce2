#pragma once
/// The REST API of docs/api.md and the dashboard's static files, registered
/// on an httplib::Server by one function, so that `wsmoe serve` and the tests
/// serve exactly the same routes:
///   GET  /api/health
///   GET  /api/datasets                 POST /api/datasets?name=N&outputs=M (text/csv body)
///   GET  /api/datasets/{name}          DELETE /api/datasets/{name}
///   GET  /api/presets
///   POST /api/runs                     GET  /api/runs?limit&offset&status&sweep
///   GET  /api/runs/{id}                DELETE /api/runs/{id}
///   POST /api/runs/{id}/cancel         POST /api/runs/{id}/retry
///   GET  /api/runs/{id}/curves?after=SEQ
///   GET  /api/runs/{id}/model?trial=T  POST /api/runs/{id}/predict
///   GET  /api/runs/{id}/events         (Server-Sent Events)
///   GET  /api/runs/{id}/{config.json|summary.csv|trials.csv|curves.csv|retention.csv|predictions.csv|model.json}
///   POST /api/sweeps                   GET  /api/sweeps?limit&offset
///   GET  /api/sweeps/{id}              DELETE /api/sweeps/{id}
///   POST /api/sweeps/{id}/cancel       GET  /api/sweeps/{id}/sweep.csv
///   GET  /… anything else: the dashboard's files
/// docs/api.md documents each with an example.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/dataset.hpp"
#include "server/httplib_include.hpp"
#include "server/event_hub.hpp"
#include "server/executor.hpp"
#include "server/static_assets.hpp"
#include "server/store.hpp"

namespace wsmoe::server {

/// Limits and settings of the API.
struct ApiOptions {
  std::string token;                          ///< empty: no authentication
  std::size_t max_body_bytes = 1u << 20;      ///< JSON request bodies (413 beyond)
  std::size_t max_upload_bytes = 64u << 20;   ///< CSV uploads (413 beyond)
  CsvLimits csv;                              ///< rows, columns and line length of uploads
  std::int64_t max_points = 100000;           ///< points one response returns (curves, dataset points)
  std::int64_t max_predict_rows = 100000;     ///< rows of one predict request
  std::chrono::milliseconds heartbeat{15000}; ///< comment lines on idle event streams
  std::chrono::milliseconds delete_wait{10000};  ///< DELETE of a running run waits this long for it to stop
  std::size_t max_sweep_cells = 1000;         ///< cells of one sweep (400 beyond)
};

/// The built-in datasets' descriptions (GET /api/datasets), each computed on its first request and kept
/// for the life of the server: nelson's reads its file once.
class BuiltinDescriptions {
 public:
  /// The description of the built-in `name`, from `describe` the first time.
  nlohmann::json get(const std::string& name, const std::function<nlohmann::json()>& describe);

 private:
  std::mutex mutex_;
  std::map<std::string, nlohmann::json> descriptions_;
};

/// What the routes work with.
struct ServerContext {
  ApiOptions options;
  Store& store;
  Executor& executor;
  EventHub& hub;
  const StaticAssets& assets;
  /// Uploaded datasets by name, for the runner.
  DatasetLookup lookup;
  BuiltinDescriptions builtin_descriptions{};
};

/// The Content-Security-Policy of every response: no inline scripts, nothing from elsewhere.
extern const char* const kContentSecurityPolicy;

/// Registers every route, the JSON error handler for errors httplib raises itself (400, 413, …)
/// and the security headers. `context` must outlive the server.
void register_routes(httplib::Server& server, ServerContext& context);

}  // namespace wsmoe::server
