# benchmarks: each writes JSON and prints a table; never fails on timing.
add_compile_options(${MAIF_TIMED_OPT})  # -O3 in Release: what they time is built as it ships

# kernel_bench --json OUT: step latency of the PAIF and BPC kernels (float, double), one core.
add_executable(kernel_bench kernel_bench.cpp)
target_link_libraries(kernel_bench PRIVATE maif_warnings maif_atomic_file maif_kernel CLI11::CLI11 nlohmann_json::nlohmann_json)

# Plant: wall time per control period and real-time factor.
add_executable(plant_bench plant_bench.cpp)
target_link_libraries(plant_bench PRIVATE maif_warnings maif_atomic_file maif_plant nlohmann_json::nlohmann_json)

# camera_bench --json OUT: OSMesa frame render/readback time at 64/128/256 px, one core.
add_executable(camera_bench camera_bench.cpp)
target_link_libraries(camera_bench PRIVATE maif_warnings maif_atomic_file maif_camera maif_plant CLI11::CLI11 nlohmann_json::nlohmann_json)

# train_bench --json OUT: MVAE training throughput (mvae128, 128x128, synthetic data) and decoder
# forward + input-VJP latency (mvae128, paper) through the trainer's layers.
add_executable(train_bench train_bench.cpp)
target_link_libraries(train_bench PRIVATE maif_warnings maif_atomic_file maif_nets CLI11::CLI11 nlohmann_json::nlohmann_json)

