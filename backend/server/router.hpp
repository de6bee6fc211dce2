#pragma once
/// Dispatches requests by method and path pattern and applies the rules every
/// route shares (docs/api.md):
/// - with a token set, every /api path but the open routes (/api/health) needs
///   `Authorization: Bearer <token>` (compared in constant time; never read from the URL): 401;
/// - a path no route knows: 404; a known path with another method: 405 with `Allow`;
/// - exceptions become JSON errors: ApiError its status; every FieldError (ConfigError, SweepError,
///   CsvError, ModelFormatError) 400 naming its field, a CsvError its line and column too;
///   QueueFull 429; anything else 500 (a bug).
#include <functional>
#include <regex>
#include <string>
#include <vector>

#include "server/httplib_include.hpp"

namespace wsmoe::server {

class Router {
 public:
  /// The pattern's capture groups.
  using Captures = std::vector<std::string>;
  using Handler = std::function<void(const httplib::Request&, httplib::Response&, const Captures&)>;

  /// `token`: empty for none.
  explicit Router(std::string token) : token_(std::move(token)) {}

  /// Adds a route; `pattern` must match the whole path. `open`: no token needed.
  void add(const std::string& method, const std::string& pattern, Handler handler, bool open = false);
  /// Answers a request.
  void dispatch(const httplib::Request& req, httplib::Response& res) const;

 private:
  struct Route {
    std::string method;
    std::regex pattern;
    Handler handler;
    bool open;
  };
  [[nodiscard]] bool authorized(const httplib::Request& req) const;

  std::string token_;
  std::vector<Route> routes_;
};

/// Compares in time that depends only on the length of `expected`.
bool constant_time_equal(const std::string& given, const std::string& expected);

}  // namespace wsmoe::server
