# HTTP/WebSocket server and viewer (issue: browser viewer).

# The server of `seabed serve` (docs/protocol.md). Only this library links
# cpp-httplib and websocketpp. websocketpp 0.8.2 does not compile as C++20,
# so its translation units (ws_endpoint.cc, and ws_client.cc, the client of
# the tests, each behind a plain header) are a C++17 library of their own.
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/version.hpp REQUIRED)
# Debian builds cpp-httplib as a library (with OpenSSL, zlib and brotli support
# defines that the header must see too): take both from pkg-config.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(seabed_ws STATIC auth.cc ws_client.cc ws_endpoint.cc)
set_target_properties(seabed_ws PROPERTIES CXX_STANDARD 17)
target_include_directories(seabed_ws PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(seabed_ws SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_link_libraries(seabed_ws PRIVATE PkgConfig::HTTPLIB Threads::Threads seabed_warnings)

add_library(seabed_server STATIC
  browser_text.cc
  control_worker.cc
  hello.cc
  http_guard.cc
  http_routes.cc
  live_session.cc
  messages.cc
  origin_policy.cc
  params.cc
  replay.cc
  requests.cc
  run_figures.cc
  serve_command.cc
  server.cc
  sim_runner.cc
  static_files.cc
  stream.cc
  ws_sessions.cc)
target_include_directories(seabed_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seabed_server
  PUBLIC seabed_app seabed_ws CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::HTTPLIB Threads::Threads seabed_warnings)
target_compile_definitions(seabed_server PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")
