# tests of the MAIF kernel (kernel/include/maif/kernel/{decoder_layers,decoder,maif}.hpp) and of the
# codegen (codegen/). The generated random-init models come from codegen/CMakeLists.txt.

# Layer-level numerics and the model contract on small fixtures (a tiny model runs the MAIF step): fast,
# no generated model. Built with the real-time flags
# (maif_kernel_fast: -O3 -march=MAIF_KERNEL_MARCH), so that the vector path maif-bench times is the one
# tested here; maif_model_tests below runs the same kernel built with the default flags.
maif_add_doctest(NAME maif_layer_tests SOURCES test_decoder_layers.cpp test_shifted_gemm_rows.cpp test_decoder_workspace.cpp test_model_contract.cpp
  test_int16_rows.cpp
  LIBS maif_kernel_fast maif_nets_architecture
  LABELS sanitize FILE_BY_FILE)
# Its bit-for-bit comparison of two call sites of the same activation derivative (1 - y^2 of tanh_relu)
# needs both to round alike: no contraction into a fused multiply-add in one and not the other.
set_source_files_properties(test_decoder_workspace.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# The kernel with both generated models side by side, against the trainer's layers; the no-exceptions build.
add_library(maif_no_exceptions_maif STATIC no_exceptions_maif.cpp)
target_compile_options(maif_no_exceptions_maif PRIVATE -fno-exceptions -fno-rtti)
target_compile_definitions(maif_no_exceptions_maif PRIVATE MAIF_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(maif_no_exceptions_maif PRIVATE maif_warnings maif_model_mvae128_random maif_model_paper_random)

# Not in the ASan+UBSan tree: the two full-size models make it the slowest suite there (31 s of a
# 35 s sanitizer run, plus their build); the same kernel templates run under the sanitizers on the
# small fixtures of maif_layer_tests (every layer kind, both paths, the MAIF step).
maif_add_doctest(NAME maif_model_tests FILE_BY_FILE
  SOURCES test_decoder_vs_trainer.cpp test_maif_step.cpp test_no_exceptions_maif.cpp test_int16_rows.cpp
  LIBS maif_nets maif_model_mvae128_random maif_model_paper_random maif_model_fixture32p_random maif_model_fixture32pn_random maif_model_fixture32ps_random maif_no_exceptions_maif
       maif_model_fixture32 maif_model_fixture32_rows)
# test_int16_rows.cpp runs in both: here with the default flags (the generic fast loops) and fixture32's
# generated rows (maif-codegen --fc-int16-rows 1), in maif_layer_tests with the real-time flags (the vector kernels).
target_compile_definitions(maif_model_tests PRIVATE MAIF_INT16_ROWS_MODELS=1)

maif_add_doctest(NAME maif_codegen_tests SOURCES test_codegen.cpp LIBS maif_nets nlohmann_json::nlohmann_json)
target_compile_definitions(maif_codegen_tests PRIVATE MAIF_CODEGEN_EXE="$<TARGET_FILE:maif-codegen>")
add_dependencies(maif_codegen_tests maif-codegen maif_model_paper_random)

# maif-bench's libtorch decoders (bench/torch_decoders.hpp) against the trainer's, only where CMake
# found libtorch (bench/CMakeLists.txt). The model libraries are linked for their weights files only.
if(TARGET maif_torch_decoders)
  maif_add_doctest(NAME maif_torch_decoder_tests SOURCES test_torch_decoders.cpp
    LIBS maif_torch_decoders maif_nets maif_model_mvae128_random maif_model_paper_random)
endif()

# The torque contract of PAIF, BPC and MAIF (fixture model) over 10^6 random, partly absurd inputs each.
maif_add_doctest(NAME torque_contract_property_tests SOURCES test_torque_contract_property.cpp
  LIBS maif_kernel maif_nets_architecture)

# The integer decoders (maif-codegen --quantize) against their float weights, on fixture32 as int16 and int8.
maif_add_doctest(NAME maif_quantized_decoder_tests SOURCES test_quantized_decoder.cpp
  LIBS maif_model_fixture32_q16 maif_model_fixture32_q8)
# The same with the real-time flags: on a host with AVX-512 the fast path's transposed convolutions run
# quantized_avx512.hpp's inner loops, which must give the reference's bits too (the default-flag build
# above checks the generic fast loops).
maif_add_doctest(NAME maif_quantized_decoder_native_tests SOURCES test_quantized_decoder.cpp
  LIBS maif_kernel_fast maif_model_fixture32_q16 maif_model_fixture32_q8)
maif_add_doctest(NAME maif_fixed_tests SOURCES test_maif_fixed.cpp LIBS maif_model_fixture32_q16)
target_include_directories(maif_fixed_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/m3)
if(TARGET maif_model_mvae128)
  maif_add_doctest(NAME maif_quantized_mvae128_tests SOURCES test_quantized_mvae128.cpp
    LIBS maif_kernel_fast maif_model_mvae128)
endif()

# MAIF's time-sliced visual pathway (maif.hpp, sliced_decoder.hpp) on fixture32. -ffp-contract=off: its
# reference-path case compares the sliced and the unsliced sums bit for bit.
maif_add_doctest(NAME maif_sliced_visual_tests SOURCES test_sliced_visual.cpp
  LIBS maif_model_fixture32 maif_model_fixture32_q16)
target_compile_options(maif_sliced_visual_tests PRIVATE -ffp-contract=off)
