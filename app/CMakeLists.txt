# Composition of a run: the seabed command line.
add_executable(seabed main.cc)
target_link_libraries(seabed PRIVATE seabed_engine CLI11::CLI11 spdlog::spdlog seabed_warnings)
target_compile_definitions(seabed PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}")
