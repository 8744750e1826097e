#pragma once
// The static files `seabed serve` hands out (docs/protocol.md, HTTP): only
// from web/viewer/, four browser packages in web/node_modules/ and
// assets/robots/. A request path maps to a file only when, after resolving
// "..", "." and symlinks (weakly_canonical), it still lies inside its mount's
// folder; everything else is not found.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace seabed::web {

struct StaticMount {
  std::string url_prefix;          // "/viewer/", "/vendor/three/", "/robots/"
  std::filesystem::path folder;    // canonical
};

class StaticFiles {
 public:
  // The mounts under the project root: web/viewer, web/node_modules/{three,
  // urdf-loader, lil-gui, uplot}, assets/robots. Missing folders are kept
  // (their files are simply not found).
  explicit StaticFiles(const std::filesystem::path& root);

  // The file for a URL path (already percent-decoded), or nothing.
  std::optional<std::filesystem::path> resolve(const std::string& url_path) const;
  const std::filesystem::path& viewer_folder() const { return viewer_; }
  const std::vector<StaticMount>& mounts() const { return mounts_; }

 private:
  std::vector<StaticMount> mounts_;
  std::filesystem::path viewer_;
};

// The Content-Type for a file name: text/javascript for .js and .mjs (ES
// modules need a JavaScript type), application/json, application/xml for
// .urdf and .xml, text/plain for .obj, .mtl and .md, text/css, text/html,
// image/png, image/svg+xml, model/stl, model/gltf-binary, ...;
// application/octet-stream otherwise.
std::string mime_type(const std::filesystem::path& file);

}  // namespace seabed::web
