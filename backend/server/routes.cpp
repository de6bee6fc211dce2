#include "server/routes.hpp"

#include <limits>
#include <memory>

#include "experiment/config_schema.hpp"
#include "experiment/presets.hpp"
#include "experiment/suite.hpp"
#include "experiment/summary_fields.hpp"
#include "experiment/version.hpp"
#include "server/http_util.hpp"
#include "server/route_groups.hpp"

namespace wsmoe::server {

const char* const kContentSecurityPolicy =
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data:; connect-src 'self'; "
    "object-src 'none'; base-uri 'none'; frame-ancestors 'none'; form-action 'self'";

namespace {

using nlohmann::json;

json preset_to_json(const Preset& preset) {
  json published = nullptr;
  if (preset.published) {
    const PublishedFigures& p = *preset.published;
    published = {{"size", p.size},         {"ll_avg", p.ll_avg},     {"ll_best", p.ll_best},
                 {"rmse_avg", p.rmse_avg}, {"rmse_best", p.rmse_best}};
  }
  return {{"name", preset.name},
          {"title", preset.title},
          {"table", preset.table},
          {"config", preset.config},
          {"published", std::move(published)}};
}

/// Messages for the errors httplib raises before a route sees the request.
std::string reason_of(int status) {
  switch (status) {
    case 400: return "malformed request (a POST without a body still needs 'Content-Length: 0', e.g. curl -d '')";
    case 404: return "no such resource";
    case 408: return "the request took too long";
    case 413: return "the request body is over the limit";
    case 414: return "the request URI is too long";
    case 416: return "range not satisfiable";
    default: return "HTTP error " + std::to_string(status);
  }
}

void add_general_routes(Router& router, ServerContext& context) {
  router.add(
      "GET", "/api/health",
      [&context](const httplib::Request&, httplib::Response& res, const Router::Captures&) {
        const Executor::Counts counts = context.executor.counts();
        send_json(res, 200,
                  {{"status", "ok"},
                   {"version", version()},
                   {"commit", git_commit()},
                   {"runs", {{"queued", counts.queued}, {"running", counts.running}}},
                   {"event_streams", context.hub.open_streams()}});
      },
      /*open=*/true);

  router.add("GET", "/api/presets", [](const httplib::Request&, httplib::Response& res, const Router::Captures&) {
    json presets = json::array();
    for (const Preset& preset : thesis_presets()) presets.push_back(preset_to_json(preset));
    for (const SuiteEntry& entry : suite_entries()) {
      presets.push_back(preset_to_json(entry.preset));
      presets.back()["suite"] = suite_pair_json(entry);
    }
    send_json(res, 200, presets);
  });

  router.add("GET", "/api/config/schema", [](const httplib::Request&, httplib::Response& res, const Router::Captures&) {
    static const json schema = schema_to_json();
    send_json(res, 200, schema);
  });

  router.add("GET", "/api/summary/fields", [](const httplib::Request&, httplib::Response& res, const Router::Captures&) {
    send_json(res, 200, summary_fields_json());
  });
}

/// Everything outside /api: the dashboard.
void add_static_routes(Router& router, ServerContext& context) {
  router.add(
      "GET", R"(/(?!api(?:/|$)).*)",
      [&context](const httplib::Request& req, httplib::Response& res, const Router::Captures&) {
        auto file = context.assets.find(req.path);
        if (!file) {
          send_error(res, 404, "no such file: " + req.path);
          return;
        }
        res.set_header("Cache-Control", "no-cache");
        res.set_content(std::move(file->content), file->mime.c_str());
      },
      /*open=*/true);
}

}  // namespace

RunRecord find_run(const ServerContext& context, const std::string& id_text) {
  const auto id = parse_integer(id_text, 1, std::numeric_limits<std::int64_t>::max());
  std::optional<RunRecord> run = id ? context.store.run(*id) : std::nullopt;
  if (!run) throw ApiError(404, "no run " + id_text);
  return std::move(*run);
}

void register_routes(httplib::Server& server, ServerContext& context) {
  auto router = std::make_shared<Router>(context.options.token);
  add_general_routes(*router, context);
  add_dataset_routes(*router, context);
  add_run_routes(*router, context);
  add_event_routes(*router, context);
  add_sweep_routes(*router, context);
  add_static_routes(*router, context);

  const auto dispatch = [router](const httplib::Request& req, httplib::Response& res) { router->dispatch(req, res); };
  const std::string all = ".*";
  server.Get(all, dispatch);
  server.Post(all, dispatch);
  server.Put(all, dispatch);
  server.Patch(all, dispatch);
  server.Delete(all, dispatch);
  server.Options(all, dispatch);

  server.set_default_headers({{"Content-Security-Policy", kContentSecurityPolicy},
                              {"X-Content-Type-Options", "nosniff"},
                              {"Referrer-Policy", "no-referrer"},
                              {"X-Frame-Options", "DENY"}});
  // Errors httplib answers by itself (a malformed request, a body over the payload limit, …) in our shape.
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    send_error(res, res.status, reason_of(res.status));
    return httplib::Server::HandlerResponse::Handled;
  }));
  server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr error) {
    std::string message = "internal error";
    try {
      if (error) std::rethrow_exception(error);
    } catch (const std::exception& e) {
      message += std::string(": ") + e.what();
    } catch (...) {
    }
    send_error(res, 500, message);
  });
}

}  // namespace wsmoe::server
