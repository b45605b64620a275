# An outside project that uses an installed maif (tests/CMakeLists.txt: consumer_package runs it):
# find_package(maif), a model generated from a weights file with maif_generate_model(), its C
# interface with maif_add_c_model(), a C99 program over maif.h and a C++ program over the kernel.
cmake_minimum_required(VERSION 3.25)
project(maif_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(maif 0.1 REQUIRED)
if(NOT MAIF_CONSUMER_WEIGHTS)
  message(FATAL_ERROR "set MAIF_CONSUMER_WEIGHTS to a .safetensors model file")
endif()
maif_generate_model(TARGET consumer_model NAME consumer_fixture WEIGHTS ${MAIF_CONSUMER_WEIGHTS})
maif_add_c_model(TARGET consumer_model_c MODEL consumer_model NAME consumer_fixture)

add_executable(consumer_c consumer.c)
set_target_properties(consumer_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(consumer_c PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(consumer_c PRIVATE consumer_model_c maif::c)

add_executable(consumer_cpp consumer.cpp)
target_compile_options(consumer_cpp PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(consumer_cpp PRIVATE consumer_model maif::kernel)
