# The plant: Bullet world, the arm as a btMultiBody, series-elastic drives,
# sensors, obstacles and payloads. The ground truth lives here.
add_library(seabed_engine
  mesh_loader.cc
  friction.cc
  sea_drive.cc
  sensors.cc
  world.cc
  plant.cc)
target_include_directories(seabed_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seabed_engine
  PUBLIC seabed_description PkgConfig::BULLET Eigen3::Eigen
  PRIVATE PkgConfig::ASSIMP seabed_warnings)
