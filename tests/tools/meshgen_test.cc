// The mesh generator (tools/meshgen.cc), run as the built binary into a
// folder of its own, its OBJ text read here line by line (not through
// assimp): the five files, every named part a closed shell of its own wound
// outwards with the vertex and triangle counts of a box or a 24-gon prism,
// no "-0.000000", indices in range, and its refusals. tests/engine/
// mesh_loader_test.cc checks the committed copies (bounds and volumes through
// the loader) and that they equal what the generator writes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "description/user_file.h"
#include "tests/support/closed_shell.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

const std::filesystem::path kMeshgen = std::filesystem::path(SEABED_BINARY_ROOT) / "tools/seabed_meshgen";

struct Part {
  std::string name;
  std::vector<std::array<int, 3>> triangles;  // 0-based into the file's vertices
};

struct ObjFile {
  std::vector<std::string> comments;
  std::vector<Eigen::Vector3d> vertices_m;
  std::vector<Part> parts;
  std::vector<std::string> bad_lines;  // neither a comment, a vertex, an object nor a triangle
};

ObjFile parse_obj(const std::filesystem::path& path) {
  ObjFile obj;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "#") {
      obj.comments.push_back(line);
    } else if (tag == "v") {
      Eigen::Vector3d p;
      if (fields >> p.x() >> p.y() >> p.z()) obj.vertices_m.push_back(p);
      else obj.bad_lines.push_back(line);
    } else if (tag == "o") {
      std::string name;
      fields >> name;
      obj.parts.push_back({name, {}});
    } else if (tag == "f" && !obj.parts.empty()) {
      std::array<int, 3> t{};
      std::string rest;
      if (fields >> t[0] >> t[1] >> t[2] && !(fields >> rest)) {
        for (int& i : t) --i;
        obj.parts.back().triangles.push_back(t);
      } else {
        obj.bad_lines.push_back(line);
      }
    } else {
      obj.bad_lines.push_back(line);
    }
  }
  return obj;
}

// The vertices a part's triangles use.
std::vector<int> used_vertices(const Part& part) {
  std::map<int, bool> used;
  for (const auto& t : part.triangles)
    for (int i : t) used[i] = true;
  std::vector<int> out;
  for (const auto& [i, _] : used) out.push_back(i);
  return out;
}

// The signed volume (divergence theorem): positive when wound outwards.
double signed_volume_m3(const ObjFile& obj, const Part& part) {
  double six_v = 0.0;
  for (const auto& t : part.triangles)
    six_v += obj.vertices_m[t[0]].dot(obj.vertices_m[t[1]].cross(obj.vertices_m[t[2]]));
  return six_v / 6.0;
}

class MeshgenTest : public testing::TestFolder {
 protected:
  MeshgenTest() : TestFolder("seabed_meshgen_test_") {}

