# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.25)
project(tachy VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Controller firmware for reflectorless robotic total stations")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Executables of every preset land in build/<preset>/bin/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(TACHY_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(TACHY_STATIC_TACHYD "Link tachyd fully static: one deployable binary" OFF)
option(TACHY_BUILD_TESTS "Build the doctest suites" ON)
option(TACHY_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(TACHY_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)
option(TACHY_UNITY_BUILD "Compile each library as one translation unit (faster cold builds)" ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(TachyWarnings)
include(TachyDependencies)
include(TachyLibrary)

add_subdirectory(firmware/geometry)
add_subdirectory(firmware/mesh_io)
add_subdirectory(hal)
add_subdirectory(hal/geocom)
add_subdirectory(sim_hal)
add_subdirectory(firmware/core)
add_subdirectory(protocol)
add_subdirectory(protocol/client)
add_subdirectory(firmware/app)
add_subdirectory(host_tools)

if(TACHY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TACHY_BUILD_BENCHMARKS)
  add_subdirectory(tests/benchmarks)
endif()
if(TACHY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# Install rules and the Debian package (README.md, "Installing").
if(NOT TACHY_FUZZ)
  add_subdirectory(packaging)
endif()
