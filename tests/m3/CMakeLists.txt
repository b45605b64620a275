# The Cortex-M3 fixed-point golden image (kernel/cmake/arm-none-eabi-cortex-m3.cmake,
# -DMAIF_BUILD_M3_GOLDEN=ON): the Q15.16 PAIF and BPC traces replayed under QEMU (mps2-an385), and the
# image inspected for floating point. Builds only this image (no model, no codegen, no C interface).
if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "tests/m3 is built with the arm-none-eabi toolchain file")
endif()
enable_language(C)
set(mps2 ${PROJECT_SOURCE_DIR}/tests/mps2)
find_program(MAIF_QEMU_ARM qemu-system-arm)

# maif_m3_image(NAME name SOURCE main.cpp PASS "line" LIBS ...): one bare-metal image for mps2-an385
# (startup, linker script, newlib-nano, whose printf has no floating-point conversions unless asked for
# with -u _printf_float), its run under QEMU (passes when the image prints PASS) and the check that its
# code holds no floating point.
function(maif_m3_image)
  cmake_parse_arguments(I "" "NAME;SOURCE;PASS" "LIBS" ${ARGN})
  add_executable(${I_NAME} ${I_SOURCE} ${mps2}/startup.c)
  target_link_libraries(${I_NAME} PRIVATE ${I_LIBS} maif_warnings)
  target_include_directories(${I_NAME} PRIVATE ${mps2} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${I_NAME} PRIVATE --specs=nano.specs --specs=rdimon.specs -nostartfiles -T${mps2}/mps2.ld
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${I_NAME}.map)
  set_target_properties(${I_NAME} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${mps2}/mps2.ld)
  if(MAIF_QEMU_ARM)
    add_test(NAME ${I_NAME}_qemu
      COMMAND ${CMAKE_COMMAND} -DQEMU=${MAIF_QEMU_ARM} -DIMAGE=$<TARGET_FILE:${I_NAME}> -DMACHINE=mps2-an385
              -DCPU=cortex-m3 "-DPASS=${I_PASS}" -P ${mps2}/run_qemu.cmake)
  endif()
  add_test(NAME ${I_NAME}_has_no_float
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:${I_NAME}>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_float.cmake)
endfunction()

# The Q15.16 PAIF and BPC traces.
maif_m3_image(NAME maif_m3_golden SOURCE m3_golden_main.cpp PASS "m3-golden: ALL PASSED" LIBS maif_golden_fixed)
target_compile_definitions(maif_m3_golden PRIVATE MAIF_GOLDEN_DIR="${MAIF_DATA_DIR}/golden")
# With the quantised fixture (a host maif-codegen given): the MAIF-Q16 trace too.
if(TARGET maif_golden_maif_q16)
  target_link_libraries(maif_m3_golden PRIVATE maif_golden_maif_q16)
  target_compile_definitions(maif_m3_golden PRIVATE MAIF_GOLDEN_HAS_MAIF_Q16)
endif()
# The fixed-point MAIF (fixture32_q16, int16 decoders): needs the quantised model, i.e. a host
# maif-codegen (-DMAIF_CODEGEN_EXECUTABLE=...); the same run's hash as the x86-64 test, and no float.
if(TARGET maif_model_fixture32_q16)
  maif_m3_image(NAME maif_m3_maif SOURCE m3_maif_main.cpp PASS "m3-maif: ALL PASSED" LIBS maif_model_fixture32_q16)
  set(maif_m3_maif_image maif_m3_maif)
endif()
# The check must see floating point where there is some.
add_library(maif_m3_float_canary STATIC float_canary.c)
add_test(NAME m3_no_float_check_detects_float
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:maif_m3_float_canary>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_float.cmake)
set_tests_properties(m3_no_float_check_detects_float PROPERTIES WILL_FAIL TRUE)
add_custom_target(maif_m3_checks ALL DEPENDS maif_m3_golden maif_m3_float_canary ${maif_m3_maif_image})
