# CMake toolchain file: arm-none-eabi GCC for a Cortex-M7 with its double-precision FPU (fpv5-d16),
# hard-float ABI, Thumb-2 (Debian: gcc-arm-none-eabi, libstdc++-arm-none-eabi-newlib).
#   cmake -S . -B build-m7 -DCMAKE_TOOLCHAIN_FILE=kernel/cmake/arm-none-eabi-cortex-m7.cmake \
#         -DMAIF_KERNEL_ONLY=ON -DMAIF_CODEGEN_EXECUTABLE=<host build>/codegen/maif-codegen
# No -ffast-math (the kernel refuses it) and no -ffp-contract setting here: the C interface and the
# golden replay pin -ffp-contract=off themselves.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# Compiler checks link a static library, not an executable (no startup code or linker script yet).
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(MAIF_M7_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
set(CMAKE_C_FLAGS_INIT "${MAIF_M7_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${MAIF_M7_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${MAIF_M7_CPU_FLAGS} -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
