# The Python module `seabed` (docs/python.md): seabed/_core, built with
# pybind11 from the libraries the CLI links, beside the package's Python files
# in BUILD/python/seabed, so that PYTHONPATH=BUILD/python imports it.
pybind11_add_module(seabed_python MODULE seabed_module.cc)
set_target_properties(seabed_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/seabed)
target_link_libraries(seabed_python PRIVATE seabed_app seabed_server seabed_warnings)

set(seabed_python_files seabed/__init__.py seabed/__init__.pyi)
foreach(file ${seabed_python_files})
  add_custom_command(TARGET seabed_python POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${file}
            ${PROJECT_BINARY_DIR}/python/${file})
endforeach()
