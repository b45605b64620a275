# The C interface (kernel/include/maif/maif.h): its contract in C++ (test_c_abi.cpp) and a C99 program
# that closes the loop around the simulated Panda through it (closed_loop_example.c, plant_c.h).
# fixture32p_random: a precision-fusion model through the C interface (maif_maif_reset_with_noise).
maif_add_c_model(TARGET maif_c_fixture32p_random MODEL maif_model_fixture32p_random NAME fixture32p_random)
maif_add_doctest(NAME c_abi_tests SOURCES test_c_abi.cpp
  LIBS maif_c maif_c_fixture32 maif_c_fixture32p_random maif_model_fixture32p_random maif_kernel
  LABELS sanitize)
target_include_directories(c_abi_tests PRIVATE ${PROJECT_SOURCE_DIR}/kernel/c_abi)  # c_abi_common.hpp

add_library(maif_test_plant_c STATIC plant_c.cpp)
target_include_directories(maif_test_plant_c PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(maif_test_plant_c PRIVATE maif_plant maif_warnings)

add_executable(c_closed_loop closed_loop_example.c)
set_target_properties(c_closed_loop PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF LINKER_LANGUAGE CXX)
target_compile_options(c_closed_loop PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(c_closed_loop PRIVATE maif_c maif_test_plant_c m)
if(TARGET maif_c_mvae128)
  target_link_libraries(c_closed_loop PRIVATE maif_c_mvae128)
  target_compile_definitions(c_closed_loop PRIVATE MAIF_EXAMPLE_HAS_MVAE128)
endif()
add_test(NAME c_closed_loop_paif COMMAND c_closed_loop paif 6)
add_test(NAME c_closed_loop_bpc COMMAND c_closed_loop bpc 6)
if(TARGET maif_c_mvae128)
  add_test(NAME c_closed_loop_maif COMMAND c_closed_loop maif 6)
  set_tests_properties(c_closed_loop_maif PROPERTIES LABELS slow)
endif()
