seabed_test(control_tests
  SOURCES robot_model_test.cc clamping_force_test.cc observers_test.cc inverse_kinematics_test.cc
    trajectory_test.cc speed_limit_test.cc controller_test.cc controller_gains_test.cc force_estimate_test.cc
    model_errors_test.cc ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cc
  LIBS seabed_control seabed_engine)
target_include_directories(control_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
