# The robot description: URDF (through urdfdom) plus the drive-train data file
# beside it, parsed and validated. Shared by the plant (engine) and by the
# controller's own model (control); links no physics engine.
add_library(seabed_description
  input_error.cc
  json_input.cc
  robot_description.cc
  user_file.cc
  sea_transmission.cc)
target_include_directories(seabed_description PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seabed_description
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::URDFDOM seabed_warnings)
