#pragma once
// Shared set-up of the engine tests: paths of the shipped and test robots.

#include <filesystem>
#include <string>

namespace seabed::testing {

inline std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(SEABED_SOURCE_ROOT) / relative;
}

inline std::filesystem::path biorob_urdf() {
  return source_path("assets/robots/biorob_x5/biorob_x5.urdf");
}

inline std::filesystem::path one_joint_urdf() {
  return source_path("tests/data/one_joint/one_joint.urdf");
}

}  // namespace seabed::testing
