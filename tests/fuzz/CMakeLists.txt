# Fuzzing the readers of every file format the project reads, and the CLI's value parsers (libFuzzer).
#   fuzz_safetensors  safetensors files and the model/checkpoint readers (nets/src/safetensors.cpp, model_io.cpp)
#   fuzz_npy          .npy arrays (nets/src/npy.cpp)
#   fuzz_dataset      a dataset's meta.json + three .npy files (nets/src/dataset.cpp)
#   fuzz_urdf         URDF loading (plant_ode/src/arm_description.cpp)
#   fuzz_cli          the `maif` flags' value parsers (app/cli_parsing.cpp)
#   fuzz_golden       golden-trace files and their replay (kernel/golden/, with the fixture32 model)
# Seed corpora: corpus/<target>/, written by maif-fuzz-seeds (make_seeds.cpp) from the project's own
# writers; the test fuzz_corpus_is_current checks that the committed files are its output. fuzz_golden's
# seeds are short traces recorded by maif-golden (golden_seeds/, checked by ctest golden_fuzz_seeds_check).
# The targets are built with -DMAIF_FUZZ=ON by clang (see the root CMakeLists) as `maif_fuzzers`;
# .ci/setup test runs each for 30 s: ./fuzz_X -max_total_time=30 NEW_DIR tests/fuzz/corpus/X

add_executable(maif-fuzz-seeds make_seeds.cpp)
target_link_libraries(maif-fuzz-seeds PRIVATE maif_warnings maif_nets maif_atomic_file)
add_test(NAME fuzz_corpus_is_current
         COMMAND ${CMAKE_COMMAND} -DSEEDS=$<TARGET_FILE:maif-fuzz-seeds> -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/corpus_check -P ${CMAKE_CURRENT_SOURCE_DIR}/check_corpus.cmake)

if(MAIF_FUZZ)
  add_custom_target(maif_fuzzers)
  function(maif_add_fuzzer name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE maif_warnings)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(maif_fuzzers ${name})
  endfunction()
  maif_add_fuzzer(fuzz_safetensors fuzz_safetensors.cpp)
  target_link_libraries(fuzz_safetensors PRIVATE maif_nets)
  maif_add_fuzzer(fuzz_npy fuzz_npy.cpp)
  target_link_libraries(fuzz_npy PRIVATE maif_nets)
  maif_add_fuzzer(fuzz_dataset fuzz_dataset.cpp)
  target_link_libraries(fuzz_dataset PRIVATE maif_nets)
  maif_add_fuzzer(fuzz_urdf fuzz_urdf.cpp)
  target_link_libraries(fuzz_urdf PRIVATE maif_plant)
  maif_add_fuzzer(fuzz_cli fuzz_cli.cpp ${PROJECT_SOURCE_DIR}/app/cli_parsing.cpp)
  target_include_directories(fuzz_cli PRIVATE ${PROJECT_SOURCE_DIR}/app)
  target_link_libraries(fuzz_cli PRIVATE Eigen3::Eigen)
  if(TARGET maif_c_fixture32 AND TARGET maif_golden_maif_q16)
    maif_add_fuzzer(fuzz_golden fuzz_golden.cpp)
    target_link_libraries(fuzz_golden PRIVATE maif_golden_check maif_golden_maif_q16 maif_c_fixture32)
  endif()
endif()
