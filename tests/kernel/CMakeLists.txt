# tests of the kernel module

# The kernels instantiated in a translation unit built without exceptions and RTTI, as a
# microcontroller build would; the test binary links it and compares with its own build.
add_library(maif_kernel_no_exceptions STATIC no_exceptions_instantiation.cpp)
target_compile_options(maif_kernel_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(maif_kernel_no_exceptions PUBLIC maif_kernel PRIVATE maif_warnings)

maif_add_doctest(NAME kernel_tests
  SOURCES test_paif.cpp test_bpc.cpp test_torque_safety.cpp test_closed_loop.cpp test_no_exceptions_build.cpp
          test_custom_scalar.cpp test_fixed_point.cpp test_fixed_controllers.cpp
  LIBS maif_kernel maif_kernel_no_exceptions
  LABELS sanitize)
target_include_directories(kernel_tests PRIVATE ${PROJECT_SOURCE_DIR}/kernel/golden)  # splitmix64.hpp

# Freestanding: the kernel headers include no strings, streams, locales or <iterator> (a compile-time
# check, built as part of the test tree), and the kernel refuses -ffast-math / -ffinite-math-only.
if(TARGET maif_model_fixture32)
  add_library(maif_kernel_freestanding_headers OBJECT freestanding_headers.cpp guard_names_are_real.cpp)
  target_link_libraries(maif_kernel_freestanding_headers PRIVATE maif_kernel maif_model_fixture32 maif_warnings)
  target_link_libraries(kernel_tests PRIVATE maif_kernel_freestanding_headers)
endif()
foreach(flag -ffast-math -ffinite-math-only)
  add_test(NAME kernel_refuses${flag}
    COMMAND ${CMAKE_COMMAND} -DCOMPILER=${CMAKE_CXX_COMPILER} -DFLAG=${flag}
            -DINCLUDE=${PROJECT_SOURCE_DIR}/kernel/include -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/unsafe_float_flags.cpp
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_refused.cmake)
endforeach()
