#include "server/static_assets.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace wsmoe::server {
namespace fs = std::filesystem;
namespace {

/// The relative file path a URL path names, or nothing when it is refused.
std::optional<std::string> relative_path(const std::string& url_path) {
  if (url_path.empty() || url_path.front() != '/') return std::nullopt;
  if (url_path.find('\0') != std::string::npos || url_path.find('\\') != std::string::npos) return std::nullopt;
  std::string path = url_path.substr(1);
  if (path.empty() || path.back() == '/') path += "index.html";
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string_view segment(path.data() + start, end - start);
    if (segment.empty() || segment == "." || segment == "..") return std::nullopt;
    start = end + 1;
  }
  return path;
}

std::optional<std::string> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

}  // namespace

std::string mime_type(std::string_view path) {
  static const std::map<std::string, std::string, std::less<>> types{
      {".html", "text/html; charset=utf-8"},  {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"}, {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},          {".map", "application/json"},
      {".svg", "image/svg+xml"},              {".png", "image/png"},
      {".jpg", "image/jpeg"},                 {".ico", "image/x-icon"},
      {".woff2", "font/woff2"},               {".txt", "text/plain; charset=utf-8"},
      {".csv", "text/csv; charset=utf-8"},    {".wasm", "application/wasm"}};
  const std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos || path.find('/', dot) != std::string_view::npos) return "application/octet-stream";
  const auto found = types.find(path.substr(dot));
  return found == types.end() ? "application/octet-stream" : found->second;
}

StaticAssets StaticAssets::embedded() {
  StaticAssets assets;
  for (const EmbeddedFile& file : embedded_files()) assets.embedded_.emplace(file.path, &file);
  return assets;
}

StaticAssets StaticAssets::directory(const std::string& root) {
  std::error_code error;
  if (!fs::is_directory(root, error)) throw std::runtime_error("--static-dir " + root + " is not a folder");
  StaticAssets assets;
  assets.root_ = fs::canonical(root).string();
  return assets;
}

std::optional<StaticFile> StaticAssets::find(const std::string& url_path) const {
  const auto relative = relative_path(url_path);
  if (!relative) return std::nullopt;
  if (root_.empty()) {
    const auto found = embedded_.find(*relative);
    if (found == embedded_.end()) return std::nullopt;
    const EmbeddedFile& file = *found->second;
    return StaticFile{std::string(reinterpret_cast<const char*>(file.data), file.size), mime_type(*relative)};
  }
  std::error_code error;
  const fs::path resolved = fs::weakly_canonical(fs::path(root_) / *relative, error);
  if (error) return std::nullopt;
  // Symbolic links inside the folder may not lead out of it.
  const std::string text = resolved.string();
  if (text.size() <= root_.size() || text.compare(0, root_.size(), root_) != 0 || text[root_.size()] != '/')
    return std::nullopt;
  if (!fs::is_regular_file(resolved, error)) return std::nullopt;
  auto content = read_file(resolved);
  if (!content) return std::nullopt;
  return StaticFile{std::move(*content), mime_type(*relative)};
}

std::string StaticAssets::describe() const {
  if (!root_.empty()) return "files of " + root_;
  return embedded_.empty() ? "no embedded dashboard (built without frontend/)"
                           : std::to_string(embedded_.size()) + " embedded files";
}

}  // namespace wsmoe::server
