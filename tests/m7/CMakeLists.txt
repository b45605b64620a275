# The Cortex-M7 golden image (kernel/cmake/arm-none-eabi-cortex-m7.cmake, -DMAIF_BUILD_M7_GOLDEN=ON)
# and its ctest under QEMU (mps2-an500, semihosting for the files and the output).
if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "tests/m7 is built with the arm-none-eabi toolchain file")
endif()
enable_language(C)
add_executable(maif_m7_golden m7_golden_main.cpp ${PROJECT_SOURCE_DIR}/tests/mps2/startup.c)
target_link_libraries(maif_m7_golden PRIVATE maif_golden_check maif_c_fixture32 maif_model_fixture32 maif_warnings)
target_compile_definitions(maif_m7_golden PRIVATE MAIF_GOLDEN_DIR="${MAIF_DATA_DIR}/golden")
target_include_directories(maif_m7_golden PRIVATE ${PROJECT_SOURCE_DIR}/tests/mps2)
# The harness's own instruction counts instantiate the kernel's templates (Maif<float, fixture32>) that
# the C interface's replayed step instantiates too: the same functions, which the linker keeps one copy
# of. Compiled with FMA contraction (the M7 has VFMA), the harness's copy could be the one the golden
# replay runs, and the replay would no longer be the pinned -ffp-contract=off build (a GEMM the compiler
# kept out of line did exactly that). So the harness pins it as well.
target_compile_options(maif_m7_golden PRIVATE -ffp-contract=off)
target_link_options(maif_m7_golden PRIVATE --specs=rdimon.specs -nostartfiles
                    -T${PROJECT_SOURCE_DIR}/tests/mps2/mps2.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/maif_m7_golden.map)
set_target_properties(maif_m7_golden PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${PROJECT_SOURCE_DIR}/tests/mps2/mps2.ld)
# The fixed-point MAIF's trace (data/golden/maif_q16.golden) and integer-only run (tests/m3/maif_q16_run.hpp), when this tree generated the
# quantised fixture (it does whenever the host maif-codegen is given).
if(TARGET maif_model_fixture32_q16)
  target_link_libraries(maif_m7_golden PRIVATE maif_model_fixture32_q16 maif_golden_maif_q16)
  target_compile_definitions(maif_m7_golden PRIVATE MAIF_M7_HAS_Q16)
  target_include_directories(maif_m7_golden PRIVATE ${PROJECT_SOURCE_DIR}/tests/m3)
endif()

find_program(MAIF_QEMU_ARM qemu-system-arm)
if(MAIF_QEMU_ARM)
  enable_testing()
  add_test(NAME m7_golden_qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${MAIF_QEMU_ARM} -DIMAGE=$<TARGET_FILE:maif_m7_golden> -DMACHINE=mps2-an500
            -DCPU=cortex-m7 "-DPASS=m7-golden: ALL PASSED" -P ${PROJECT_SOURCE_DIR}/tests/mps2/run_qemu.cmake)
endif()

add_test(NAME m7_kernel_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} "-DLIBS=$<TARGET_FILE:maif_c>;$<TARGET_FILE:maif_c_fixture32>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)

# No fused multiply-add in any function of ours in the golden image (check_pinned_image.cmake): the
# replay runs the pinned arithmetic whichever object's copy of a kernel template the linker kept.
add_test(NAME m7_golden_pinned_image
  COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:maif_m7_golden>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pinned_image.cmake)

# The installed cross package from an outside project: this build installed into a scratch prefix,
# tests/consumer cross-built against it with the host's maif-codegen (imported by maifConfig.cmake).
add_test(NAME m7_consumer_package
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
          -DSOURCE=${PROJECT_SOURCE_DIR}/tests/consumer -DWEIGHTS=${MAIF_DATA_DIR}/golden/fixture32.safetensors
          -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE} -DCODEGEN=${MAIF_CODEGEN_EXECUTABLE}
          -P ${PROJECT_SOURCE_DIR}/tests/consumer/run_consumer.cmake)

# Firmware images of the fixed-point MAIF alone (m7_firmware_main.cpp: the controller, its model and
# start-up, no measurement harness), for the flash a firmware needs, checked against the fixed-point
# issue's bounds where they are met, and run under QEMU. The shipped mvae128 is generated once with
# both integer widths (struct mvae128_fw: int16 decoders, mvae128_fw_q8: int8; --gc-sections keeps the
# arrays an image reads). Compiled with -O2: at -O3 the kernel's code is 13 KB larger (inlining and
# unrolling), which puts the int8 image over 0.7 MB (709,972 B) for 4 % fewer instructions in the worst
# period sliced over 100; -Os saves 14 KB and costs 1.7x the instructions there (README, "Footprint").
# Linked with newlib-nano.
get_filename_component(maif_arm_bin ${CMAKE_CXX_COMPILER} DIRECTORY)
find_program(MAIF_ARM_SIZE arm-none-eabi-size HINTS ${maif_arm_bin} REQUIRED)
maif_generate_model(TARGET maif_m7_model_mvae128_fw NAME mvae128_fw WEIGHTS ${MAIF_DATA_DIR}/weights/mvae128.safetensors
                    QUANTIZE int16,int8)
