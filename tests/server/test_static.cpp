// The dashboard's files: embedded, or from --static-dir; never outside the
// root; a Content-Security-Policy without inline scripts.
#include <fstream>

#include "server/routes.hpp"
#include "server/static_assets.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

namespace {

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace

TEST_CASE("--static-dir serves that folder and nothing outside it") {
  TempDir dir;
  TempDir site;
  write(site.path() / "www" / "index.html", "<!doctype html><title>t</title>");
  write(site.path() / "www" / "js" / "app.js", "export const x = 1;\n");
  write(site.path() / "secret.txt", "do not serve");
  fs::create_symlink(site.path() / "secret.txt", site.path() / "www" / "link.txt");
  auto options = test_options(dir.str());
  options.static_dir = (site.path() / "www").string();
  TestServer server(options);
  httplib::Client client = server.client();

  const auto index = client.Get("/");
  REQUIRE(index);
  CHECK(index->status == 200);
  CHECK(index->body == "<!doctype html><title>t</title>");
  CHECK(index->get_header_value("Content-Type") == "text/html; charset=utf-8");
  const std::string csp = index->get_header_value("Content-Security-Policy");
  CHECK(csp.find("default-src 'self'") != std::string::npos);
  CHECK(csp.find("unsafe-inline") == std::string::npos);
  CHECK(index->get_header_value("X-Content-Type-Options") == "nosniff");
  CHECK(client.Get("/index.html")->body == index->body);

  const auto script = client.Get("/js/app.js");
  CHECK(script->status == 200);
  CHECK(script->get_header_value("Content-Type") == "text/javascript; charset=utf-8");

  for (const std::string path : {"/../secret.txt", "/js/../../secret.txt", "/%2e%2e/secret.txt", "/link.txt",
                                 "/js/..%2f..%2fsecret.txt", "/nothing.js", "/js/"}) {
    CAPTURE(path);
    const auto refused = client.Get(path);
    REQUIRE(refused);
    CHECK(refused->status == 404);
    CHECK(refused->body.find("do not serve") == std::string::npos);
    CHECK(json::parse(refused->body).contains("error"));
  }
  // API errors carry the policy too; no CORS unless asked for.
  const auto api = client.Get("/api/health");
  CHECK(api->get_header_value("Content-Security-Policy") == wsmoe::server::kContentSecurityPolicy);
  CHECK(!api->has_header("Access-Control-Allow-Origin"));
}

TEST_CASE("the embedded dashboard") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const auto index = client.Get("/");
  REQUIRE(index);
  if (wsmoe::server::embedded_files().empty()) {
    CHECK(index->status == 404);
    CHECK(json::parse(index->body).contains("error"));
  } else {
    CHECK(index->status == 200);
    CHECK(index->get_header_value("Content-Type") == "text/html; charset=utf-8");
    // Development files are not embedded.
    for (const auto& file : wsmoe::server::embedded_files()) {
      const std::string path = file.path;
      CHECK(!path.starts_with("node_modules/"));
      CHECK(!path.starts_with("tests/"));
      CHECK(!path.starts_with("test/"));
      CHECK(path != "package.json");
    }
  }
}

TEST_CASE("MIME types") {
  using wsmoe::server::mime_type;
  CHECK(mime_type("a/b.css") == "text/css; charset=utf-8");
  CHECK(mime_type("x.svg") == "image/svg+xml");
  CHECK(mime_type("x.mjs") == "text/javascript; charset=utf-8");
  CHECK(mime_type("noext") == "application/octet-stream");
  CHECK(mime_type("dir.d/noext") == "application/octet-stream");
}
