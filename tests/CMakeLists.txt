find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per source folder; tests mirror the sources.
function(seabed_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main seabed_warnings)
  target_compile_definitions(${name} PRIVATE SEABED_SOURCE_ROOT="${SEABED_SOURCE_ROOT}"
    SEABED_BINARY_ROOT="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(description)
add_subdirectory(engine)
add_subdirectory(control)
add_subdirectory(safety)
add_subdirectory(app)
add_subdirectory(scenarios)
add_subdirectory(web)
add_subdirectory(browser)
