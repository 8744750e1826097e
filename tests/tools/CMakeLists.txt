# The generators' own parts (tools/). The generators themselves run the
# scenarios for minutes and write committed files; tests/engine runs
# seabed_meshgen against its committed meshes.
seabed_test(tools_tests
  SOURCES svg_plot_test.cc ${PROJECT_SOURCE_DIR}/tools/svg_plot.cc)
target_include_directories(tools_tests PRIVATE ${PROJECT_SOURCE_DIR})
