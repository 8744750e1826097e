#include "engine/mesh_loader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "description/input_error.h"
#include "tests/support/closed_shell.h"
#include "tests/support/test_folder.h"

namespace seabed {
namespace {

const std::filesystem::path kMeshDir =
    std::filesystem::path(SEABED_SOURCE_ROOT) / "assets/robots/biorob_x5/meshes";
const std::filesystem::path kMeshgen =
    std::filesystem::path(SEABED_BINARY_ROOT) / "tools/seabed_meshgen";

// The committed files print coordinates with "%.6f" (rounding error <= 5e-7 m)
// and assimp stores them as float (a further <= 3e-8 m at |x| < 0.5 m).
constexpr double kBoundsTolerance_m = 1e-6;

// Volume of the prism over the regular n-gon inscribed in a circle of radius
// r: n triangles of area r^2 sin(2 pi / n) / 2, times the length.
double inscribed_prism_volume_m3(double radius_m, double length_m, int segments = 24) {
  return 0.5 * segments * radius_m * radius_m * std::sin(2.0 * std::numbers::pi / segments) *
         length_m;
}

double box_volume_m3(double x_m, double y_m, double z_m) { return x_m * y_m * z_m; }

// The shipped meshes: their extreme coordinates (and which part sets them) and
// the sum of their parts' volumes, from the part dimensions in the mesh spec.
struct ShippedMesh {
  std::string file;
  Eigen::Vector3d min_m;
  Eigen::Vector3d max_m;
  double parts_volume_m3;
};

std::vector<ShippedMesh> shipped_meshes() {
  return {
      // Housing 0.20 x 0.20 x 0.06 on z = 0; motor caps and bearing reach z = 0.08.
      {"base.obj", {-0.1, -0.1, 0.0}, {0.1, 0.1, 0.08},
       box_volume_m3(0.20, 0.20, 0.06) + 4 * inscribed_prism_volume_m3(0.025, 0.02) +
           inscribed_prism_volume_m3(0.035, 0.02)},
      // Pulley r 0.045 in x and z (0.28 +- 0.045), tube r 0.03 in y, tube from z = 0.
      {"link1.obj", {-0.045, -0.03, 0.0}, {0.045, 0.03, 0.325},
       inscribed_prism_volume_m3(0.03, 0.26) + inscribed_prism_volume_m3(0.045, 0.04)},
      // Pulley r 0.045 in x and below the origin, tube r 0.02 in y, idler to 0.31 + 0.022.
      {"link2.obj", {-0.045, -0.02, -0.045}, {0.045, 0.02, 0.332},
       inscribed_prism_volume_m3(0.02, 0.245) + inscribed_prism_volume_m3(0.045, 0.03) +
           inscribed_prism_volume_m3(0.022, 0.03)},
      // Pulley r 0.035 in x and below the origin, tube r 0.016 in y, idler to 0.31 + 0.018.
      {"link3.obj", {-0.035, -0.016, -0.035}, {0.035, 0.016, 0.328},
       inscribed_prism_volume_m3(0.016, 0.255) + inscribed_prism_volume_m3(0.035, 0.025) +
           inscribed_prism_volume_m3(0.018, 0.025)},
      // Pulley and palm/fingers x +-0.025, palm y +-0.03, pulley below the
      // origin, fingertips at z = 0.17.
      {"link4.obj", {-0.025, -0.03, -0.025}, {0.025, 0.03, 0.17},
       inscribed_prism_volume_m3(0.014, 0.105) + inscribed_prism_volume_m3(0.025, 0.02) +
           box_volume_m3(0.05, 0.06, 0.015) + 2 * box_volume_m3(0.01, 0.05, 0.04)},
  };
}

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class MeshLoaderTest : public testing::TestFolder {
 protected:
  MeshLoaderTest() : TestFolder("seabed_mesh_loader_test_") {}

  std::filesystem::path write(const std::string& name, const std::string& contents) const {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << contents;
    return path;
  }
};

constexpr char kUnitCubeObj[] =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n";

TEST_F(MeshLoaderTest, LoadsEveryShippedMeshWithTheBoundsOfItsParts) {
  for (const ShippedMesh& expected : shipped_meshes()) {
    SCOPED_TRACE(expected.file);
    const TriangleMesh mesh = load_triangle_mesh(kMeshDir / expected.file);
    const Eigen::AlignedBox3d bounds = mesh.bounds();
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(bounds.min()[i], expected.min_m[i], kBoundsTolerance_m) << "axis " << i;
      EXPECT_NEAR(bounds.max()[i], expected.max_m[i], kBoundsTolerance_m) << "axis " << i;
    }
  }
}

// Every directed edge of a closed, consistently wound surface is met exactly
// once in each direction; a positive volume then means outward winding. The
// volume equals the parts' analytic volumes to within surface area (< 0.2 m^2
// for each mesh) times the coordinate error (< 1e-6 m, see kBoundsTolerance_m).
TEST_F(MeshLoaderTest, ShippedMeshesAreClosedShellsWoundOutwards) {
  constexpr double kVolumeTolerance_m3 = 0.2 * 1e-6;
  for (const ShippedMesh& expected : shipped_meshes()) {
    SCOPED_TRACE(expected.file);
    const TriangleMesh mesh = load_triangle_mesh(kMeshDir / expected.file);
    EXPECT_EQ(testing::open_or_misoriented_edges(mesh.triangles), 0);
    EXPECT_NEAR(mesh.volume_m3(), expected.parts_volume_m3, kVolumeTolerance_m3);
  }
}

TEST_F(MeshLoaderTest, CommittedMeshesAreExactlyWhatTheGeneratorWrites) {
  ASSERT_TRUE(std::filesystem::exists(kMeshgen))
      << kMeshgen << " not found: build the target seabed_meshgen";
  const std::filesystem::path out = dir_ / "generated";
  const std::string command = "'" + kMeshgen.string() + "' '" + out.string() + "'";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  for (const ShippedMesh& shipped : shipped_meshes()) {
    SCOPED_TRACE(shipped.file);
    ASSERT_TRUE(std::filesystem::exists(out / shipped.file));
    EXPECT_TRUE(read_bytes(out / shipped.file) == read_bytes(kMeshDir / shipped.file))
        << "regenerate with: seabed_meshgen " << kMeshDir;
  }
  int generated_files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(out))
    ++generated_files;
  EXPECT_EQ(generated_files, static_cast<int>(shipped_meshes().size()));
}

