# CMake toolchain file: arm-none-eabi GCC for a Cortex-M7 with its double-precision FPU (fpv5-d16),
# hard-float ABI, Thumb-2 (Debian: gcc-arm-none-eabi, libstdc++-arm-none-eabi-newlib).
#   cmake -S . -B build-m7 -DCMAKE_TOOLCHAIN_FILE=kernel/cmake/arm-none-eabi-cortex-m7.cmake \
#         -DMAIF_KERNEL_ONLY=ON -DMAIF_CODEGEN_EXECUTABLE=<host build>/codegen/maif-codegen
# No -ffast-math (the kernel refuses it) and no -ffp-contract setting here: the C interface and the
# golden replay pin -ffp-contract=off themselves.
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
set(MAIF_ARM_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
