# The controller's world: its own robot model (orocos-kdl), estimators,
# observers, controllers and trajectories. Links no physics engine: it sees
# only SensorReadings and its own model of the robot.
add_library(seabed_control
  robot_model.cc
  model_errors.cc
  controller_gains.cc
  controller.cc
  force_estimate.cc
  observers.cc
  trajectory.cc
  speed_limit.cc
  inverse_kinematics.cc)
target_include_directories(seabed_control PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seabed_control
  PUBLIC seabed_description Eigen3::Eigen PkgConfig::KDL
  PRIVATE seabed_warnings)
