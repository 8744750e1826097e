#include "web/static_files.h"

#include <algorithm>
#include <map>
#include <system_error>

namespace seabed::web {
namespace fs = std::filesystem;
namespace {

fs::path canonical_or_plain(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : c;
}

// True when `inside` is `folder` or below it (both canonical).
bool is_within(const fs::path& folder, const fs::path& inside) {
  auto f = folder.begin();
  auto i = inside.begin();
  for (; f != folder.end(); ++f, ++i) {
    if (i == inside.end() || *f != *i) return false;
  }
  return true;
}

}  // namespace

StaticFiles::StaticFiles(const fs::path& root) {
  viewer_ = canonical_or_plain(root / "web" / "viewer");
  mounts_.push_back({"/viewer/", viewer_});
  for (const char* package : {"three", "urdf-loader", "lil-gui", "uplot"})
    mounts_.push_back({std::string("/vendor/") + package + "/",
                       canonical_or_plain(root / "web" / "node_modules" / package)});
  mounts_.push_back({"/robots/", canonical_or_plain(root / "assets" / "robots")});
}

std::optional<fs::path> StaticFiles::resolve(const std::string& url_path) const {
  if (url_path.find('\0') != std::string::npos) return std::nullopt;
  for (const StaticMount& mount : mounts_) {
    if (url_path.rfind(mount.url_prefix, 0) != 0) continue;
    const std::string rest = url_path.substr(mount.url_prefix.size());
    if (rest.empty()) return std::nullopt;
    const fs::path relative(rest);
    if (relative.is_absolute()) return std::nullopt;
    // Refuse ".." outright (it never names a file of the mount), then check
    // where symlinks lead.
    for (const fs::path& part : relative)
      if (part == "..") return std::nullopt;
    const fs::path candidate = canonical_or_plain(mount.folder / relative);
    if (!is_within(mount.folder, candidate)) return std::nullopt;
    std::error_code ec;
    if (!fs::is_regular_file(candidate, ec)) return std::nullopt;
    return candidate;
  }
  return std::nullopt;
}

std::string mime_type(const fs::path& file) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".cjs", "text/javascript; charset=utf-8"},
      {".map", "application/json"},
      {".json", "application/json"},
      {".css", "text/css; charset=utf-8"},
      {".urdf", "application/xml"},
      {".xml", "application/xml"},
      {".xacro", "application/xml"},
      {".dae", "model/vnd.collada+xml"},
      {".obj", "text/plain; charset=utf-8"},
      {".mtl", "text/plain; charset=utf-8"},
      {".md", "text/plain; charset=utf-8"},
      {".txt", "text/plain; charset=utf-8"},
      {".csv", "text/csv; charset=utf-8"},
      {".stl", "model/stl"},
      {".glb", "model/gltf-binary"},
      {".gltf", "model/gltf+json"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".gif", "image/gif"},
      {".svg", "image/svg+xml"},
      {".ico", "image/x-icon"},
      {".wasm", "application/wasm"},
      {".woff2", "font/woff2"},
  };
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const auto it = types.find(ext);
  return it == types.end() ? "application/octet-stream" : it->second;
}

}  // namespace seabed::web
