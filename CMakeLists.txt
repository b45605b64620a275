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

# Release: -O2 for the code no figure times (the suites, the command, the codegen, the golden tools),
# -O3 (MAIF_TIMED_OPT, added by nets/, plant_ode/ and bench/; maif_kernel_fast adds its own) where a
# benchmark or the 1 kHz loop runs: the trainer, the plant and camera, the benchmarks, the real-time
# kernel. -O2 leaves every result's bits as they are (no -ffast-math, so nothing is reassociated; this
# target has no FMA to contract into): the sequence traces of MAIF, PAIF and BPC, a babbled dataset and
# a trained model compare byte for byte with an all -O3 build, and every golden test passes. It takes the
# Release build's compile CPU from ~820 s to ~630 s. Only CMake's own default is replaced: a build that
# sets CMAKE_CXX_FLAGS_RELEASE (the sanitizer tree's -O1) or cross-compiles (the Cortex-M images, whose
# cycle counts README gives) keeps what it has.
if(NOT CMAKE_CROSSCOMPILING AND CMAKE_CXX_FLAGS_RELEASE STREQUAL "-O3 -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
  set(MAIF_TIMED_OPT $<$<CONFIG:Release>:-O3>)
else()
  set(MAIF_TIMED_OPT "")
endif()

option(MAIF_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(MAIF_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MAIF_BUILD_TESTS "Build the doctest suite" ON)
option(MAIF_BUILD_BENCH "Build the benchmarks" ON)
option(MAIF_BUILD_NETS "Build the MVAE trainer (nets/) and the codegen" ON)
option(MAIF_FUZZ "Build the libFuzzer targets of tests/fuzz (target maif_fuzzers; clang only)" OFF)
option(MAIF_TSAN "Build with ThreadSanitizer (the threaded suites, label tsan)" OFF)

# Unity builds for the libraries and the command whose files share heavy headers (CLI11, nlohmann_json,
# Eigen). CLI11 is header-only and its inline functions cost ~9 s of -O3 in every file that builds a
# CLI::App (Debian's 2.3 has no compiled mode), so the `maif` command's ten files as two batches take
# 42 s of CPU instead of 114 s; maif_app, maif_nets, maif_loop and maif_plant drop from 162 s to 94 s
# (README, "Set-up"). MAIF_UNITY_BUILD=OFF compiles file by file, for finer incremental rebuilds.
option(MAIF_UNITY_BUILD "Compile the app, nets and plant libraries and the maif command as unity batches" ON)
function(maif_unity_build target batch_size)
  if(MAIF_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch_size})
  endif()
endfunction()

# Warnings apply to our own targets only (through this interface library), never to system headers.
add_library(maif_warnings INTERFACE)
target_compile_options(maif_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${MAIF_WERROR}>:-Werror>)

if(MAIF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MAIF_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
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

# The kernel-only build (MAIF_KERNEL_ONLY): the kernel, the C interface, maif-codegen and the golden
# fixture, none of the simulation's dependencies (ODE, OSMesa, urdfdom, KDL, PNG), and an installable
# CMake package (find_package(maif), maif_generate_model, maif_add_c_model). A cross build (e.g.
# kernel/cmake/arm-none-eabi-cortex-m7.cmake) names a host build's maif-codegen in
# MAIF_CODEGEN_EXECUTABLE and builds no host tool at all.
option(MAIF_KERNEL_ONLY "Build only the kernel, the C interface and maif-codegen (no simulation)" OFF)
set(MAIF_CODEGEN_EXECUTABLE "" CACHE FILEPATH "A host maif-codegen to use instead of building one (cross builds)")
option(MAIF_BUILD_M7_GOLDEN "Build the Cortex-M7 golden-check image (tests/m7; arm-none-eabi toolchain)" OFF)
option(MAIF_BUILD_M3_GOLDEN "Build the Cortex-M3 fixed-point golden image (tests/m3; arm-none-eabi toolchain)" OFF)
set(MAIF_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

if(MAIF_CODEGEN_EXECUTABLE)
  add_executable(maif_host_codegen IMPORTED)
  set_target_properties(maif_host_codegen PROPERTIES IMPORTED_LOCATION "${MAIF_CODEGEN_EXECUTABLE}")
  set(MAIF_CODEGEN maif_host_codegen)
  set(MAIF_BUILD_NETS OFF)
else()
  set(MAIF_CODEGEN maif-codegen)
endif()
if(MAIF_KERNEL_ONLY)
  set(MAIF_BUILD_TESTS OFF)
  set(MAIF_BUILD_BENCH OFF)
endif()

if(MAIF_BUILD_NETS)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(Threads REQUIRED)
endif()
if(NOT MAIF_KERNEL_ONLY)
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
endif()

add_subdirectory(kernel)  # sets MAIF_KERNEL_TARGET, MAIF_C_TARGET, MAIF_C_ABI_SOURCE_DIR
include(kernel/cmake/MaifModel.cmake)
if(MAIF_BUILD_NETS OR NOT MAIF_KERNEL_ONLY)
  add_subdirectory(nets)  # without MAIF_BUILD_NETS only its maif_atomic_file
endif()
if(MAIF_BUILD_NETS)
  add_subdirectory(codegen)
elseif(MAIF_CODEGEN_EXECUTABLE)
  maif_generate_model(TARGET maif_model_fixture32 NAME fixture32 WEIGHTS ${MAIF_DATA_DIR}/golden/fixture32.safetensors)
  maif_add_c_model(TARGET maif_c_fixture32 MODEL maif_model_fixture32 NAME fixture32)
  maif_generate_model(TARGET maif_model_fixture32_q16 NAME fixture32_q16 QUANTIZE int16
                      WEIGHTS ${MAIF_DATA_DIR}/golden/fixture32.safetensors)
endif()
add_subdirectory(kernel/golden)
if(MAIF_BUILD_M7_GOLDEN)
  enable_testing()
  add_subdirectory(tests/m7)
endif()
if(MAIF_BUILD_M3_GOLDEN)
  enable_testing()
  add_subdirectory(tests/m3)
endif()
include(kernel/cmake/MaifInstall.cmake)
if(MAIF_KERNEL_ONLY)
  return()
endif()

add_subdirectory(plant_ode)
add_subdirectory(app)
if(MAIF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MAIF_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
