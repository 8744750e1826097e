# The Python module's tests (tests/python) and the examples written as tests
# (examples/python/test_*.py), with pytest from Debian's python3-pytest, on
# the built module and CLI.
add_test(NAME python.pytest
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
          ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/examples/python
  WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(python.pytest PROPERTIES TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SEABED_BINARY=$<TARGET_FILE:seabed>;SEABED_SOURCE_ROOT=${PROJECT_SOURCE_DIR}")
