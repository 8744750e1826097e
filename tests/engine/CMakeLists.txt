seabed_test(engine_tests
  SOURCES mesh_loader_test.cc friction_test.cc sea_drive_test.cc sensors_test.cc world_test.cc
    plant_test.cc plant_convergence_test.cc phantom_contact_test.cc
  LIBS seabed_engine seabed_control)
add_dependencies(engine_tests seabed_meshgen)  # the mesh test runs the generator