TEST_F(MeshLoaderTest, UnitCubeHasUnitVolumeAndScaleMultipliesIt) {
  const std::filesystem::path path = write("cube.obj", kUnitCubeObj);
  // 0 and 1 are exact in float and double: the sums are exact.
  const TriangleMesh cube = load_triangle_mesh(path);
  EXPECT_EQ(cube.triangles.size(), 12u);
  EXPECT_EQ(cube.vertices_m.size(), 8u);
  EXPECT_DOUBLE_EQ(cube.volume_m3(), 1.0);
  EXPECT_TRUE(cube.bounds().isApprox(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(),
                                                         Eigen::Vector3d::Ones())));

  const TriangleMesh scaled = load_triangle_mesh(path, Eigen::Vector3d(2.0, 3.0, 4.0));
  EXPECT_DOUBLE_EQ(scaled.volume_m3(), 24.0);
  EXPECT_EQ(scaled.bounds().max(), Eigen::Vector3d(2.0, 3.0, 4.0));

  // A mirroring scale turns the cube inside out unless the loader re-winds it.
  const TriangleMesh mirrored = load_triangle_mesh(path, Eigen::Vector3d(-1.0, 1.0, 1.0));
  EXPECT_DOUBLE_EQ(mirrored.volume_m3(), 1.0);
  EXPECT_EQ(mirrored.bounds().min(), Eigen::Vector3d(-1.0, 0.0, 0.0));
}

// Assimp stores positions as float (ai_real): each coordinate of the unit
// cylinder is off by up to 6e-8 m, which moves the volume by at most the
// surface area (4 pi m^2) times that, < 1e-6 m^3. The true cylinder (pi m^3)
// differs from the 24-gon prism by 0.036 m^3.
TEST_F(MeshLoaderTest, CylinderVolumeIsThatOfTheInscribedPolygonPrism) {
  constexpr int kSegments = 24;
  std::ostringstream obj;
  char line[128];
  for (int k = 0; k < kSegments; ++k) {
    const double angle_rad = 2.0 * std::numbers::pi * k / kSegments;
    for (double z_m : {0.0, 1.0}) {
      std::snprintf(line, sizeof(line), "v %.17g %.17g %.17g\n", std::cos(angle_rad),
                    std::sin(angle_rad), z_m);
      obj << line;
    }
  }
  // Vertex 2k+1 is on the bottom ring, 2k+2 on the top; the caps as n-gons
  // exercise aiProcess_Triangulate.
  obj << "f";
  for (int k = kSegments - 1; k >= 0; --k) obj << ' ' << 2 * k + 1;
  obj << "\nf";
  for (int k = 0; k < kSegments; ++k) obj << ' ' << 2 * k + 2;
  obj << '\n';
  for (int k = 0; k < kSegments; ++k) {
    const int n = (k + 1) % kSegments;
    obj << "f " << 2 * k + 1 << ' ' << 2 * n + 1 << ' ' << 2 * n + 2 << ' ' << 2 * k + 2 << '\n';
  }
  const TriangleMesh mesh = load_triangle_mesh(write("cylinder.obj", obj.str()));
  EXPECT_EQ(mesh.vertices_m.size(), 2u * kSegments);
  EXPECT_EQ(mesh.triangles.size(), 2u * (kSegments - 2) + 2u * kSegments);
  EXPECT_NEAR(mesh.volume_m3(), inscribed_prism_volume_m3(1.0, 1.0, kSegments), 1e-6);
}

