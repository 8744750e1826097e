# Developer tools (mesh generator).

# Writes the BioRob X5 visual meshes; the committed copies live in
# assets/robots/biorob_x5/meshes/ and tests/engine checks they match its output.
add_executable(seabed_meshgen meshgen.cc)
target_link_libraries(seabed_meshgen PRIVATE Eigen3::Eigen seabed_warnings)
