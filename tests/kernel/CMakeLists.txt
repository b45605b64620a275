# tests of the kernel module

# The kernels instantiated in a translation unit built without exceptions and RTTI, as a
# microcontroller build would; the test binary links it and compares with its own build.
add_library(maif_kernel_no_exceptions STATIC no_exceptions_instantiation.cpp)
target_compile_options(maif_kernel_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(maif_kernel_no_exceptions PUBLIC maif_kernel PRIVATE maif_warnings)

maif_add_doctest(NAME kernel_tests
  SOURCES test_paif.cpp test_bpc.cpp test_torque_safety.cpp test_closed_loop.cpp test_no_exceptions_build.cpp
          test_custom_scalar.cpp
  LIBS maif_kernel maif_kernel_no_exceptions
  LABELS sanitize)
