# Golden traces (data/golden/): the reader's refusals and the recorder (test_golden_files.cpp), and
# `maif-golden check` over each committed trace. The shipped model's trace has its own test: when the
# model is retrained, re-record it (data/golden/README.md):  cmake --build build --target maif_golden_record
maif_add_doctest(NAME golden_tests SOURCES test_golden_files.cpp
  LIBS maif_golden_tool maif_c_fixture32)
target_compile_definitions(golden_tests PRIVATE MAIF_GOLDEN_EXE="$<TARGET_FILE:maif-golden>")
add_dependencies(golden_tests maif-golden)

set(golden ${PROJECT_SOURCE_DIR}/data/golden)
add_test(NAME golden_check COMMAND maif-golden check ${golden}/paif.golden ${golden}/bpc.golden
                                   ${golden}/maif_fixture32.golden)
if(TARGET maif_c_mvae128)
  add_test(NAME golden_check_mvae128 COMMAND maif-golden check ${golden}/maif_mvae128.golden)
endif()
