# maif_atomic_file: every file the tools write goes through it (include/maif/atomic_file.hpp). Its own
# small library (POSIX only, no Eigen) so that the benchmarks and the app use it without the trainer.
add_compile_options(${MAIF_TIMED_OPT})  # -O3 in Release: the trainer is timed (train_bench, maif report's training)
add_library(maif_atomic_file STATIC src/atomic_file.cpp)
target_include_directories(maif_atomic_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(maif_atomic_file PUBLIC cxx_std_20)
target_link_libraries(maif_atomic_file PRIVATE maif_warnings)
if(NOT MAIF_BUILD_NETS)
  return()
endif()

# The multimodal VAE, its dataset format and its C++ trainer (library maif_nets).
# include/maif/nets/architecture.hpp is freestanding (constexpr, no heap) and built on the kernel's
# layer vocabulary (maif_kernel); tools that need only the architectures use the header-only target
# maif_nets_architecture without linking the trainer. The kernel never depends on nets.
add_library(maif_nets_architecture INTERFACE)
target_include_directories(maif_nets_architecture INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(maif_nets_architecture INTERFACE maif_kernel)
target_compile_features(maif_nets_architecture INTERFACE cxx_std_20)

add_library(maif_nets
  src/layers.cpp
  src/network.cpp
  src/mvae.cpp
  src/adam.cpp
  src/normalisation.cpp
  src/sha256.cpp
  src/npy.cpp
  src/dataset.cpp
  src/dataset_motion.cpp
  src/safetensors.cpp
  src/model_io.cpp
  src/trainer.cpp
  src/toy_arm.cpp
  src/evaluation.cpp)
maif_unity_build(maif_nets 7)  # two batches (CMakeLists.txt, MAIF_UNITY_BUILD)
target_include_directories(maif_nets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(maif_nets
  PUBLIC maif_nets_architecture maif_atomic_file Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE maif_warnings)

# AVX2 + FMA for the trainer's GEMMs (~1.7x training throughput on this machine). Off by default:
# every translation unit that passes Eigen objects to maif_nets must be built with the same flags,
# so the flags are PUBLIC, and Eigen's alignment is pinned to 16 bytes (its SSE default) so that
# objects built without AVX elsewhere in the same binary keep a compatible layout. Turning this on
# for the whole project (root CMakeLists) is the clean way; this switch is for training runs.
option(MAIF_NETS_AVX2 "Build maif_nets and its users with -march=x86-64-v3 (AVX2, FMA)" OFF)
if(MAIF_NETS_AVX2)
  target_compile_options(maif_nets PUBLIC -march=x86-64-v3)
  target_compile_definitions(maif_nets PUBLIC EIGEN_MAX_ALIGN_BYTES=16)
endif()
