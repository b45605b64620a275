cmake_minimum_required(VERSION 3.25)
project(maif VERSION 0.1.0 LANGUAGES C CXX)

# The reference implementation of the Multimodal VAE Active Inference Controller (Meo & Lanillos).
# Targets, one per folder: maif_kernel (header-only, freestanding), maif_plant (ODE plant + camera),
# maif_nets (MVAE + trainer), maif_codegen, the `maif` command (app/), tests and benchmarks.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MAIF_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(MAIF_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MAIF_BUILD_TESTS "Build the doctest suite" ON)
option(MAIF_BUILD_BENCH "Build the benchmarks" ON)
option(MAIF_BUILD_NETS "Build the MVAE trainer (nets/) and the codegen" ON)
option(MAIF_FUZZ "Build the libFuzzer targets of tests/fuzz (target maif_fuzzers; clang only)" OFF)

# Warnings apply to our own targets only (through this interface library), never to system headers.
add_library(maif_warnings INTERFACE)
target_compile_options(maif_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${MAIF_WERROR}>:-Werror>)

if(MAIF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzzing: everything is instrumented for libFuzzer's coverage and checked by ASan + UBSan; only the
# fuzz targets link libFuzzer's main (tests/fuzz/CMakeLists.txt).
if(MAIF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MAIF_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(urdfdom REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

set(MAIF_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_subdirectory(kernel)
add_subdirectory(plant_ode)
add_subdirectory(nets)  # without MAIF_BUILD_NETS only its maif_atomic_file
if(MAIF_BUILD_NETS)
  add_subdirectory(codegen)
endif()
add_subdirectory(app)
if(MAIF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MAIF_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
