# Contact-mode supervisor, limits and safety metrics. Sees the controller's
# output and the reference; no engine, no web.
add_library(seabed_safety contact_supervisor.cc body_regions.cc collision_metrics.cc)
target_include_directories(seabed_safety PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seabed_safety PUBLIC seabed_control
  PRIVATE nlohmann_json::nlohmann_json seabed_warnings)
# The shipped ISO/TS 15066 table sits in the source tree.
target_compile_definitions(seabed_safety PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")
