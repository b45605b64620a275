# tests of the nets module (architecture, layers, MVAE, trainer, file formats)
maif_add_doctest(NAME nets_architecture_test SOURCES architecture_test.cpp LIBS maif_nets LABELS sanitize)
maif_add_doctest(NAME nets_layers_test SOURCES layers_test.cpp LIBS maif_nets LABELS sanitize)
maif_add_doctest(NAME nets_mvae_test SOURCES mvae_test.cpp LIBS maif_nets LABELS sanitize)
maif_add_doctest(NAME nets_formats_test SOURCES safetensors_test.cpp dataset_test.cpp dataset_motion_test.cpp atomic_file_test.cpp
  LIBS maif_nets LABELS sanitize)
maif_add_doctest(NAME nets_trainer_test SOURCES trainer_test.cpp LIBS maif_nets)

# The architecture header compiles for kernel code: no exceptions, no RTTI, shapes as constants.
add_library(nets_architecture_freestanding_check OBJECT architecture_freestanding.cpp)
target_link_libraries(nets_architecture_freestanding_check PRIVATE maif_warnings maif_nets_architecture)
target_compile_options(nets_architecture_freestanding_check PRIVATE -fno-exceptions -fno-rtti)

# ThreadSanitizer (MAIF_TSAN, its own tree in `.ci/setup test`): the trainer's worker pool. The
# determinism case runs two workers through whole epochs, a resume and a second run; the other cases
# add nothing threaded and take minutes under TSan.
if(MAIF_TSAN)
  add_dependencies(maif_tsan_suites nets_trainer_test)
  add_test(NAME nets_trainer_tsan COMMAND nets_trainer_test "--test-case=same seed and thread count*")
  set_tests_properties(nets_trainer_tsan PROPERTIES LABELS tsan ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1")
endif()
