# cmake -DSEEDS=maif-fuzz-seeds -DSOURCE=<source dir> -DOUT=<scratch dir> -P check_corpus.cmake
# Regenerates the seed corpora and fails unless every file equals the committed tests/fuzz/corpus.
execute_process(COMMAND ${SEEDS} ${OUT} ${SOURCE} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "maif-fuzz-seeds failed (${rc})")
endif()
set(committed ${SOURCE}/tests/fuzz/corpus)
file(GLOB_RECURSE made RELATIVE ${OUT} ${OUT}/*)
file(GLOB_RECURSE kept RELATIVE ${committed} ${committed}/*)
list(SORT made)
list(SORT kept)
if(NOT made STREQUAL kept)
  message(FATAL_ERROR "tests/fuzz/corpus lists other files than maif-fuzz-seeds writes:\n  made: ${made}\n  kept: ${kept}\n"
                      "regenerate: maif-fuzz-seeds tests/fuzz/corpus .")
endif()
foreach(f IN LISTS made)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}/${f} ${committed}/${f} RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "tests/fuzz/corpus/${f} differs from maif-fuzz-seeds' output; regenerate: "
                        "maif-fuzz-seeds tests/fuzz/corpus .")
  endif()
endforeach()
list(LENGTH made count)
message(STATUS "tests/fuzz/corpus: all ${count} files match maif-fuzz-seeds")
