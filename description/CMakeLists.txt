# The robot description: URDF (through urdfdom) plus the drive-train data file
# beside it, parsed and validated. Shared by the plant (engine) and by the
# controller's own model (control); links no physics engine.
add_library(seabed_description
  check.cc
  input_error.cc
  json_input.cc
  resources.cc
  robot_description.cc
  user_file.cc
  sea_transmission.cc)
target_include_directories(seabed_description PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seabed_description
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::URDFDOM seabed_warnings)
# The source tree and the version, for resources.h (an installed tree is found at run time).
target_compile_definitions(seabed_description PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}"
  SEABED_VERSION="${PROJECT_VERSION}")
