# Composition of a run: scenario loading, the session loop and the metrics in
# seabed_app, and the seabed command line on top of it.

# The browser files that report.html and sweep.html inline, compiled in
# (app/report_assets.h): uPlot from npm (SEABED_NODE_MODULES) and the report
# scripts of app/report_assets/.
set(SEABED_UPLOT_DIR "${SEABED_NODE_MODULES}/uplot")
if(NOT EXISTS "${SEABED_UPLOT_DIR}/dist/uPlot.iife.min.js")
  message(FATAL_ERROR "uPlot not found in ${SEABED_UPLOT_DIR}: run scripts/bootstrap.sh "
                      "(or `npm ci` in ${PROJECT_SOURCE_DIR}/web)")
endif()
set(report_asset_symbols uplot_js uplot_css uplot_license report_js sweep_js report_css)
set(report_asset_files
  "${SEABED_UPLOT_DIR}/dist/uPlot.iife.min.js"
  "${SEABED_UPLOT_DIR}/dist/uPlot.min.css"
  "${SEABED_UPLOT_DIR}/LICENSE"
  "${CMAKE_CURRENT_SOURCE_DIR}/report_assets/report.js"
  "${CMAKE_CURRENT_SOURCE_DIR}/report_assets/sweep.js"
  "${CMAKE_CURRENT_SOURCE_DIR}/report_assets/report.css")
set(report_assets_cc "${CMAKE_CURRENT_BINARY_DIR}/report_assets.cc")
# Lists travel to the script joined with "|" (a ";" would split the argument).
string(REPLACE ";" "|" symbols_arg "${report_asset_symbols}")
string(REPLACE ";" "|" files_arg "${report_asset_files}")
add_custom_command(
  OUTPUT "${report_assets_cc}"
  COMMAND ${CMAKE_COMMAND} "-DOUTPUT=${report_assets_cc}" "-DHEADER=app/report_assets.h"
          "-DSYMBOLS=${symbols_arg}" "-DFILES=${files_arg}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake"
  DEPENDS ${report_asset_files} "${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake"
  COMMENT "Embedding uPlot and the report scripts"
  VERBATIM)

add_library(seabed_app STATIC
  "${report_assets_cc}"
  bench_command.cc
  scenario_loader.cc
  scenario_reader.cc
  session.cc
  safety_recorder.cc
  metrics.cc
  output_file.cc
  interrupt.cc
  log.cc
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
  PRIVATE spdlog::spdlog Threads::Threads seabed_warnings)
# Relative scenario paths fall back to the project root.
target_compile_definitions(seabed_app PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")

# The command line (cli/main.cc) sits on top of both app/ and web/ (it
# dispatches `seabed serve` to the server); its target is declared here so
# that the binary stays build/app/seabed.
add_executable(seabed ${PROJECT_SOURCE_DIR}/cli/main.cc)
target_link_libraries(seabed PRIVATE seabed_app seabed_server CLI11::CLI11 seabed_warnings)
target_compile_definitions(seabed PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")
