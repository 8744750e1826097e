# The generators (tools/). Their judging and printing is tested on hand-built
# metrics (robustness.h, reproduce.h); the generators themselves run the
# scenarios for minutes and write committed files; tests/engine runs
# seabed_meshgen against its committed meshes.
seabed_test(tools_tests
  SOURCES svg_plot_test.cc robustness_test.cc reproduce_test.cc
  LIBS seabed_tools)
target_include_directories(tools_tests PRIVATE ${PROJECT_SOURCE_DIR})
