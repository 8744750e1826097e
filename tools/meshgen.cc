// seabed_meshgen OUT_DIR: writes the BioRob X5 visual meshes (base.obj,
// link1.obj ... link4.obj) as Wavefront OBJ into OUT_DIR.
//
// Each mesh is in its link's frame: origin at the joint at the link's proximal
// end, the link along +z, the next joint at (0, 0, l). Units are metres. Every
// part is a closed triangle shell wound counter-clockwise seen from outside;
// parts may overlap. Output is deterministic and byte-stable (fixed "%.6f"),
// so the committed files in assets/robots/biorob_x5/meshes/ can be checked
// against a fresh run.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

namespace {

constexpr int kSegments = 24;
const Eigen::Vector3d kAxisY = Eigen::Vector3d::UnitY();
const Eigen::Vector3d kAxisZ = Eigen::Vector3d::UnitZ();

// Vertices in metres and 0-based triangles; each add_* call appends one named
// closed shell.
struct Mesh {
  struct Part {
    std::string name;
    int first_triangle = 0;
  };
  std::vector<Eigen::Vector3d> vertices_m;
  std::vector<std::array<int, 3>> triangles;
  std::vector<Part> parts;

  int add_vertex(const Eigen::Vector3d& p_m) {
    vertices_m.push_back(p_m);
    return static_cast<int>(vertices_m.size()) - 1;
  }

  // Axis-aligned box with full edge lengths `size_m`.
  void add_box(const std::string& name, const Eigen::Vector3d& center_m,
               const Eigen::Vector3d& size_m) {
    parts.push_back({name, static_cast<int>(triangles.size())});
    int v[2][2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 2; ++k)
          v[i][j][k] = add_vertex(
              center_m + 0.5 * Eigen::Vector3d(i ? 1.0 : -1.0, j ? 1.0 : -1.0, k ? 1.0 : -1.0)
                                   .cwiseProduct(size_m));
    // Each face as a quad a-b-c-d, counter-clockwise seen from outside.
    const std::array<std::array<int, 4>, 6> quads = {{
        {v[0][0][0], v[0][0][1], v[0][1][1], v[0][1][0]},  // -x
        {v[1][0][0], v[1][1][0], v[1][1][1], v[1][0][1]},  // +x
        {v[0][0][0], v[1][0][0], v[1][0][1], v[0][0][1]},  // -y
        {v[0][1][0], v[0][1][1], v[1][1][1], v[1][1][0]},  // +y
        {v[0][0][0], v[0][1][0], v[1][1][0], v[1][0][0]},  // -z
        {v[0][0][1], v[1][0][1], v[1][1][1], v[0][1][1]},  // +z
    }};
    for (const auto& q : quads) {
      triangles.push_back({q[0], q[1], q[2]});
      triangles.push_back({q[0], q[2], q[3]});
    }
  }

  // Closed prism over the regular `segments`-gon inscribed in the circle of
  // `radius_m`, centred at `center_m`, along the unit vector `axis`. For a
  // coordinate axis one polygon vertex lies on each perpendicular coordinate
  // axis, so the bounds reach exactly +-radius_m.
  void add_cylinder(const std::string& name, const Eigen::Vector3d& center_m,
                    const Eigen::Vector3d& axis, double radius_m, double length_m,
                    int segments) {
    parts.push_back({name, static_cast<int>(triangles.size())});
    int least = 0;
    axis.cwiseAbs().minCoeff(&least);
    const Eigen::Vector3d u = axis.cross(Eigen::Vector3d::Unit(least)).normalized();
    // u x v = axis, so the angle below runs counter-clockwise about the axis.
    const Eigen::Vector3d v = axis.cross(u);
    const Eigen::Vector3d half = 0.5 * length_m * axis;
    const int bottom_center = add_vertex(center_m - half);
    const int top_center = add_vertex(center_m + half);
    std::vector<int> bottom, top;
    for (int k = 0; k < segments; ++k) {
      const double angle_rad = 2.0 * std::numbers::pi * k / segments;
      const Eigen::Vector3d radial = radius_m * (std::cos(angle_rad) * u + std::sin(angle_rad) * v);
      bottom.push_back(add_vertex(center_m - half + radial));
      top.push_back(add_vertex(center_m + half + radial));
    }
    for (int k = 0; k < segments; ++k) {
      const int n = (k + 1) % segments;
      triangles.push_back({bottom_center, bottom[n], bottom[k]});
      triangles.push_back({top_center, top[k], top[n]});
      triangles.push_back({bottom[k], bottom[n], top[n]});
      triangles.push_back({bottom[k], top[n], top[k]});
    }
  }

  // Cylinder spanning z in [z0_m, z1_m] on the link axis.
  void add_tube(const std::string& name, double radius_m, double z0_m, double z1_m) {
    add_cylinder(name, Eigen::Vector3d(0.0, 0.0, 0.5 * (z0_m + z1_m)), kAxisZ, radius_m,
                 z1_m - z0_m, kSegments);
  }

