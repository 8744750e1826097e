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

# Every source of the layers below the server has its NAME_test.cc.
add_test(NAME sources_have_tests COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/check_tests_named.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(sources_have_tests PROPERTIES TIMEOUT 60)

add_subdirectory(description)
add_subdirectory(engine)
add_subdirectory(control)
add_subdirectory(safety)
add_subdirectory(app)
add_subdirectory(scenarios)
add_subdirectory(web)
add_subdirectory(tools)
add_subdirectory(browser)
if(SEABED_PYTHON)
  add_subdirectory(python)
endif()

# The sharded sweep on a real one-node Slurm (scripts/slurm_local.sh: munged,
# slurmctld and slurmd on localhost; a 4-task array, a cancel, a one-task
# retry, the merges, and a local run to compare with). Once, in the release
# build: the sanitizer build runs the same sweep code in app_tests.
if(NOT SEABED_SANITIZE)
  add_test(NAME batch.slurm_sweep COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm_local.sh $<TARGET_FILE:seabed>)
  set_tests_properties(batch.slurm_sweep PROPERTIES TIMEOUT 300)
endif()