TEST_F(MeshLoaderTest, ReadsAsciiStlAsOneConnectedSurface) {
  const std::filesystem::path path = write("tetrahedron.stl",
                                           "solid tetrahedron\n"
                                           "facet normal 0 0 -1\n outer loop\n"
                                           "  vertex 0 0 0\n  vertex 0 1 0\n  vertex 1 0 0\n"
                                           " endloop\nendfacet\n"
                                           "facet normal 0 -1 0\n outer loop\n"
                                           "  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 0 1\n"
                                           " endloop\nendfacet\n"
                                           "facet normal -1 0 0\n outer loop\n"
                                           "  vertex 0 0 0\n  vertex 0 0 1\n  vertex 0 1 0\n"
                                           " endloop\nendfacet\n"
                                           "facet normal 0.57735 0.57735 0.57735\n outer loop\n"
                                           "  vertex 1 0 0\n  vertex 0 1 0\n  vertex 0 0 1\n"
                                           " endloop\nendfacet\n"
                                           "endsolid tetrahedron\n");
  const TriangleMesh mesh = load_triangle_mesh(path);
  EXPECT_EQ(mesh.triangles.size(), 4u);
  // STL repeats each corner per facet with the facet's normal; the loader
  // drops normals so that the corners join.
  EXPECT_EQ(mesh.vertices_m.size(), 4u);
  EXPECT_DOUBLE_EQ(mesh.volume_m3(), 1.0 / 6.0);
}

TEST_F(MeshLoaderTest, JoinsObjVerticesThatOnlyDifferInTheirNormals) {
  const std::filesystem::path path =
      write("cube_with_normals.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
            "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n"
            "f 1//1 4//1 3//1 2//1\nf 5//2 6//2 7//2 8//2\nf 1//3 2//3 6//3 5//3\n"
            "f 4//4 8//4 7//4 3//4\nf 1//5 5//5 8//5 4//5\nf 2//6 3//6 7//6 6//6\n");
  const TriangleMesh mesh = load_triangle_mesh(path);
  EXPECT_EQ(mesh.vertices_m.size(), 8u);
  EXPECT_DOUBLE_EQ(mesh.volume_m3(), 1.0);
}

// glTF is the one text format here with a node hierarchy: a parent node
// translating by (1, 2, 3) above a child scaling by (-2, 1, 1) must map
// x in [0, 1] to [-1, 1] (applied the other way round it would be [-4, -2]),
// and the mirror must not turn the tetrahedron inside out.
TEST_F(MeshLoaderTest, AppliesNodeTransformsParentAfterChild) {
  const float corners[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};  // outward
  std::string buffer;
  for (const auto& face : faces)
    for (int corner : face)
      buffer.append(reinterpret_cast<const char*>(corners[corner]), sizeof(corners[corner]));
  write("tetrahedron.bin", buffer);
  const std::filesystem::path path = write(
      "tetrahedron.gltf",
      R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
          "nodes": [{"translation": [1, 2, 3], "children": [1]},
                    {"scale": [-2, 1, 1], "mesh": 0}],
          "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
          "buffers": [{"uri": "tetrahedron.bin", "byteLength": 144}],
          "bufferViews": [{"buffer": 0, "byteLength": 144}],
          "accessors": [{"bufferView": 0, "componentType": 5126, "count": 12,
                         "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]}]})");
  const TriangleMesh mesh = load_triangle_mesh(path);
  EXPECT_EQ(mesh.triangles.size(), 4u);
  EXPECT_EQ(mesh.bounds().min(), Eigen::Vector3d(-1.0, 2.0, 3.0));
  EXPECT_EQ(mesh.bounds().max(), Eigen::Vector3d(1.0, 3.0, 4.0));
  EXPECT_DOUBLE_EQ(mesh.volume_m3(), 2.0 / 6.0);
}

void expect_input_error_naming(const std::filesystem::path& path) {
  try {
    load_triangle_mesh(path);
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST_F(MeshLoaderTest, MissingFileThrowsInputErrorNamingTheFile) {
  expect_input_error_naming(dir_ / "no_such_mesh.obj");
}

TEST_F(MeshLoaderTest, GarbageFilesThrowInputErrorNamingTheFile) {
  // The OBJ reader accepts any text and finds no triangles; the STL reader
  // rejects the bytes itself.
  expect_input_error_naming(write("garbage.obj", "this is not a mesh\n"));
  std::string bytes;
  for (int i = 0; i < 300; ++i) bytes.push_back(static_cast<char>((i * 37 + 11) % 256));
  const std::filesystem::path stl = write("garbage.stl", bytes);
  expect_input_error_naming(stl);
  try {
    load_triangle_mesh(stl);
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("cannot read mesh: "), std::string::npos) << e.what();
    EXPECT_GT(e.problem().size(), std::string("cannot read mesh: ").size()) << "no assimp error";
  }
}

}  // namespace
}  // namespace seabed
