# Runs PROGRAM with ARGS and requires exit status 1 with exactly one line on stderr containing WANT
# (a crash or a usage error is not a refusal).
separate_arguments(arg_list UNIX_COMMAND "${ARGS}")
execute_process(COMMAND ${PROGRAM} ${arg_list} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines lines)
if(NOT rc EQUAL 1 OR NOT lines EQUAL 1 OR NOT err MATCHES "${WANT}")
  message(FATAL_ERROR "expected exit 1 and one line with '${WANT}', got exit ${rc} and:\n${err}")
endif()
message("refused: ${err}")
