seabed_test(description_tests
  SOURCES robot_description_test.cc sea_transmission_test.cc check_test.cc input_error_test.cc resources_test.cc
    user_file_test.cc
  LIBS seabed_description)
target_include_directories(description_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
