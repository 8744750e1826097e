#pragma once
// Where seabed's shipped files are: the folder that holds assets/ (robots,
// scenarios, sweeps, safety data) and web/ (the viewer and its vendored npm
// packages). In order:
//   1. $SEABED_DATA_DIR, when set (an error when it holds no assets/);
//   2. an installed tree: PREFIX/share/seabed, PREFIX found by walking up from
//      the file that holds this code (the seabed executable in PREFIX/bin, the
//      Python module in PREFIX/lib/python3/dist-packages/seabed), when it
//      holds assets/;
//   3. the source tree the build came from (SEABED_SOURCE_ROOT).
// So a Debian package's /usr/bin/seabed finds /usr/share/seabed without the
// source tree, and a build tree finds its sources.

#include <filesystem>

namespace seabed {

const std::filesystem::path& resource_root();

// The robot of a scenario that names none, and of `seabed hold`: under
// resource_root().
inline constexpr const char* kDefaultRobotPath = "assets/robots/biorob_x5/biorob_x5.urdf";

// The project's version (CMake's project(VERSION)), e.g. "0.1.0".
const char* seabed_version();

}  // namespace seabed