function(maif_m7_firmware model header library)
  cmake_parse_arguments(F "" "LIMIT" "" ${ARGN})
  set(target maif_m7_firmware_${model})
  add_executable(${target} m7_firmware_main.cpp ${PROJECT_SOURCE_DIR}/tests/mps2/startup.c)
  target_link_libraries(${target} PRIVATE ${library} maif_warnings)
  target_compile_definitions(${target} PRIVATE MAIF_FIRMWARE_MODEL=${model}
                             MAIF_FIRMWARE_MODEL_HEADER="maif/model/${header}.hpp")
  target_compile_options(${target} PRIVATE -O2)
  target_link_options(${target} PRIVATE --specs=nano.specs --specs=rdimon.specs -nostartfiles
                      -T${PROJECT_SOURCE_DIR}/tests/mps2/mps2.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${target}.map)
  set_target_properties(${target} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${PROJECT_SOURCE_DIR}/tests/mps2/mps2.ld)
  set(limit_arg "")
  if(F_LIMIT)
    set(limit_arg -DLIMIT=${F_LIMIT})
  endif()
  add_test(NAME m7_firmware_${model}_flash
    COMMAND ${CMAKE_COMMAND} -DSIZE=${MAIF_ARM_SIZE} -DIMAGE=$<TARGET_FILE:${target}> -DNAME=${target} ${limit_arg}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_flash.cmake)
  if(MAIF_QEMU_ARM)
    add_test(NAME m7_firmware_${model}_qemu
      COMMAND ${CMAKE_COMMAND} -DQEMU=${MAIF_QEMU_ARM} -DIMAGE=$<TARGET_FILE:${target}> -DMACHINE=mps2-an500
              -DCPU=cortex-m7 "-DPASS=m7-firmware: .*PASS" -P ${PROJECT_SOURCE_DIR}/tests/mps2/run_qemu.cmake)
  endif()
endfunction()
# The fixed-point issue's flash bounds: 0.7 MB (int8), met; 1.2 MB (int16): not met (the int16
# decoders alone are 1.19 MB), so that image's flash is reported, not bounded.
maif_m7_firmware(mvae128_fw_q8 mvae128_fw maif_m7_model_mvae128_fw LIMIT 700000)
maif_m7_firmware(mvae128_fw mvae128_fw maif_m7_model_mvae128_fw)
if(TARGET maif_model_fixture32_q16)
  maif_m7_firmware(fixture32_q16 fixture32_q16 maif_model_fixture32_q16)
endif()

# Opt-in (-DMAIF_M7_MVAE128=ON, needs data/weights/mvae128.safetensors): the shipped mvae128 MAIF's
# instructions per control period under QEMU, joint-only, unsliced and sliced (m7_mvae128_main.cpp); a
# measurement, not in the CI's M7 stage (its cross-compile of the 2.6 MB of weights takes about a minute).
# MAIF_M7_MVAE128_FC_INT16_ROWS=N generates the model with maif-codegen --fc-int16-rows N (262144: the
# FC 256 -> 2048 as int16 rows, 1 MiB instead of 2), for the flash figure of a 2 MB part.
option(MAIF_M7_MVAE128 "Cortex-M7 image measuring the shipped mvae128 MAIF per control period" OFF)
set(MAIF_M7_MVAE128_FC_INT16_ROWS "" CACHE STRING "maif-codegen --fc-int16-rows for the mvae128 M7 image (empty: off)")
# MAIF_M7_MVAE128_QUANTIZE=int16|int8 adds the fixed-point MAIF over mvae128's integer decoders to the
# image; MAIF_M7_MVAE128_FIXED_ONLY leaves the float MAIF out (the fixed-point firmware's flash).
set(MAIF_M7_MVAE128_QUANTIZE "" CACHE STRING "maif-codegen --quantize for the mvae128 M7 image (empty: float only)")
option(MAIF_M7_MVAE128_FIXED_ONLY "the mvae128 M7 image runs only the fixed-point MAIF" OFF)
if(MAIF_M7_MVAE128)
  maif_generate_model(TARGET maif_m7_model_mvae128 NAME mvae128 WEIGHTS ${MAIF_DATA_DIR}/weights/mvae128.safetensors
                      FC_INT16_ROWS "${MAIF_M7_MVAE128_FC_INT16_ROWS}" QUANTIZE "${MAIF_M7_MVAE128_QUANTIZE}")
  add_executable(maif_m7_mvae128 m7_mvae128_main.cpp ${PROJECT_SOURCE_DIR}/tests/mps2/startup.c)
  target_link_libraries(maif_m7_mvae128 PRIVATE maif_m7_model_mvae128 maif_warnings)
  if(MAIF_M7_MVAE128_QUANTIZE)
    target_compile_definitions(maif_m7_mvae128 PRIVATE MAIF_M7_MVAE128_FIXED)
    if(MAIF_M7_MVAE128_FIXED_ONLY)
      target_compile_definitions(maif_m7_mvae128 PRIVATE MAIF_M7_MVAE128_FIXED_ONLY)
    endif()
  endif()
  target_include_directories(maif_m7_mvae128 PRIVATE ${PROJECT_SOURCE_DIR}/tests/mps2)
  target_link_options(maif_m7_mvae128 PRIVATE --specs=rdimon.specs -nostartfiles
                      -T${PROJECT_SOURCE_DIR}/tests/mps2/mps2.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/maif_m7_mvae128.map)
  set_target_properties(maif_m7_mvae128 PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${PROJECT_SOURCE_DIR}/tests/mps2/mps2.ld)
  if(MAIF_QEMU_ARM)
    add_test(NAME m7_mvae128_icount
      COMMAND ${CMAKE_COMMAND} -DQEMU=${MAIF_QEMU_ARM} -DIMAGE=$<TARGET_FILE:maif_m7_mvae128> -DMACHINE=mps2-an500
              -DCPU=cortex-m7 "-DPASS=m7-mvae128: DONE" -P ${PROJECT_SOURCE_DIR}/tests/mps2/run_qemu.cmake)
    set_tests_properties(m7_mvae128_icount PROPERTIES LABELS measurement)
  endif()
endif()
