# doctest suites, one executable per module, run by ctest. Label "sanitize": also run in the ASan+UBSan
# build by `bash .ci/setup test`; label "slow": long closed-loop runs.
add_library(maif_test_support STATIC support/doctest_main.cpp support/allocation_counter.cpp)
target_link_libraries(maif_test_support PUBLIC doctest::doctest PRIVATE maif_warnings)
target_include_directories(maif_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
# In the sanitizer tree the suites' own files and doctest's runner compile at -O0 (the libraries they
# test keep that tree's -O1): clang's -O1 was four fifths of their compile (test_decoder_layers.cpp 33 s
# against 7 s, the runner 12 s against 5), their run is short either way, and unoptimised code keeps
# every load and store for ASan to check.
set(maif_suite_opt "")
if(MAIF_SANITIZE OR MAIF_FUZZ)
  set(maif_suite_opt -O0)
endif()
target_compile_options(maif_test_support PRIVATE ${maif_suite_opt})

# The suites labelled "sanitize", as one build target: the ASan+UBSan tree of `bash .ci/setup test`
# builds only these instead of everything (the generated model headers make a full build slow).
add_custom_target(maif_sanitize_suites)
add_custom_target(maif_tsan_suites)  # what the ThreadSanitizer tree builds (MAIF_TSAN, label tsan)

include(doctest)  # doctest_discover_tests (Debian's doctest-dev)

# maif_add_doctest(NAME name SOURCES ... LIBS ... LABELS ... [PER_CASE])
# FILE_BY_FILE: no unity batch (MAIF_UNITY_BUILD), for suites whose files each instantiate the kernel on
# whole models: one batch would gain no parse and serialise a kernel header's rebuild (60 s bound).
# PER_CASE: one ctest test per doctest test case (listed from the built executable), so that a suite
# of long closed-loop runs spreads over the cores under `ctest -j` instead of running as one process.
# Its test-case names must not contain ';' (a CMake list separator).
function(maif_add_doctest)
  cmake_parse_arguments(T "PER_CASE;FILE_BY_FILE" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  if(NOT T_FILE_BY_FILE)
    maif_unity_build(${T_NAME} 8)  # a suite's files share doctest, Eigen and the kernel's headers
  endif()
  target_link_libraries(${T_NAME} PRIVATE maif_warnings maif_test_support ${T_LIBS})
  target_compile_options(${T_NAME} PRIVATE ${maif_suite_opt})  # -O0 in the sanitizer tree (above)
  target_compile_definitions(${T_NAME} PRIVATE MAIF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             MAIF_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(T_PER_CASE)
    set(labels ${T_LABELS})
    if(NOT labels)
      set(labels none)
    endif()
    doctest_discover_tests(${T_NAME} TEST_PREFIX "${T_NAME}: " PROPERTIES LABELS "${labels}")
  else()
    add_test(NAME ${T_NAME} COMMAND ${T_NAME})
    if(T_LABELS)
      set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
    endif()
  endif()
  if("sanitize" IN_LIST T_LABELS)
    add_dependencies(maif_sanitize_suites ${T_NAME})
  endif()
endfunction()

add_subdirectory(plant)
add_subdirectory(app)
add_subdirectory(camera)
add_subdirectory(kernel)
if(MAIF_BUILD_NETS)
  add_subdirectory(nets)
  add_subdirectory(maif)
  add_subdirectory(fuzz)
  add_subdirectory(c_abi)
  add_subdirectory(golden)
endif()

# The installed package from an outside project (tests/consumer): cmake --install of this build,
# then find_package(maif) + maif_generate_model() + maif_add_c_model() against the install tree.
if(MAIF_BUILD_NETS)
  add_test(NAME consumer_package
    COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DWEIGHTS=${MAIF_DATA_DIR}/golden/fixture32.safetensors
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
endif()
