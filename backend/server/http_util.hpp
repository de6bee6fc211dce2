#pragma once
/// HTTP plumbing shared by the routes: JSON responses, the error shape of
/// docs/api.md ({"error": message, "field": path or null}) and checked reading
/// of query parameters and JSON bodies.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "server/httplib_include.hpp"

namespace wsmoe::server {

/// An error answer: its HTTP status, message and the field it concerns (a config path,
/// a query parameter, "body"…), or none.
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, const std::string& message, std::optional<std::string> field = std::nullopt)
      : std::runtime_error(message), status_(status), field_(std::move(field)) {}
  [[nodiscard]] int status() const { return status_; }
  [[nodiscard]] const std::optional<std::string>& field() const { return field_; }

 private:
  int status_;
  std::optional<std::string> field_;
};

/// {"error": message, "field": field or null}
nlohmann::json error_body(const std::string& message, const std::optional<std::string>& field);

/// Writes `body` as application/json with `status`.
void send_json(httplib::Response& res, int status, const nlohmann::json& body);
void send_error(httplib::Response& res, int status, const std::string& message,
                const std::optional<std::string>& field = std::nullopt);

/// An integer query parameter in [min, max]; `fallback` when absent. ApiError 400 naming it otherwise.
std::int64_t query_integer(const httplib::Request& req, const std::string& name, std::int64_t fallback,
                           std::int64_t min, std::int64_t max);
/// An optional integer query parameter in [min, max].
std::optional<std::int64_t> optional_query_integer(const httplib::Request& req, const std::string& name,
                                                   std::int64_t min, std::int64_t max);
/// Parses a decimal integer in [min, max] (all of `text`); nothing otherwise.
std::optional<std::int64_t> parse_integer(const std::string& text, std::int64_t min, std::int64_t max);

/// The request body as JSON (must be an object); ApiError 413 over `max_bytes`, 400 when not JSON.
nlohmann::json json_body(const httplib::Request& req, std::size_t max_bytes);
/// The same, keeping the order of the keys (a sweep's grid varies its keys in the order given).
nlohmann::ordered_json ordered_json_body(const httplib::Request& req, std::size_t max_bytes);

}  // namespace wsmoe::server