  int run_meshgen(const std::string& args) const {
    const std::string command = "'" + kMeshgen.string() + "' " + args + " 2>'" + (dir_ / "stderr.txt").string() + "'";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string stderr_text() const { return read_user_text_file(dir_ / "stderr.txt"); }
};

// The parts of each file and their kind: a box has 8 vertices and 12
// triangles, a prism over the 24-gon 2 + 2 x 24 vertices and 4 x 24 triangles.
const std::map<std::string, std::vector<std::pair<std::string, bool>>>& expected_parts() {
  static const std::map<std::string, std::vector<std::pair<std::string, bool>>> parts = {
      {"base.obj",
       {{"housing", true}, {"motor_1", false}, {"motor_2", false}, {"motor_3", false}, {"motor_4", false},
        {"joint1_bearing", false}}},
      {"link1.obj", {{"column", false}, {"joint2_pulley", false}}},
      {"link2.obj", {{"tube", false}, {"joint2_pulley", false}, {"idler", false}}},
      {"link3.obj", {{"tube", false}, {"joint3_pulley", false}, {"idler", false}}},
      {"link4.obj",
       {{"tube", false}, {"joint4_pulley", false}, {"palm", true}, {"finger_left", true}, {"finger_right", true}}},
  };
  return parts;
}

TEST_F(MeshgenTest, WritesFiveFilesOfClosedOutwardShellsOnePerNamedPart) {
  ASSERT_TRUE(std::filesystem::exists(kMeshgen)) << kMeshgen << " not found: build the target seabed_meshgen";
  const std::filesystem::path out = dir_ / "meshes";
  ASSERT_EQ(run_meshgen("'" + out.string() + "'"), 0) << stderr_text();
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(out)) ++files;
  EXPECT_EQ(files, 5);
  for (const auto& [file, parts] : expected_parts()) {
    SCOPED_TRACE(file);
    const ObjFile obj = parse_obj(out / file);
    EXPECT_TRUE(obj.bad_lines.empty()) << obj.bad_lines.front();
    ASSERT_EQ(obj.comments.size(), 2u);
    EXPECT_EQ(obj.comments[0], "# BioRob X5 " + file.substr(0, file.size() - 4));
    EXPECT_EQ(obj.comments[1], "# Generated by seabed_meshgen; link frame, metres.");
    ASSERT_EQ(obj.parts.size(), parts.size());
    std::size_t vertices = 0;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const Part& part = obj.parts[i];
      SCOPED_TRACE(part.name);
      EXPECT_EQ(part.name, parts[i].first);
      const bool box = parts[i].second;
      for (const auto& t : part.triangles)
        for (int v : t) ASSERT_TRUE(v >= 0 && v < static_cast<int>(obj.vertices_m.size()));
      EXPECT_EQ(part.triangles.size(), box ? 12u : 96u);
      // Each part has vertices of its own, written in the order of the parts.
      const std::vector<int> used = used_vertices(part);
      EXPECT_EQ(used.size(), box ? 8u : 50u);
      EXPECT_EQ(used.front(), static_cast<int>(vertices));
      EXPECT_EQ(used.back(), static_cast<int>(vertices + used.size() - 1));
      vertices += used.size();
      EXPECT_EQ(testing::open_or_misoriented_edges(part.triangles), 0);
      EXPECT_GT(signed_volume_m3(obj, part), 0.0);
    }
    EXPECT_EQ(vertices, obj.vertices_m.size());
  }
}

TEST_F(MeshgenTest, CoordinatesArePrintedToTheMicrometreWithoutNegativeZero) {
  ASSERT_TRUE(std::filesystem::exists(kMeshgen)) << kMeshgen << " not found: build the target seabed_meshgen";
  const std::filesystem::path out = dir_ / "meshes";
  ASSERT_EQ(run_meshgen("'" + out.string() + "'"), 0) << stderr_text();
  for (const auto& [file, parts] : expected_parts()) {
    SCOPED_TRACE(file);
    std::ifstream in(out / file);
    std::string line;
    int vertex_lines = 0;
    while (std::getline(in, line)) {
      if (line.rfind("v ", 0) != 0) continue;
      ++vertex_lines;
      EXPECT_EQ(line.find("-0.000000"), std::string::npos) << line;
      std::istringstream fields(line.substr(2));
      std::string x;
      while (fields >> x) EXPECT_EQ(x.size() - x.find('.') - 1, 6u) << line;  // six decimals
    }
    EXPECT_GT(vertex_lines, 0);
  }
}

TEST_F(MeshgenTest, TwoRunsWriteTheSameBytes) {
  ASSERT_TRUE(std::filesystem::exists(kMeshgen)) << kMeshgen << " not found: build the target seabed_meshgen";
  ASSERT_EQ(run_meshgen("'" + (dir_ / "a").string() + "'"), 0) << stderr_text();
  ASSERT_EQ(run_meshgen("'" + (dir_ / "b").string() + "'"), 0) << stderr_text();
  for (const auto& [file, parts] : expected_parts()) {
    const std::string a = read_user_text_file(dir_ / "a" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, read_user_text_file(dir_ / "b" / file)) << file;
  }
}

TEST_F(MeshgenTest, RefusesAMissingOrExtraArgumentAndAFolderItCannotCreate) {
  ASSERT_TRUE(std::filesystem::exists(kMeshgen)) << kMeshgen << " not found: build the target seabed_meshgen";
  EXPECT_EQ(run_meshgen(""), 2);
  EXPECT_EQ(stderr_text(), "usage: seabed_meshgen OUT_DIR\n");
  EXPECT_EQ(run_meshgen("a b"), 2);
  EXPECT_EQ(stderr_text(), "usage: seabed_meshgen OUT_DIR\n");
  // A file where the folder should be.
  std::ofstream(dir_ / "file") << "x";
  EXPECT_EQ(run_meshgen("'" + (dir_ / "file" / "meshes").string() + "'"), 2);
  EXPECT_EQ(stderr_text().rfind("seabed_meshgen: cannot create " + (dir_ / "file" / "meshes").string() + ": ", 0), 0u)
      << stderr_text();
}

}  // namespace
}  // namespace seabed
