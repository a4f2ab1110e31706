cmake_minimum_required(VERSION 3.25...4.5)
project(trainbridge VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(TrainbridgeWarnings)
# No link-time optimisation unless asked for: pybind11 would add -flto to the module only (the
# core library is compiled without it), so its serial link re-optimised just the thin bindings,
# 161 s of a 1207 s fresh build measured on the shared 2-core machine.
if(NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()

# scikit-build-core sets SKBUILD: a wheel needs the Python module only; a plain
# CMake configure (the developer's C++ tree) builds tests and benchmarks.
if(SKBUILD)
  set(_tb_dev OFF)
else()
  set(_tb_dev ON)
endif()
option(TRAINBRIDGE_BUILD_PYTHON "Build the pybind11 module trainbridge._core" ${SKBUILD})
option(TRAINBRIDGE_BUILD_TESTS "Build the GoogleTest suite" ${_tb_dev})
option(TRAINBRIDGE_BUILD_BENCH "Build the Google Benchmark programs" ${_tb_dev})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD 3.0 REQUIRED)
find_package(Spectra 1.0 REQUIRED CONFIG)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_subdirectory(cpp)

# The Makefile's ctest and bench targets run in this one tree; say where it is.
if(SKBUILD)
  file(WRITE "${CMAKE_CURRENT_SOURCE_DIR}/build/core-tree" "${CMAKE_BINARY_DIR}\n")
endif()

if(TRAINBRIDGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(TRAINBRIDGE_BUILD_BENCH)
  add_subdirectory(bench/cpp)
endif()
