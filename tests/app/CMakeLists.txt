# run_command_test.cc, sweep_test.cc and main_test.cc run the built `seabed run` / `seabed sweep`
# (cli_runner.h) and read their files back; tinyxml (which urdfdom brings)
# parses the JUnit files.
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
seabed_test(app_tests
  SOURCES scenario_loader_test.cc json_input_test.cc recorder_test.cc run_command_test.cc sweep_test.cc
    bench_command_test.cc cli_runner.cc report_test.cc log_test.cc main_test.cc interrupt_test.cc text_format_test.cc
    sweep_csv_test.cc sweep_report_test.cc sweep_shard_test.cc sweep_spec_test.cc
    metrics_test.cc safety_recorder_test.cc session_test.cc output_file_test.cc input_paths_test.cc run_outputs_test.cc physical_bounds_test.cc
    ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cc
  LIBS seabed_app PkgConfig::TINYXML)
target_include_directories(app_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(app_tests seabed)  # the malformed-scenario, run and sweep tests run the built CLI

# The JSON Schema against the scenario files and the malformed corpus
# (validate_schema.py says what it checks); needs python3-jsonschema.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME scenario_schema
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/validate_schema.py ${PROJECT_SOURCE_DIR})
set_tests_properties(scenario_schema PROPERTIES TIMEOUT 60)
