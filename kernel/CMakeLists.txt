# Header-only controller kernels: standard library only, no heap, no exceptions, no RTTI in step().
add_library(maif_kernel INTERFACE)
target_include_directories(maif_kernel INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:include>)
target_compile_features(maif_kernel INTERFACE cxx_std_20)
set_target_properties(maif_kernel PROPERTIES EXPORT_NAME kernel)

# Compile flags for translation units that run the MAIF kernel in real time (maif.hpp): -O3 and the
# instruction set given by MAIF_KERNEL_MARCH (default native: this machine's AVX-512; empty: the
# toolchain's default). The decoders' fast path picks its register blocking from the target (AVX-512,
# AVX, SSE). Link it only where the translation unit does not also pass Eigen objects to maif_nets
# built with other flags (Eigen's alignment assumptions must match across such calls).
if(CMAKE_CROSSCOMPILING)
  set(MAIF_KERNEL_MARCH "" CACHE STRING "-march for maif_kernel_fast users (empty: none)")
else()
  set(MAIF_KERNEL_MARCH "native" CACHE STRING "-march for maif_kernel_fast users (empty: none)")
endif()
# In the sanitizer/fuzzer tree the same vector paths are compiled (-march stays) at that tree's -O1:
# clang's ASan at -O3 spent over 25 min on the layer tests' fixtures alone.
if(MAIF_SANITIZE OR MAIF_FUZZ)
  set(maif_fast_opt "")
else()
  set(maif_fast_opt -O3)
endif()
add_library(maif_kernel_fast INTERFACE)
target_link_libraries(maif_kernel_fast INTERFACE maif_kernel)
target_compile_options(maif_kernel_fast INTERFACE ${maif_fast_opt} $<$<BOOL:${MAIF_KERNEL_MARCH}>:-march=${MAIF_KERNEL_MARCH}>)

# The C interface (include/maif/maif.h): maif_c holds PAIF, BPC and the MAIF dispatcher; each model's
# part is a library of its own (maif_add_c_model, cmake/MaifModel.cmake). No exceptions, no RTTI, and
# -ffp-contract=off: its float results are the same bits on every IEEE target (data/golden/).
add_library(maif_c STATIC c_abi/maif_c.cpp)
target_link_libraries(maif_c PUBLIC maif_kernel PRIVATE $<BUILD_INTERFACE:maif_warnings>)
target_compile_options(maif_c PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off)
set_target_properties(maif_c PROPERTIES EXPORT_NAME c)

set(MAIF_KERNEL_TARGET maif_kernel PARENT_SCOPE)
set(MAIF_C_TARGET maif_c PARENT_SCOPE)
set(MAIF_C_ABI_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/c_abi PARENT_SCOPE)
