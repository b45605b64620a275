# CMake toolchain file: arm-none-eabi GCC for a Cortex-M3, a core without an FPU: soft-float ABI,
# Thumb-2 (Debian: gcc-arm-none-eabi, libstdc++-arm-none-eabi-newlib). Used by the fixed-point golden
# image (tests/m3), which must link no floating-point helper at all:
#   cmake -S . -B build-m3 -DCMAKE_TOOLCHAIN_FILE=kernel/cmake/arm-none-eabi-cortex-m3.cmake \
#         -DMAIF_KERNEL_ONLY=ON -DMAIF_BUILD_NETS=OFF -DMAIF_BUILD_M3_GOLDEN=ON
set(CMAKE_SYSTEM_PROCESSOR cortex-m3)
set(MAIF_ARM_CPU_FLAGS "-mcpu=cortex-m3 -mthumb -mfloat-abi=soft")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
