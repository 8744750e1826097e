seabed_test(control_tests
  SOURCES robot_model_test.cc
  LIBS seabed_control)
