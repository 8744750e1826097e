#pragma once
// Triangle meshes from files (OBJ, STL or any other format assimp reads), as
// one indexed triangle soup in the file's frame: every mesh of the scene with
// its node transform applied, then scaled per axis (the URDF `scale`).
// Only positions are kept; vertices at the same position within one mesh of
// the file are merged, so a closed shell comes out as one connected surface.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <filesystem>
#include <vector>

namespace seabed {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_m;
  std::vector<std::array<int, 3>> triangles;  // indices into vertices_m

  // Axis-aligned bounds of the vertices; empty for a mesh without vertices.
  Eigen::AlignedBox3d bounds() const;

  // Signed volume by the divergence theorem, sum over triangles of
  // v0 . (v1 x v2) / 6: the enclosed volume for closed shells wound
  // counter-clockwise seen from outside, negative if wound inwards.
  // Overlapping shells count once each.
  double volume_m3() const;
};

// Throws InputError (naming the file) when the file is missing, assimp cannot
// read it (with assimp's error text) or it holds no triangles. Points and
// lines in the file are ignored. A mirroring transform or scale (negative
// determinant) reverses the triangles so that the winding stays outward.
TriangleMesh load_triangle_mesh(const std::filesystem::path& path,
                                const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

}  // namespace seabed
