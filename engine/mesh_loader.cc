#include "engine/mesh_loader.h"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <string>
#include <system_error>

#include "description/input_error.h"
#include "description/user_file.h"

namespace seabed {
namespace {

// ai_real is float unless assimp was built with ASSIMP_DOUBLE_PRECISION.
Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  return Eigen::Map<const Eigen::Matrix<ai_real, 4, 4, Eigen::RowMajor>>(&m.a1).cast<double>();
}

Eigen::Vector4d to_homogeneous(const aiVector3D& p) {
  return Eigen::Map<const Eigen::Matrix<ai_real, 3, 1>>(&p.x).cast<double>().homogeneous();
}

// Appends the triangles of every mesh below `node`, with `parent` the
// transform from the node's parent frame to the file frame, then scaled.
void append_node(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent,
                 const Eigen::Vector3d& scale, TriangleMesh* out) {
  const Eigen::Matrix4d to_file = parent * to_eigen(node.mTransformation);
  const Eigen::Matrix4d to_out = scale.homogeneous().asDiagonal() * to_file;
  const bool mirrored = to_out.topLeftCorner<3, 3>().determinant() < 0.0;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[i]];
    const int offset = static_cast<int>(out->vertices_m.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v)
      out->vertices_m.push_back((to_out * to_homogeneous(mesh.mVertices[v])).head<3>());
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      const int a = offset + static_cast<int>(face.mIndices[0]);
      const int b = offset + static_cast<int>(face.mIndices[1]);
      const int c = offset + static_cast<int>(face.mIndices[2]);
      out->triangles.push_back(mirrored ? std::array<int, 3>{a, c, b}
                                        : std::array<int, 3>{a, b, c});
    }
  }
  for (unsigned i = 0; i < node.mNumChildren; ++i)
    append_node(scene, *node.mChildren[i], to_file, scale, out);
}

}  // namespace

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& v : vertices_m) box.extend(v);
  return box;
}

double TriangleMesh::volume_m3() const {
  double six_volume = 0.0;
  for (const auto& t : triangles)
    six_volume += vertices_m[t[0]].dot(vertices_m[t[1]].cross(vertices_m[t[2]]));
  return six_volume / 6.0;
}

TriangleMesh load_triangle_mesh(const std::filesystem::path& path, const Eigen::Vector3d& scale) {
  const std::string file = path.string();
  if (const std::string problem = user_file_problem(path); !problem.empty())
    throw InputError(file, "", user_file_missing(path) ? "mesh file not found" : "mesh file " + problem);

  Assimp::Importer importer;
  // Normals, texture coordinates and colours are dropped before vertices are
  // joined: otherwise a vertex on a sharp edge (every vertex of an STL, OBJ
  // faces with their own normals) stays split and shells fall apart.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS);
  const aiScene* scene = importer.ReadFile(
      file, aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr)
    throw InputError(file, "", std::string("cannot read mesh: ") + importer.GetErrorString());

  // A scene without meshes (assimp flags it incomplete) is reported below:
  // the OBJ reader, for one, accepts any text file and returns no meshes.
  TriangleMesh mesh;
  if (scene->mRootNode != nullptr)
    append_node(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), scale, &mesh);
  if (mesh.triangles.empty())
    throw InputError(file, "", "mesh holds no triangles");
  return mesh;
}

}  // namespace seabed
