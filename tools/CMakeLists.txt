# Developer tools (mesh generator).

# Writes the BioRob X5 visual meshes; the committed copies live in
# assets/robots/biorob_x5/meshes/ and tests/engine checks they match its output.
add_executable(seabed_meshgen meshgen.cc)
target_link_libraries(seabed_meshgen PRIVATE Eigen3::Eigen seabed_warnings)

# The generators' parts that tests/tools links too: the SVG plot and the
# robustness study.
add_library(seabed_tools STATIC robustness.cc svg_plot.cc)
target_link_libraries(seabed_tools PUBLIC seabed_app PRIVATE seabed_warnings)
target_compile_definitions(seabed_tools PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")

# Regenerates docs/paper-reproduction.md and its figures (paper section V).
add_executable(seabed_reproduce reproduce.cc)
target_link_libraries(seabed_reproduce PRIVATE seabed_tools CLI11::CLI11 seabed_warnings)
target_compile_definitions(seabed_reproduce PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")

# Runs the ISO/TS 15066 scenarios and sweeps, prints the tables of docs/safety.md
# and writes docs/figures/threshold_window.svg.
add_executable(seabed_safety_figures safety_figures.cc)
target_link_libraries(seabed_safety_figures PRIVATE seabed_tools seabed_warnings)
target_compile_definitions(seabed_safety_figures PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")
