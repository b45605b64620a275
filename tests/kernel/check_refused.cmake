# Compiles SOURCE with FLAG and requires the kernel's #error: a failed compile whose diagnostics
# name the NaN/Inf safety checks. Also compiles it without FLAG, which must succeed (so that the
# refusal is the flag's doing).
separate_arguments(flag_list UNIX_COMMAND "${FLAG}")
set(common -std=c++20 -fsyntax-only -I${INCLUDE} ${SOURCE})
execute_process(COMMAND ${COMPILER} ${common} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the control compile without ${FLAG} failed:\n${err}")
endif()
execute_process(COMMAND ${COMPILER} ${common} ${flag_list} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "removes the NaN/Inf safety checks")
  message(FATAL_ERROR "the kernel compiled with ${FLAG} (exit ${rc}):\n${err}")
endif()
message("refused with ${FLAG}, as it must be")
