# The server against real clients on loopback (websocketpp and cpp-httplib),
# its static files and parameters, and the `seabed serve` command line (run
# as a child process through tests/app/cli_runner.h).
pkg_check_modules(HTTPLIB_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
seabed_test(web_tests
  SOURCES server_test.cc static_files_test.cc params_test.cc serve_command_test.cc
          ${PROJECT_SOURCE_DIR}/tests/app/cli_runner.cc
  LIBS seabed_server PkgConfig::HTTPLIB_TEST)
add_dependencies(web_tests seabed)