# libtorch, optional (CI does not install it; Debian's libtorch-dev ships its CMake config in
# /usr/lib/<triplet>/cmake/Torch): with it, maif-bench also times the same decoders' forward + input
# gradient in libtorch. torch_decoders.cpp is its own library so that it gets the project's default
# flags rather than maif-bench's -march=native (mixing those with Eigen objects in one binary crashed
# before); it uses only maif_nets' safetensors reader and SHA-256, which contain no Eigen code.
# What both anchors (libtorch, oneDNN) share: opening the model file and checking its tensors.
if(MAIF_BUILD_NETS)
  add_library(maif_bench_decoder_file STATIC decoder_file.cpp)
  target_include_directories(maif_bench_decoder_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(maif_bench_decoder_file PUBLIC maif_nets_architecture maif_nets PRIVATE maif_warnings)
endif()

find_package(Torch QUIET)
if(Torch_FOUND AND MAIF_BUILD_NETS)
  message(STATUS "maif-bench: libtorch ${Torch_VERSION} found, the libtorch comparison is built")
  add_library(maif_torch_decoders STATIC torch_decoders.cpp)
  target_include_directories(maif_torch_decoders PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  # torch is an imported target, so its headers are SYSTEM includes: our warnings stay on, its are not ours.
  target_link_libraries(maif_torch_decoders PUBLIC maif_nets_architecture
                        PRIVATE maif_warnings maif_nets maif_bench_decoder_file torch ${CMAKE_DL_LIBS})
else()
  message(STATUS "maif-bench: libtorch not found (set Torch_DIR), building without the libtorch comparison")
endif()

# oneDNN, optional (Debian: libdnnl-dev, CMake package `dnnl`, target DNNL::dnnl): with it, maif-bench
# also times the same decoders as tuned oneDNN primitives (dnnl_decoders.hpp). Its own library with the
# project's default flags, as the libtorch one. Debian's build uses the OpenMP CPU runtime, so the
# library links OpenMP to ask for one thread.
# Debian's package is built with the OpenCL GPU runtime, and its dnnl-config.cmake then requires OpenCL
# (REQUIRED, a configure error even under QUIET) although the CPU primitives never use it: libdnnl-dev
# only recommends ocl-icd-opencl-dev, so `apt-get install --no-install-recommends` leaves a oneDNN whose
# package cannot be loaded. Read the config's GPU runtime first and skip oneDNN with a message instead.
find_file(MAIF_DNNL_CONFIG dnnl-config.cmake HINTS ${dnnl_DIR}
          PATH_SUFFIXES lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/dnnl lib/cmake/dnnl lib64/cmake/dnnl)
set(maif_dnnl_loadable ON)
if(MAIF_DNNL_CONFIG AND EXISTS "${MAIF_DNNL_CONFIG}")  # a cached path whose package was since removed: skip
  file(STRINGS "${MAIF_DNNL_CONFIG}" maif_dnnl_ocl REGEX "set\\(DNNL_GPU_RUNTIME \"OCL\"\\)")
  if(maif_dnnl_ocl)
    find_package(OpenCL QUIET)
    if(NOT OpenCL_FOUND)
      set(maif_dnnl_loadable OFF)
      message(STATUS "maif-bench: oneDNN's CMake package (${MAIF_DNNL_CONFIG}) requires OpenCL, "
                     "which is not installed (Debian: ocl-icd-opencl-dev); building without the oneDNN comparison")
    endif()
  endif()
endif()
if(maif_dnnl_loadable)
  find_package(dnnl CONFIG QUIET)
endif()
find_package(OpenMP QUIET COMPONENTS CXX)
if(dnnl_FOUND AND TARGET DNNL::dnnl AND OpenMP_CXX_FOUND AND MAIF_BUILD_NETS)
  message(STATUS "maif-bench: oneDNN ${dnnl_VERSION} found, the oneDNN comparison is built")
  add_library(maif_dnnl_decoders STATIC dnnl_decoders.cpp)
  target_include_directories(maif_dnnl_decoders PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(maif_dnnl_decoders PUBLIC maif_nets_architecture
                        PRIVATE maif_warnings maif_bench_decoder_file DNNL::dnnl OpenMP::OpenMP_CXX)
elseif(maif_dnnl_loadable)
  message(STATUS "maif-bench: oneDNN not found (set dnnl_DIR), building without the oneDNN comparison")
endif()

# conv_t_bench --json OUT: the fast path's transposed convolutions of the paper decoder and mvae128, each
# layer as the kernel runs it (Winograd where chosen) and on the direct shifted GEMM, one core.
if(TARGET maif_model_mvae128_random AND TARGET maif_model_paper_random)
  add_executable(conv_t_bench conv_t_bench.cpp)
  target_link_libraries(conv_t_bench PRIVATE maif_warnings maif_atomic_file maif_kernel_fast maif_model_paper_random
                        maif_model_mvae128_random CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()

# maif-bench --json OUT: MAIF step latency (mvae128 at 128x128, the paper's architecture; fast and
# reference decoder paths) next to PAIF and BPC, multiply-adds and GFLOP/s against an Eigen GEMM peak,
# and the same decoders in libtorch and in oneDNN when they were found. Uses the trained mvae128 model when
# data/weights/mvae128.safetensors exists, else the random fixture.
if(TARGET maif_model_mvae128_random AND TARGET maif_model_paper_random)
  # maif_bench.cpp (command line, table, JSON) includes no kernel header; the MAIF timings compile per
  # model (maif_timing.hpp).
  add_executable(maif-bench maif_bench.cpp maif_timing_mvae128.cpp maif_timing_paper.cpp maif_timing_baselines.cpp)
  target_link_libraries(maif-bench PRIVATE maif_warnings maif_atomic_file maif_kernel_fast maif_model_paper_random
                        CLI11::CLI11 nlohmann_json::nlohmann_json Eigen3::Eigen)
  # GCC 12 reports a false "may be used uninitialized" inside Eigen's AVX-512 GEMM (the peak probe).
  target_compile_options(maif-bench PRIVATE -Wno-maybe-uninitialized)
  if(TARGET maif_model_mvae128)
    target_link_libraries(maif-bench PRIVATE maif_model_mvae128)
    target_compile_definitions(maif-bench PRIVATE MAIF_BENCH_TRAINED_MVAE128)
    set(mvae128_weights ${MAIF_MODEL_WEIGHTS})
  else()
    target_link_libraries(maif-bench PRIVATE maif_model_mvae128_random)
    set(mvae128_weights ${CMAKE_BINARY_DIR}/generated/weights/mvae128_random.safetensors)
  endif()
  # The files the generated headers were made from (codegen/CMakeLists.txt), for libtorch to load;
  # maif-bench checks each file's SHA-256 against its header's weights_sha256.
  if(TARGET maif_torch_decoders OR TARGET maif_dnnl_decoders)
    target_compile_definitions(maif-bench PRIVATE MAIF_BENCH_MVAE128_WEIGHTS="${mvae128_weights}"
      MAIF_BENCH_PAPER_WEIGHTS="${CMAKE_BINARY_DIR}/generated/weights/paper_random.safetensors")
  endif()
  if(TARGET maif_torch_decoders)
    target_link_libraries(maif-bench PRIVATE maif_torch_decoders)
    target_compile_definitions(maif-bench PRIVATE MAIF_BENCH_HAVE_TORCH)
  endif()
  if(TARGET maif_dnnl_decoders)
    target_link_libraries(maif-bench PRIVATE maif_dnnl_decoders)
    target_compile_definitions(maif-bench PRIVATE MAIF_BENCH_HAVE_DNNL)
  endif()
endif()
