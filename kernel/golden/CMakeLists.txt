# Golden traces (data/golden/README.md): the file format and its bit-exact replay (maif_golden_check:
# stdio only, no heap; also what the Cortex-M7 image under QEMU runs), the recorder and the
# maif-golden tool (host). The replay is the C interface's code, which maif_c and maif_add_c_model
# build pinned (-ffp-contract=off, no -march); these files hold no float arithmetic of their own.
# maif_golden_fixed: the format's words and the fixed-point traces' replay (golden_fixed.hpp), integer
# arithmetic only: it is all a core without an FPU links (tests/m3), and needs no pinned flags.
add_library(maif_golden_fixed STATIC golden_format.cpp golden_fixed_check.cpp)
target_include_directories(maif_golden_fixed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(maif_golden_fixed PUBLIC maif_kernel PRIVATE maif_warnings)
target_compile_options(maif_golden_fixed PRIVATE -fno-exceptions -fno-rtti)
# maif_golden_maif_q16: the fixed-point MAIF's traces (golden_maif_fixed.hpp) over the fixture32_q16
# model, integer-only as maif_golden_fixed; only where the tree generated that model.
if(TARGET maif_model_fixture32_q16)
  add_library(maif_golden_maif_q16 STATIC golden_maif_fixed_check.cpp)
  target_link_libraries(maif_golden_maif_q16 PUBLIC maif_golden_fixed maif_model_fixture32_q16 PRIVATE maif_warnings)
  target_compile_options(maif_golden_maif_q16 PRIVATE -fno-exceptions -fno-rtti)
endif()
add_library(maif_golden_check STATIC golden_check.cpp)
target_include_directories(maif_golden_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(maif_golden_check PUBLIC maif_c maif_golden_fixed PRIVATE maif_warnings)
target_compile_options(maif_golden_check PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off)

if(CMAKE_CROSSCOMPILING OR NOT TARGET maif_c_fixture32)
  return()
endif()
add_library(maif_golden_tool STATIC golden_record.cpp golden_fixed_record.cpp golden_maif_fixed_record.cpp
            golden_tool.cpp)
target_link_libraries(maif_golden_tool PUBLIC maif_golden_check maif_golden_maif_q16 PRIVATE maif_warnings)
target_compile_options(maif_golden_tool PRIVATE -ffp-contract=off)

add_executable(maif-golden golden_tool_main.cpp)
target_link_libraries(maif-golden PRIVATE maif_golden_tool maif_c_fixture32 maif_warnings)
if(TARGET maif_c_mvae128)
  target_link_libraries(maif-golden PRIVATE maif_c_mvae128)
  target_compile_definitions(maif-golden PRIVATE MAIF_GOLDEN_HAS_MVAE128)
endif()

# Re-records every trace data/golden/ holds, with the models this build links (after a deliberate
# change of the kernel's arithmetic, or a retrained shipped model): one command,
#   cmake --build build --target maif_golden_record
set(golden_dir ${PROJECT_SOURCE_DIR}/data/golden)
set(record_commands
  COMMAND maif-golden record paif --out ${golden_dir}/paif.golden
  COMMAND maif-golden record bpc --out ${golden_dir}/bpc.golden
  COMMAND maif-golden record paif_q16 --out ${golden_dir}/paif_q16.golden
  COMMAND maif-golden record bpc_q16 --out ${golden_dir}/bpc_q16.golden
  COMMAND maif-golden record maif_q16 --out ${golden_dir}/maif_q16.golden
  COMMAND maif-golden record maif_fixture32 --out ${golden_dir}/maif_fixture32.golden)
if(TARGET maif_c_mvae128)
  list(APPEND record_commands COMMAND maif-golden record maif_mvae128 --out ${golden_dir}/maif_mvae128.golden)
endif()
add_custom_target(maif_golden_record ${record_commands} DEPENDS maif-golden VERBATIM
  COMMENT "re-recording data/golden/*.golden")
