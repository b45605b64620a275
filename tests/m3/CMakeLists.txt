# The Cortex-M3 fixed-point golden image (kernel/cmake/arm-none-eabi-cortex-m3.cmake,
# -DMAIF_BUILD_M3_GOLDEN=ON): the Q15.16 PAIF and BPC traces replayed under QEMU (mps2-an385), and the
# image inspected for floating point. Builds only this image (no model, no codegen, no C interface).
if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "tests/m3 is built with the arm-none-eabi toolchain file")
endif()
enable_language(C)
set(mps2 ${PROJECT_SOURCE_DIR}/tests/mps2)
add_executable(maif_m3_golden m3_golden_main.cpp ${mps2}/startup.c)
target_link_libraries(maif_m3_golden PRIVATE maif_golden_fixed maif_warnings)
target_include_directories(maif_m3_golden PRIVATE ${mps2})
target_compile_definitions(maif_m3_golden PRIVATE MAIF_GOLDEN_DIR="${MAIF_DATA_DIR}/golden")
# newlib-nano: its printf has no floating-point conversions unless asked for (-u _printf_float).
target_link_options(maif_m3_golden PRIVATE --specs=nano.specs --specs=rdimon.specs -nostartfiles -T${mps2}/mps2.ld
                    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/maif_m3_golden.map)
set_target_properties(maif_m3_golden PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${mps2}/mps2.ld)

find_program(MAIF_QEMU_ARM qemu-system-arm)
if(MAIF_QEMU_ARM)
  add_test(NAME m3_golden_qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${MAIF_QEMU_ARM} -DIMAGE=$<TARGET_FILE:maif_m3_golden> -DMACHINE=mps2-an385
            -DCPU=cortex-m3 "-DPASS=m3-golden: ALL PASSED" -P ${mps2}/run_qemu.cmake)
endif()
add_test(NAME m3_image_has_no_float
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:maif_m3_golden>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_float.cmake)
# The fixed-point MAIF (fixture32_q16, int16 decoders): needs the quantised model, i.e. a host
# maif-codegen (-DMAIF_CODEGEN_EXECUTABLE=...); the same run's hash as the x86-64 test, and no float.
if(TARGET maif_model_fixture32_q16)
  add_executable(maif_m3_maif m3_maif_main.cpp ${mps2}/startup.c)
  target_link_libraries(maif_m3_maif PRIVATE maif_model_fixture32_q16 maif_warnings)
  target_include_directories(maif_m3_maif PRIVATE ${mps2} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(maif_m3_maif PRIVATE --specs=nano.specs --specs=rdimon.specs -nostartfiles -T${mps2}/mps2.ld
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/maif_m3_maif.map)
  set_target_properties(maif_m3_maif PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${mps2}/mps2.ld)
  if(MAIF_QEMU_ARM)
    add_test(NAME m3_maif_qemu
      COMMAND ${CMAKE_COMMAND} -DQEMU=${MAIF_QEMU_ARM} -DIMAGE=$<TARGET_FILE:maif_m3_maif> -DMACHINE=mps2-an385
              -DCPU=cortex-m3 "-DPASS=m3-maif: ALL PASSED" -P ${mps2}/run_qemu.cmake)
  endif()
  add_test(NAME m3_maif_image_has_no_float
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:maif_m3_maif>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_float.cmake)
  set(maif_m3_maif_image maif_m3_maif)
endif()
# The check must see floating point where there is some.
add_library(maif_m3_float_canary STATIC float_canary.c)
add_test(NAME m3_no_float_check_detects_float
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:maif_m3_float_canary>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_float.cmake)
set_tests_properties(m3_no_float_check_detects_float PROPERTIES WILL_FAIL TRUE)
add_custom_target(maif_m3_checks ALL DEPENDS maif_m3_golden maif_m3_float_canary ${maif_m3_maif_image})
