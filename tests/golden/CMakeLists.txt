# Golden traces (data/golden/): the reader's refusals and the recorder (test_golden_files.cpp), and
# `maif-golden check` over each committed trace. The shipped model's trace has its own test: when the
# model is retrained, re-record it (data/golden/README.md):  cmake --build build --target maif_golden_record
maif_add_doctest(NAME golden_tests SOURCES test_golden_files.cpp
  LIBS maif_golden_tool maif_c_fixture32
  LABELS sanitize)
target_compile_definitions(golden_tests PRIVATE MAIF_GOLDEN_EXE="$<TARGET_FILE:maif-golden>")
add_dependencies(golden_tests maif-golden)

set(golden ${PROJECT_SOURCE_DIR}/data/golden)
add_test(NAME golden_check COMMAND maif-golden check ${golden}/paif.golden ${golden}/bpc.golden
                                   ${golden}/maif_fixture32.golden ${golden}/paif_q16.golden ${golden}/bpc_q16.golden
                                   ${golden}/maif_q16.golden)
# The golden fuzzer's seeds (tests/fuzz/golden_seeds: `maif-golden record NAME --steps 24`) must stay
# valid traces of the current kernel, so they are checked like the committed ones; --steps is range-checked.
set(seeds ${PROJECT_SOURCE_DIR}/tests/fuzz/golden_seeds)
add_test(NAME golden_fuzz_seeds_check COMMAND maif-golden check ${seeds}/paif.golden ${seeds}/bpc.golden
                                              ${seeds}/maif_fixture32.golden ${seeds}/paif_q16.golden ${seeds}/bpc_q16.golden
                                              ${seeds}/maif_q16.golden)
add_test(NAME golden_record_refuses_bad_steps
         COMMAND maif-golden record paif --out ${CMAKE_CURRENT_BINARY_DIR}/refused.golden --steps 0)
set_tests_properties(golden_record_refuses_bad_steps PROPERTIES WILL_FAIL TRUE)

# The fixed-point traces replayed by a build at -O3 -march=native (its own copy of the replay and the
# kernels): the same bits as the recording, which the Cortex-M3 image also replays (tests/m3).
add_executable(maif_golden_fixed_native fixed_replay_main.cpp ${PROJECT_SOURCE_DIR}/kernel/golden/golden_format.cpp
               ${PROJECT_SOURCE_DIR}/kernel/golden/golden_fixed_check.cpp
               ${PROJECT_SOURCE_DIR}/kernel/golden/golden_maif_fixed_check.cpp)
target_include_directories(maif_golden_fixed_native PRIVATE ${PROJECT_SOURCE_DIR}/kernel/golden)
target_link_libraries(maif_golden_fixed_native PRIVATE maif_kernel maif_model_fixture32_q16 maif_warnings)
target_compile_options(maif_golden_fixed_native PRIVATE -O3 -march=native)
add_test(NAME golden_fixed_native COMMAND maif_golden_fixed_native ${golden}/paif_q16.golden ${golden}/bpc_q16.golden
                                          ${golden}/maif_q16.golden)
if(TARGET maif_c_mvae128)
  add_test(NAME golden_check_mvae128 COMMAND maif-golden check ${golden}/maif_mvae128.golden)
endif()

# The same C interface built as the host's real-time path (maif_kernel_fast), next to the pinned one.
function(maif_native_c_model model name)
  add_library(maif_c_${name}_native STATIC ${MAIF_C_ABI_SOURCE_DIR}/maif_c_model.cpp)
  target_include_directories(maif_c_${name}_native PRIVATE ${MAIF_C_ABI_SOURCE_DIR})
  target_compile_definitions(maif_c_${name}_native PRIVATE MAIF_C_MODEL=${name}
    MAIF_C_MODEL_HEADER="maif/model/${name}.hpp" MAIF_C_SYMBOL=maif_model_${name}_native)
  target_compile_options(maif_c_${name}_native PRIVATE -fno-exceptions -fno-rtti)
  target_link_libraries(maif_c_${name}_native PUBLIC maif_c ${model} PRIVATE maif_kernel_fast)
