#pragma once
// Whether triangles form closed shells wound one way: every directed edge of
// a closed, consistently wound surface is met exactly once in each direction.
// For the meshes the generator writes (tests/tools/meshgen_test.cc) and the
// committed ones the loader reads (tests/engine/mesh_loader_test.cc).

#include <array>
#include <map>
#include <utility>
#include <vector>

namespace seabed::testing {

// The directed edges met other than once in each direction: 0 for closed,
// consistently wound shells. `triangles` index any vertex list.
inline int open_or_misoriented_edges(const std::vector<std::array<int, 3>>& triangles) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
  int bad = 0;
  for (const auto& [edge, count] : edges) {
    const auto reverse = edges.find({edge.second, edge.first});
    if (count != 1 || reverse == edges.end() || reverse->second != 1) ++bad;
  }
  return bad;
}

}  // namespace seabed::testing
