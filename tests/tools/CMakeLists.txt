# The generators (tools/). Their judging and printing is tested on hand-built
# metrics (robustness.h, reproduce.h, safety_figures.h); the generators
# themselves run the scenarios for minutes and write committed files, so only
# the command line of seabed_safety_figures runs here (tests/engine runs
# seabed_meshgen against its committed meshes).
seabed_test(tools_tests
  SOURCES svg_plot_test.cc robustness_test.cc reproduce_test.cc safety_figures_test.cc
  LIBS seabed_tools)
target_include_directories(tools_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(tools_tests seabed_safety_figures)
