#include "server/router.hpp"

#include <algorithm>
#include <cctype>
#include <iostream>

#include "experiment/dataset.hpp"
#include "experiment/field_error.hpp"
#include "server/executor.hpp"
#include "server/http_util.hpp"

namespace wsmoe::server {
namespace {

bool is_api_path(const std::string& path) { return path == "/api" || path.starts_with("/api/"); }

/// The token of "Bearer <token>" (scheme case-insensitive); empty otherwise.
std::string bearer_token(const httplib::Request& req) {
  const std::string header = req.get_header_value("Authorization");
  constexpr std::string_view scheme = "bearer ";
  if (header.size() <= scheme.size()) return {};
  for (std::size_t i = 0; i < scheme.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(header[i])) != scheme[i]) return {};
  std::string token = header.substr(scheme.size());
  while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.pop_back();
  return token;
}

/// Bad input as a 400 {"error", "field"} (field null for the document as a whole), with a CSV's
/// "line" and "column".
void send_field_error(httplib::Response& res, const FieldError& error) {
  const auto field = error.field().empty() ? std::nullopt : std::optional<std::string>(error.field());
  nlohmann::json body = error_body(error.what(), field);
  if (const auto* csv = dynamic_cast<const CsvError*>(&error)) {
    body["line"] = csv->line();
    body["column"] = csv->column();
  }
  send_json(res, 400, body);
}

}  // namespace

bool constant_time_equal(const std::string& given, const std::string& expected) {
  unsigned char difference = given.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto g = static_cast<unsigned char>(i < given.size() ? given[i] : 0);
    difference |= static_cast<unsigned char>(g ^ static_cast<unsigned char>(expected[i]));
  }
  return difference == 0;
}

void Router::add(const std::string& method, const std::string& pattern, Handler handler, bool open) {
  routes_.push_back({method, std::regex(pattern), std::move(handler), open});
}

bool Router::authorized(const httplib::Request& req) const {
  return token_.empty() || constant_time_equal(bearer_token(req), token_);
}

void Router::dispatch(const httplib::Request& req, httplib::Response& res) const {
  const std::string method = req.method == "HEAD" ? "GET" : req.method;
  const Route* found = nullptr;
  std::smatch match;
  std::vector<std::string> allowed;
  bool open = false;
  for (const Route& route : routes_) {
    std::smatch candidate;
    if (!std::regex_match(req.path, candidate, route.pattern)) continue;
    open = open || route.open;
    if (std::find(allowed.begin(), allowed.end(), route.method) == allowed.end()) allowed.push_back(route.method);
    if (found == nullptr && route.method == method) {
      found = &route;
      match = candidate;
    }
  }
  if (is_api_path(req.path) && !open && !authorized(req)) {
    res.set_header("WWW-Authenticate", "Bearer");
    send_error(res, 401, "missing or wrong token: send 'Authorization: Bearer <token>'");
    return;
  }
  if (found == nullptr) {
    if (allowed.empty()) {
      send_error(res, 404, "no such resource: " + req.path);
    } else {
      std::string allow;
      for (const auto& m : allowed) allow += (allow.empty() ? "" : ", ") + m;
      res.set_header("Allow", allow);
      send_error(res, 405, "method " + req.method + " is not allowed on " + req.path + " (allowed: " + allow + ")");
    }
    return;
  }
  Captures captures;
  for (std::size_t i = 1; i < match.size(); ++i) captures.push_back(match[i].str());
  try {
    found->handler(req, res, captures);
  } catch (const ApiError& e) {
    send_error(res, e.status(), e.what(), e.field());
  } catch (const FieldError& e) {
    send_field_error(res, e);
  } catch (const QueueFull& e) {
    send_error(res, 429, e.what());
  } catch (const std::exception& e) {
    std::cerr << "wsmoe serve: " << req.method << " " << req.path << ": internal error: " << e.what() << "\n";
    send_error(res, 500, std::string("internal error: ") + e.what());
  }
}

}  // namespace wsmoe::server
