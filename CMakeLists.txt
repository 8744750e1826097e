cmake_minimum_required(VERSION 3.25)
project(seabed VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SEABED_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(SEABED_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SEABED_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEABED_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SEABED_FUZZ "Build the libFuzzer targets of fuzz/ (clang only; docs/fuzzing.md)" OFF)

# Warnings apply to our targets only (through this interface target), never to
# the third-party headers, which are included as system headers.
add_library(seabed_warnings INTERFACE)
target_compile_options(seabed_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
  -Wconversion -Wno-sign-conversion -Wdouble-promotion -Wformat=2)
if(SEABED_WERROR)
  target_compile_options(seabed_warnings INTERFACE -Werror)
endif()

# The Python module (python/): on by default when pybind11 and Python's
# headers are there. Not in the sanitizer build: the interpreter is not
# instrumented. Its static libraries then need position-independent code.
# Debian's interpreter, whose packages (python3-numpy, python3-pytest) the
# bootstrap installs and whose dist-packages the .deb fills, over another one
# earlier on PATH (pyenv, a venv); -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
set(seabed_python_default OFF)
if(pybind11_FOUND AND Python3_Development.Module_FOUND AND NOT SEABED_SANITIZE AND NOT SEABED_FUZZ)
  set(seabed_python_default ON)
endif()
option(SEABED_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ${seabed_python_default})
if(SEABED_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# The sanitizer build: AddressSanitizer and UndefinedBehaviorSanitizer (UB
# aborts: -fno-sanitize-recover), with either compiler. CI builds it with
# clang-14 and -DSEABED_FUZZ=ON, so that the same build runs the test suite
# and the fuzz targets (.ci/run, docs/fuzzing.md).
# -O1, as AddressSanitizer's documentation advises: at -O0 the Eigen code runs
# 8x slower under the sanitizers (the suite's physics tests dominate CI).
# -g1: line tables only, which is what the sanitizers' stack traces print; full
# debug information made a third of this build's compile time.
# GCC's -Wmaybe-uninitialized gives false positives inside libstdc++
# (std::regex, std::function) with the sanitizers at -O1; the release build
# keeps the warning.
# The fuzz build (docs/fuzzing.md) adds libFuzzer's coverage instrumentation
# to the layers that take user input (below, after the subdirectories); only
# the executables of fuzz/ link libFuzzer's main.
# A fuzz build is a sanitizer build (SEABED_SANITIZE below and in tests/).
if(SEABED_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SEABED_FUZZ needs clang (libFuzzer): CC=clang-14 CXX=clang++-14 cmake ...")
  endif()
  set(SEABED_SANITIZE ON)
endif()
if(SEABED_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1 -g1)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
# Bullet in double precision: the float64 build, with its BT_USE_DOUBLE_PRECISION define.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(KDL REQUIRED IMPORTED_TARGET orocos-kdl)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# Where the shipped assets live, for the executables and tests that load them.
set(SEABED_SOURCE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")
# The browser packages from npm (web/package.json): scripts/bootstrap.sh runs
# `npm ci` in web/, which fills web/node_modules from package-lock.json. The
# viewer serves them (web/static_files.h); the reports inline uPlot (app/).
set(SEABED_NODE_MODULES "${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules")

add_subdirectory(description)
add_subdirectory(engine)
add_subdirectory(control)
add_subdirectory(safety)
add_subdirectory(web)
add_subdirectory(app)
add_subdirectory(tools)
if(SEABED_PYTHON)
  add_subdirectory(python)
endif()

if(SEABED_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEABED_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SEABED_FUZZ)
  # Coverage guides libFuzzer through the code that reads user input: the
  # robot description, the scenario, sweep and --set loaders (app/), the
  # server's request layers (web/). The physics and the controllers
  # (engine/, control/, safety/) stay uninstrumented: no fuzz target steps a
  # simulation, and instrumenting them made two physics tests of this build
  # take 19.4 s instead of 15.1 s.
  foreach(target IN ITEMS seabed_description seabed_app seabed_server seabed_ws)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  add_subdirectory(fuzz)
endif()

# Install rules and the Debian package (cpack -G DEB; docs/install.md).
include(cmake/packaging.cmake)
