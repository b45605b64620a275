# ctest consumer_package: installs this build (cmake --install) into a scratch prefix, then
# configures, builds and runs tests/consumer against the install tree only. With TOOLCHAIN (the
# Cortex-M7 build's m7_consumer_package) the consumer is cross-built with it and the host's
# maif-codegen (CODEGEN), and not run.
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/install RESULT_VARIABLE rc
                OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed")
endif()
set(cross "")
if(TOOLCHAIN)
  set(cross -DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN} -DMAIF_CODEGEN_EXECUTABLE=${CODEGEN}
            -DCMAKE_FIND_ROOT_PATH=${WORK}/install -DCMAKE_EXE_LINKER_FLAGS=--specs=rdimon.specs)
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE} -B ${WORK}/build -DCMAKE_BUILD_TYPE=Release
                        -DCMAKE_PREFIX_PATH=${WORK}/install -DMAIF_CONSUMER_WEIGHTS=${WEIGHTS} ${cross}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed:\n${out}\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/build -j 2 RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed:\n${out}\n${err}")
endif()
if(TOOLCHAIN)
  message("cross-built consumer_c and consumer_cpp against the installed package")
  return()
endif()
foreach(program consumer_c consumer_cpp)
  execute_process(COMMAND ${WORK}/build/${program} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${program} failed (exit ${rc})")
  endif()
endforeach()
