// Which URL paths map to which files, and their Content-Types.
#include "web/static_files.h"

#include <gtest/gtest.h>

#include <fstream>

namespace seabed::web {
namespace {

namespace fs = std::filesystem;

// A project root of its own: a viewer with a file and a symlink that leads
// out of it, and robots as a symlink to the shipped ones (allowed: the mount
// is its target).
fs::path make_root() {
  const fs::path root = fs::path(SEABED_BINARY_ROOT) / "tests/web/static_root";
  fs::remove_all(root);
  fs::create_directories(root / "web/viewer/js");
  fs::create_directories(root / "assets");
  std::ofstream(root / "web/viewer/index.html") << "<!doctype html>";
  std::ofstream(root / "web/viewer/js/main.js") << "export {};";
  std::ofstream(root / "secret.txt") << "secret";
  fs::create_symlink(root / "secret.txt", root / "web/viewer/leak.txt");
  fs::create_directory_symlink(root, root / "web/viewer/up");
  fs::create_directory_symlink(fs::path(SEABED_SOURCE_ROOT) / "assets/robots", root / "assets/robots");
  return root;
}

TEST(StaticFiles, ResolvesFilesInsideTheMountsOnly) {
  const fs::path root = make_root();
  const StaticFiles files(root);
  ASSERT_TRUE(files.resolve("/viewer/index.html"));
  EXPECT_EQ(*files.resolve("/viewer/js/main.js"), fs::canonical(root / "web/viewer/js/main.js"));
  EXPECT_TRUE(files.resolve("/robots/biorob_x5/biorob_x5.urdf"));
  EXPECT_FALSE(files.resolve("/viewer/leak.txt"));          // symlink out of the viewer
  EXPECT_FALSE(files.resolve("/viewer/up/secret.txt"));     // through a directory symlink
  EXPECT_FALSE(files.resolve("/viewer/../secret.txt"));
  EXPECT_FALSE(files.resolve("/viewer/js/../../../secret.txt"));
  EXPECT_FALSE(files.resolve("/viewer//etc/passwd"));
  EXPECT_FALSE(files.resolve("/viewer/"));
  EXPECT_FALSE(files.resolve("/viewer/js"));                // a folder, not a file
  EXPECT_FALSE(files.resolve("/secret.txt"));
  EXPECT_FALSE(files.resolve("/vendor/left-pad/index.js"));
  EXPECT_FALSE(files.resolve(std::string("/viewer/index.html\0x", 20)));
}

TEST(StaticFiles, NamesTheTypesBrowsersNeed) {
  EXPECT_EQ(mime_type("a/main.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("a/three.module.MJS"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("r.urdf"), "application/xml");
  EXPECT_EQ(mime_type("m.obj"), "text/plain; charset=utf-8");
  EXPECT_EQ(mime_type("p.json"), "application/json");
  EXPECT_EQ(mime_type("s.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mime_type("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mime_type("i.png"), "image/png");
  EXPECT_EQ(mime_type("i.svg"), "image/svg+xml");
  EXPECT_EQ(mime_type("m.stl"), "model/stl");
  EXPECT_EQ(mime_type("noext"), "application/octet-stream");
}

}  // namespace
}  // namespace seabed::web
