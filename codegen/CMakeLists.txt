# maif-codegen: safetensors weights -> one C++ header with the decoders' weights baked in (see
# maif_codegen.cpp). maif-random-model: a seeded randomly initialised model file, the fixture that the
# tests and benchmarks compile until trained weights exist.
# MAIF_HOST_TOOLS_DIR: another build tree's codegen/ folder whose two tools this tree runs instead of
# compiling its own. The CI's ASan+UBSan tree takes the Release tree's: compiled there with ASan and
# libFuzzer's coverage they cost 53 s of CPU (a third of that tree's compile beyond its suites), and what
# of them reads outside input (the safetensors reader in maif_nets) is fuzzed and sanitized there anyway.
set(MAIF_HOST_TOOLS_DIR "" CACHE PATH "A build tree's codegen/ folder with maif-codegen and maif-random-model to run instead of building them")
if(MAIF_HOST_TOOLS_DIR)
  foreach(tool maif-codegen maif-random-model)
    if(NOT EXISTS ${MAIF_HOST_TOOLS_DIR}/${tool})
      message(FATAL_ERROR "MAIF_HOST_TOOLS_DIR: no ${MAIF_HOST_TOOLS_DIR}/${tool} (build that tree first)")
    endif()
    add_executable(${tool} IMPORTED GLOBAL)  # GLOBAL: tests/ and the models name them too
    set_target_properties(${tool} PROPERTIES IMPORTED_LOCATION ${MAIF_HOST_TOOLS_DIR}/${tool})
  endforeach()
else()
  add_executable(maif-codegen maif_codegen.cpp quantize.cpp int16_rows.cpp)
  target_link_libraries(maif-codegen PRIVATE maif_warnings maif_nets CLI11::CLI11)
  set_target_properties(maif-codegen PROPERTIES EXPORT_NAME codegen)

  add_executable(maif-random-model random_model.cpp)
  target_link_libraries(maif-random-model PRIVATE maif_warnings maif_nets CLI11::CLI11)
endif()

# maif_random_model(TARGET target NAME ident ARCHITECTURE arch SEED seed): a generated model from
# maif-random-model's fixture weights, written in the build tree.
function(maif_random_model)
  cmake_parse_arguments(M "" "TARGET;NAME;ARCHITECTURE;SEED" "" ${ARGN})
  set(weights ${CMAKE_BINARY_DIR}/generated/weights/${M_NAME}.safetensors)
  add_custom_command(OUTPUT ${weights}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated/weights
    COMMAND maif-random-model --architecture ${M_ARCHITECTURE} --seed ${M_SEED} --out ${weights}
    DEPENDS maif-random-model
    COMMENT "maif-random-model: ${M_NAME} (${M_ARCHITECTURE}, seed ${M_SEED})"
    VERBATIM)
  maif_generate_model(TARGET ${M_TARGET} NAME ${M_NAME} WEIGHTS ${weights})
endfunction()

# The small golden fixture (fixture32): generated from the weights file committed in data/golden/.
maif_generate_model(TARGET maif_model_fixture32 NAME fixture32 WEIGHTS ${MAIF_DATA_DIR}/golden/fixture32.safetensors)
maif_add_c_model(TARGET maif_c_fixture32 MODEL maif_model_fixture32 NAME fixture32)
# Its integer forms (maif-codegen --quantize): the fixed-point decoders' and MAIF's test fixtures.
maif_generate_model(TARGET maif_model_fixture32_q16 NAME fixture32_q16 QUANTIZE int16
                    WEIGHTS ${MAIF_DATA_DIR}/golden/fixture32.safetensors)
maif_generate_model(TARGET maif_model_fixture32_q8 NAME fixture32_q8 QUANTIZE int8
                    WEIGHTS ${MAIF_DATA_DIR}/golden/fixture32.safetensors)
if(MAIF_KERNEL_ONLY)
  return()
endif()
# fixture32 with every decoder FC layer as int16 rows (maif-codegen --fc-int16-rows 1): tests/maif's
# int16-rows checks.
maif_generate_model(TARGET maif_model_fixture32_rows NAME fixture32_rows FC_INT16_ROWS 1
                    WEIGHTS ${MAIF_DATA_DIR}/golden/fixture32.safetensors)

# Randomly initialised models of both architectures: what the kernel's tests and maif-bench compile.
maif_random_model(TARGET maif_model_mvae128_random NAME mvae128_random ARCHITECTURE mvae128 SEED 20211)
maif_random_model(TARGET maif_model_paper_random NAME paper_random ARCHITECTURE paper SEED 20212)
# A small one with the precision fusion: the kernel's start-up encoder against the trainer's (tests/maif).
maif_random_model(TARGET maif_model_fixture32p_random NAME fixture32p_random ARCHITECTURE fixture32p SEED 20213)
maif_random_model(TARGET maif_model_fixture32pn_random NAME fixture32pn_random ARCHITECTURE fixture32pn SEED 20214)
maif_random_model(TARGET maif_model_fixture32ps_random NAME fixture32ps_random ARCHITECTURE fixture32ps SEED 20215)

# The shipped trained model, once data/weights/mvae128.safetensors exists (issue 5). Not in the
# sanitizer/fuzzer tree: none of its suites needs it, and its 10 MB generated source compiled with
# ASan instrumentation was the largest single cost of that tree.
# MAIF_MODEL_WEIGHTS points a build tree at another trained file of mvae128's decoder shapes (an
# experiment: `maif sim` and the C interface then run it, still as struct mvae128; the golden trace
# of the shipped model then fails, as it should).
set(MAIF_MODEL_WEIGHTS ${MAIF_DATA_DIR}/weights/mvae128.safetensors CACHE FILEPATH
    "the trained MVAE that the app, the C interface and the benchmarks compile in")
if(EXISTS ${MAIF_MODEL_WEIGHTS} AND NOT MAIF_SANITIZE AND NOT MAIF_FUZZ)
  # With its int16 form (maif-codegen --quantize int16) for `maif sim --precision q16` and its int8 form
  # (struct mvae128_q8, same header) for `--precision q8`: the float arrays are the same, so the float
  # kernel and its golden trace do not change.
  maif_generate_model(TARGET maif_model_mvae128 NAME mvae128 QUANTIZE int16,int8 WEIGHTS ${MAIF_MODEL_WEIGHTS})
  maif_add_c_model(TARGET maif_c_mvae128 MODEL maif_model_mvae128 NAME mvae128)
endif()