endfunction()
maif_native_c_model(maif_model_fixture32 fixture32)
set(native_libs maif_c_fixture32_native maif_c_fixture32)
if(TARGET maif_c_mvae128)
  maif_native_c_model(maif_model_mvae128 mvae128)
  list(APPEND native_libs maif_c_mvae128_native maif_c_mvae128)
endif()
maif_add_doctest(NAME golden_native_fast_path_tests SOURCES test_native_fast_path.cpp
  LIBS maif_golden_tool ${native_libs})
if(TARGET maif_c_mvae128)
  target_compile_definitions(golden_native_fast_path_tests PRIVATE MAIF_GOLDEN_HAS_MVAE128)
endif()

# Where one executable links a pinned C interface (maif_c_<model>) beside real-time objects, the weak
# kernel functions both emit must be the same code (check_shared_weak.cmake: the linker keeps one copy for
# both, and the golden replay must run the pinned one). Checked for this suite's executable and for the
# `maif` command (the C interface of `maif golden` beside the app's real-time MAIF, maif_runtime).
set(pinned_c maif_c maif_c_fixture32)
set(native_c maif_c_fixture32_native)
if(TARGET maif_c_mvae128)
  list(APPEND pinned_c maif_c_mvae128)
  list(APPEND native_c maif_c_mvae128_native)
endif()
set(pinned_files ${pinned_c})
list(TRANSFORM pinned_files REPLACE "(.+)" "$<TARGET_FILE:\\1>")
set(native_files ${native_c})
list(TRANSFORM native_files REPLACE "(.+)" "$<TARGET_FILE:\\1>")
add_test(NAME golden_native_shared_weak
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} "-DPINNED=${pinned_files}"
          "-DOTHERS=${native_files}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_shared_weak.cmake)
if(TARGET maif_runtime)
  add_test(NAME maif_command_shared_weak
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} "-DPINNED=${pinned_files}"
            "-DOTHERS=$<TARGET_OBJECTS:maif_runtime>;$<TARGET_FILE:maif_app>;$<TARGET_FILE:maif_loop>"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_shared_weak.cmake)
endif()
# The check's own test: one inline function built at -O0 and at -O2 must be reported.
add_library(maif_weak_probe_a OBJECT weak_probe.cpp)
target_compile_definitions(maif_weak_probe_a PRIVATE MAIF_WEAK_PROBE_ENTRY=maif_weak_probe_a)
target_compile_options(maif_weak_probe_a PRIVATE -O0)
target_link_libraries(maif_weak_probe_a PRIVATE maif_warnings)
add_library(maif_weak_probe_b OBJECT weak_probe.cpp)
target_compile_definitions(maif_weak_probe_b PRIVATE MAIF_WEAK_PROBE_ENTRY=maif_weak_probe_b)
target_compile_options(maif_weak_probe_b PRIVATE -O2)
target_link_libraries(maif_weak_probe_b PRIVATE maif_warnings)
# Object libraries are built only for their users: a custom target that depends on both.
add_custom_target(maif_weak_probes ALL DEPENDS maif_weak_probe_a maif_weak_probe_b)
add_test(NAME golden_shared_weak_check_detects
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP} "-DPINNED=$<TARGET_OBJECTS:maif_weak_probe_a>"
          "-DOTHERS=$<TARGET_OBJECTS:maif_weak_probe_b>" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_shared_weak.cmake)
set_tests_properties(golden_shared_weak_check_detects PROPERTIES
  PASS_REGULAR_EXPRESSION "compiled differently.*weak_probe")

# `maif golden` is the same command inside the main tool.
if(TARGET maif)
  add_test(NAME maif_golden_subcommand COMMAND maif golden check ${golden}/paif.golden ${golden}/bpc.golden
                                               ${golden}/maif_fixture32.golden)
  add_test(NAME maif_golden_subcommand_refuses
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:maif> "-DARGS=golden check ${golden}/fixture32.safetensors"
            "-DWANT=not a maif golden file" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_refusal.cmake)
endif()
