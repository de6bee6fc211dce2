#pragma once
/// The dashboard's static files: the ones embedded in the binary at build time
/// (every file under frontend/ but node_modules/ and tests/, turned into a
/// generated table by backend/server/embed_assets.cmake), or a folder on disk
/// (`wsmoe serve --static-dir DIR`). A URL path never reaches outside the root:
/// "." and ".." segments, backslashes and NUL are refused, and a file on disk
/// must resolve (symbolic links followed) inside the folder.
#include <cstddef>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace wsmoe::server {

/// One embedded file (generated table).
struct EmbeddedFile {
  const char* path;  ///< relative to frontend/, with '/' separators
  const unsigned char* data;
  std::size_t size;
};
/// Every embedded file; empty when the build had no frontend/.
std::span<const EmbeddedFile> embedded_files();

struct StaticFile {
  std::string content;
  std::string mime;
};

/// The Content-Type for a file name, by extension (application/octet-stream when unknown).
std::string mime_type(std::string_view path);

class StaticAssets {
 public:
  /// The files embedded in the binary.
  static StaticAssets embedded();
  /// The files of a folder; throws std::runtime_error unless it is one.
  static StaticAssets directory(const std::string& root);

  /// The file for a URL path ("/" and folders: their index.html); nothing when absent or refused.
  [[nodiscard]] std::optional<StaticFile> find(const std::string& url_path) const;
  /// Where the files come from, for the start-up message.
  [[nodiscard]] std::string describe() const;

 private:
  StaticAssets() = default;
  std::string root_;  ///< a folder; empty: the embedded table
  std::map<std::string, const EmbeddedFile*, std::less<>> embedded_;
};

}  // namespace wsmoe::server
