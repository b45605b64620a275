# maif-codegen: safetensors weights -> one C++ header with the decoders' weights baked in (see
# maif_codegen.cpp). maif-random-model: a seeded randomly initialised model file, the fixture that the
# tests and benchmarks compile until trained weights exist.
add_executable(maif-codegen maif_codegen.cpp)
target_link_libraries(maif-codegen PRIVATE maif_warnings maif_nets CLI11::CLI11)

add_executable(maif-random-model random_model.cpp)
target_link_libraries(maif-random-model PRIVATE maif_warnings maif_nets CLI11::CLI11)

# maif_generate_model(TARGET target NAME ident WEIGHTS file.safetensors)
# Regenerates <build>/generated/<ident>/maif/model/<ident>.{hpp,cpp} whenever the weights file or
# maif-codegen changes, and defines the library `target`: the model's one object file (the .cpp holds
# every weight) plus the include path through which a consumer includes "maif/model/<ident>.hpp"
# (struct maif::model::<ident>, the MAIF kernel's Model argument). Link it; never compile the .cpp twice.
function(maif_generate_model)
  cmake_parse_arguments(M "" "TARGET;NAME;WEIGHTS" "" ${ARGN})
  if(NOT M_TARGET OR NOT M_NAME OR NOT M_WEIGHTS)
    message(FATAL_ERROR "maif_generate_model needs TARGET, NAME and WEIGHTS")
  endif()
  set(include_dir ${CMAKE_BINARY_DIR}/generated/${M_NAME})
  set(header ${include_dir}/maif/model/${M_NAME}.hpp)
  set(source ${include_dir}/maif/model/${M_NAME}.cpp)
  add_custom_command(OUTPUT ${header} ${source}
    COMMAND maif-codegen --weights ${M_WEIGHTS} --out ${include_dir}/maif/model --name ${M_NAME}
    DEPENDS ${M_WEIGHTS} maif-codegen
    COMMENT "maif-codegen: ${M_NAME} from ${M_WEIGHTS}"
    VERBATIM)
  add_library(${M_TARGET} STATIC ${source} ${header})
  target_include_directories(${M_TARGET} PUBLIC ${include_dir})
  target_link_libraries(${M_TARGET} PUBLIC maif_kernel PRIVATE maif_warnings)
  # Only constant data: no code to optimise, and no debug information worth the time.
  set_source_files_properties(${source} PROPERTIES COMPILE_OPTIONS "-O0;-g0")
endfunction()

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

# Randomly initialised models of both architectures: what the kernel's tests and maif-bench compile.
maif_random_model(TARGET maif_model_mvae128_random NAME mvae128_random ARCHITECTURE mvae128 SEED 20211)
maif_random_model(TARGET maif_model_paper_random NAME paper_random ARCHITECTURE paper SEED 20212)

# The shipped trained model, once data/weights/mvae128.safetensors exists (issue 5).
if(EXISTS ${MAIF_DATA_DIR}/weights/mvae128.safetensors)
  maif_generate_model(TARGET maif_model_mvae128 NAME mvae128 WEIGHTS ${MAIF_DATA_DIR}/weights/mvae128.safetensors)
endif()
