# The generators (tools/). Their judging and printing is tested on hand-built
# metrics (robustness.h, reproduce.h, safety_figures.h); the generators
# themselves run the scenarios for minutes and write committed files, so only
# seabed_meshgen and the command lines of seabed_safety_figures and
# seabed_reproduce run here (and tests/engine runs seabed_meshgen against its
# committed meshes).
seabed_test(tools_tests
  SOURCES svg_plot_test.cc robustness_test.cc reproduce_test.cc safety_figures_test.cc meshgen_test.cc
  LIBS seabed_tools Eigen3::Eigen)
target_include_directories(tools_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(tools_tests seabed_meshgen seabed_safety_figures seabed_reproduce)
