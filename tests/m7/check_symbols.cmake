# The kernel's C interface as the M7 links it may need only memcpy and memset from the C library (and
# its own model's arrays): no heap (malloc, operator new), no libm (tanhf, expf: the golden activations
# are libm-free), no 64-bit division helper (__aeabi_uldivmod), no guard variables of function-local
# statics (__cxa_guard_acquire), no exception or RTTI runtime.
execute_process(COMMAND ${NM} -u ${LIBS} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} failed")
endif()
string(REGEX MATCHALL "U [^\n]+" undefined "${out}")
set(bad "")
foreach(u IN LISTS undefined)
  string(SUBSTRING "${u}" 2 -1 name)
  if(NOT name MATCHES "^(memcpy|memset|_ZN4maif5model.*)$")
    list(APPEND bad ${name})
  endif()
endforeach()
list(REMOVE_DUPLICATES bad)
if(bad)
  message(FATAL_ERROR "the kernel libraries need: ${bad}")
endif()
message("kernel libraries need only memcpy, memset and their model's arrays")

# And no state of their own: no constructor to run at start-up (.init_array), no writable data
# (.data, .bss): the whole controller lives in the caller's block, the model in read-only memory.
execute_process(COMMAND ${OBJDUMP} -h ${LIBS} OUTPUT_VARIABLE sections RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${OBJDUMP} failed")
endif()
if(sections MATCHES "init_array")
  message(FATAL_ERROR "a kernel library has an .init_array (dynamic initialisation)")
endif()
string(REGEX MATCHALL "\\.(data|bss)[^ \n]* +[0-9a-f]+" writable "${sections}")
foreach(w IN LISTS writable)
  if(NOT w MATCHES " 0+$")
    message(FATAL_ERROR "a kernel library has writable data: ${w}")
  endif()
endforeach()
message("kernel libraries have no .init_array and no writable data")
