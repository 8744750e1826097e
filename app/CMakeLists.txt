# Composition of a run: scenario loading, the session loop and the metrics in
# seabed_app, and the seabed command line on top of it.
add_library(seabed_app STATIC
  bench_command.cc
  scenario_loader.cc
  session.cc
  safety_recorder.cc
  metrics.cc
  output_file.cc
  interrupt.cc
  recorder.cc
  report.cc
  run_command.cc
  sweep.cc
  sweep_csv.cc
  sweep_report.cc
  sweep_shard.cc
  sweep_spec.cc
  text_format.cc)
target_include_directories(seabed_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(seabed_app
  PUBLIC seabed_engine seabed_control seabed_safety nlohmann_json::nlohmann_json
  PRIVATE seabed_web_assets Threads::Threads seabed_warnings)
# Relative scenario paths fall back to the project root.
target_compile_definitions(seabed_app PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")

add_executable(seabed main.cc)
target_link_libraries(seabed PRIVATE seabed_app seabed_server CLI11::CLI11 spdlog::spdlog seabed_warnings)
target_compile_definitions(seabed PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")
