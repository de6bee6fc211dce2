#include "server/http_util.hpp"

#include <charconv>

namespace wsmoe::server {

nlohmann::json error_body(const std::string& message, const std::optional<std::string>& field) {
  return {{"error", message}, {"field", field ? nlohmann::json(*field) : nlohmann::json(nullptr)}};
}

void send_json(httplib::Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message,
                const std::optional<std::string>& field) {
  send_json(res, status, error_body(message, field));
}

std::optional<std::int64_t> parse_integer(const std::string& text, std::int64_t min, std::int64_t max) {
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (text.empty() || result.ec != std::errc() || result.ptr != end || value < min || value > max)
    return std::nullopt;
  return value;
}

std::optional<std::int64_t> optional_query_integer(const httplib::Request& req, const std::string& name,
                                                   std::int64_t min, std::int64_t max) {
  if (!req.has_param(name)) return std::nullopt;
  const std::string text = req.get_param_value(name);
  if (auto value = parse_integer(text, min, max)) return value;
  throw ApiError(400,
                 name + " must be an integer from " + std::to_string(min) + " to " + std::to_string(max) + " (got '" +
                     text.substr(0, 40) + "')",
                 name);
}

std::int64_t query_integer(const httplib::Request& req, const std::string& name, std::int64_t fallback,
                           std::int64_t min, std::int64_t max) {
  return optional_query_integer(req, name, min, max).value_or(fallback);
}

namespace {

template <class Json>
Json parse_body(const httplib::Request& req, std::size_t max_bytes) {
  if (req.body.size() > max_bytes)
    throw ApiError(413, "the request body is over the limit of " + std::to_string(max_bytes) + " bytes", "body");
  Json document;
  try {
    document = Json::parse(req.body);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for a number such as 1e999
    throw ApiError(400, std::string("the body is not valid JSON: ") + e.what(), "body");
  }
  if (!document.is_object()) throw ApiError(400, "the body must be a JSON object", "body");
  return document;
}

}  // namespace

nlohmann::json json_body(const httplib::Request& req, std::size_t max_bytes) {
  return parse_body<nlohmann::json>(req, max_bytes);
}

nlohmann::ordered_json ordered_json_body(const httplib::Request& req, std::size_t max_bytes) {
  return parse_body<nlohmann::ordered_json>(req, max_bytes);
}

}  // namespace wsmoe::server
