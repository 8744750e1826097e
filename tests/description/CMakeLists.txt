seabed_test(description_tests
  SOURCES robot_description_test.cc sea_transmission_test.cc
  LIBS seabed_description)
