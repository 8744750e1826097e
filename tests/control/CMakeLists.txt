seabed_test(control_tests
  SOURCES robot_model_test.cc clamping_force_test.cc observers_test.cc inverse_kinematics_test.cc
    trajectory_test.cc
  LIBS seabed_control)