  // Pulley about the joint axis y, centred at (0, 0, z_m).
  void add_pulley(const std::string& name, double z_m, double radius_m, double width_m) {
    add_cylinder(name, Eigen::Vector3d(0.0, 0.0, z_m), kAxisY, radius_m, width_m, kSegments);
  }

  // Returns false if the file cannot be written.
  bool write_obj(const std::filesystem::path& path, const std::string& title) const {
    std::FILE* file = std::fopen(path.string().c_str(), "w");
    if (file == nullptr) return false;
    std::fprintf(file, "# %s\n# Generated by seabed_meshgen; link frame, metres.\n", title.c_str());
    // Rounded to the printed precision first so that no "-0.000000" appears.
    const auto print = [](double x) { return std::abs(x) < 5e-7 ? 0.0 : x; };
    for (const auto& p : vertices_m)
      std::fprintf(file, "v %.6f %.6f %.6f\n", print(p.x()), print(p.y()), print(p.z()));
    for (std::size_t i = 0; i < parts.size(); ++i) {
      std::fprintf(file, "o %s\n", parts[i].name.c_str());
      const std::size_t end = i + 1 < parts.size() ? parts[i + 1].first_triangle : triangles.size();
      for (std::size_t t = parts[i].first_triangle; t < end; ++t)
        std::fprintf(file, "f %d %d %d\n", triangles[t][0] + 1, triangles[t][1] + 1,
                     triangles[t][2] + 1);
    }
    return std::fclose(file) == 0;
  }
};

// Housing block z in [0, 0.06] with four motor caps and the joint-1 bearing on
// top; the whole stays inside the 0.20 x 0.20 x 0.08 collision box.
Mesh make_base() {
  Mesh mesh;
  mesh.add_box("housing", {0.0, 0.0, 0.03}, {0.20, 0.20, 0.06});
  int motor = 1;
  for (double x_m : {-0.05, 0.05})
    for (double y_m : {-0.05, 0.05})
      mesh.add_cylinder("motor_" + std::to_string(motor++), {x_m, y_m, 0.07}, kAxisZ, 0.025,
                        0.02, kSegments);
  mesh.add_cylinder("joint1_bearing", {0.0, 0.0, 0.07}, kAxisZ, 0.035, 0.02, kSegments);
  return mesh;
}

// Base yaw column, l = 0.28 m.
Mesh make_link1() {
  Mesh mesh;
  mesh.add_tube("column", 0.03, 0.0, 0.26);
  mesh.add_pulley("joint2_pulley", 0.28, 0.045, 0.04);
  return mesh;
}

// Upper arm, l = 0.31 m.
Mesh make_link2() {
  Mesh mesh;
  mesh.add_tube("tube", 0.02, 0.04, 0.285);
  mesh.add_pulley("joint2_pulley", 0.0, 0.045, 0.03);
  mesh.add_pulley("idler", 0.31, 0.022, 0.03);
  return mesh;
}

// Forearm, l = 0.31 m.
Mesh make_link3() {
  Mesh mesh;
  mesh.add_tube("tube", 0.016, 0.035, 0.29);
  mesh.add_pulley("joint3_pulley", 0.0, 0.035, 0.025);
  mesh.add_pulley("idler", 0.31, 0.018, 0.025);
  return mesh;
}

// Wrist and two-finger gripper, l = 0.17 m; the fingertips reach z = 0.17.
Mesh make_link4() {
  Mesh mesh;
  mesh.add_tube("tube", 0.014, 0.025, 0.13);
  mesh.add_pulley("joint4_pulley", 0.0, 0.025, 0.02);
  mesh.add_box("palm", {0.0, 0.0, 0.1375}, {0.05, 0.06, 0.015});
  mesh.add_box("finger_left", {0.02, 0.0, 0.15}, {0.01, 0.05, 0.04});
  mesh.add_box("finger_right", {-0.02, 0.0, 0.15}, {0.01, 0.05, 0.04});
  return mesh;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: seabed_meshgen OUT_DIR\n");
    return 2;
  }
  const std::filesystem::path out_dir = argv[1];
  std::error_code error;
  std::filesystem::create_directories(out_dir, error);
  if (error) {
    std::fprintf(stderr, "seabed_meshgen: cannot create %s: %s\n", out_dir.string().c_str(),
                 error.message().c_str());
    return 2;
  }
  const std::vector<std::pair<std::string, Mesh>> meshes = {
      {"base", make_base()},   {"link1", make_link1()}, {"link2", make_link2()},
      {"link3", make_link3()}, {"link4", make_link4()},
  };
  for (const auto& [name, mesh] : meshes) {
    const std::filesystem::path path = out_dir / (name + ".obj");
    if (!mesh.write_obj(path, "BioRob X5 " + name)) {
      std::fprintf(stderr, "seabed_meshgen: cannot write %s\n", path.string().c_str());
      return 2;
    }
  }
  return 0;
}
