# The server against real clients on loopback (websocketpp and cpp-httplib),
# its static files and parameters, and the `seabed serve` command line (run
# as a child process through tests/app/cli_runner.h).
pkg_check_modules(HTTPLIB_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
seabed_test(web_tests
  SOURCES auth_test.cc browser_text_test.cc http_limits_test.cc messages_test.cc params_test.cc requests_test.cc run_figures_test.cc
          origin_policy_test.cc serve_command_test.cc server_test.cc sim_runner_test.cc static_files_test.cc ws_endpoint_test.cc
          ${PROJECT_SOURCE_DIR}/tests/app/cli_runner.cc
  LIBS seabed_server PkgConfig::HTTPLIB_TEST)
add_dependencies(web_tests seabed)

# Load figures for docs/serve.md: built, not run by ctest.
add_executable(serve_load_bench serve_load_bench.cc)
target_link_libraries(serve_load_bench PRIVATE seabed_ws PkgConfig::HTTPLIB_TEST nlohmann_json::nlohmann_json
  Threads::Threads seabed_warnings)
target_compile_definitions(serve_load_bench PRIVATE SEABED_BINARY_ROOT="${PROJECT_BINARY_DIR}")
add_dependencies(serve_load_bench seabed)
