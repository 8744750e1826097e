find_package(benchmark REQUIRED)

# Plant cost per control period: bare Bullet stepping against the full plant
# (drives, friction, sensors, ground truth) on the arm-on-table world.
add_executable(plant_bench plant_bench.cc)
target_link_libraries(plant_bench PRIVATE seabed_engine seabed_control benchmark::benchmark seabed_warnings)
target_compile_definitions(plant_bench PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")

# The controller's side per control period: extended controller, observers,
# trajectory and supervisor.
add_executable(control_bench control_bench.cc)
target_link_libraries(control_bench PRIVATE seabed_app benchmark::benchmark seabed_warnings)
target_compile_definitions(control_bench PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")
