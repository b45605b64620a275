# The Cortex-M3 image holds no floating point: no libgcc soft-float helper (__aeabi_f*, __aeabi_d*,
# the int<->float conversions __aeabi_[u]i2f/d and __aeabi_[u]l2f/d, GCC's __*sf*/__*df* names), no
# libm function, and no VFP instruction (a v* mnemonic) anywhere in its code.
#   cmake -DNM=... -DOBJDUMP=... -DIMAGE=image.elf -P check_no_float.cmake
execute_process(COMMAND ${NM} ${IMAGE} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} ${IMAGE} failed")
endif()
string(REGEX MATCHALL "[^\n]+" lines "${symbols}")
set(bad "")
foreach(line IN LISTS lines)
  string(REGEX REPLACE "^.* " "" name "${line}")
  if(name MATCHES "^__aeabi_(f|d|u?i2[fd]$|u?l2[fd]$)" OR name MATCHES "^__[a-z]+[sd]f[0-9]?$"
     OR name MATCHES "^__(add|sub|mul|div|neg|fix|fixuns|float|floatun|extend|trunc|cmp|eq|ne|lt|le|gt|ge|unord)[a-z]*[sdx]f[0-9]"
     OR name MATCHES "^(sqrt|exp|tanh|log|pow|sin|cos|floor|ceil|round|fabs)[fl]?$" OR name MATCHES "^_dtoa")
    list(APPEND bad ${name})
  endif()
endforeach()
list(REMOVE_DUPLICATES bad)
if(bad)
  message(FATAL_ERROR "floating point in ${IMAGE}: ${bad}")
endif()
execute_process(COMMAND ${OBJDUMP} -d ${IMAGE} OUTPUT_VARIABLE code RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${OBJDUMP} -d ${IMAGE} failed")
endif()
string(REGEX MATCH "\t(v[a-z][a-z0-9]*(\\.[a-z0-9]+)*)[\t ][^\n]*" vfp "${code}")
if(vfp)
  message(FATAL_ERROR "a floating-point instruction in ${IMAGE}: ${vfp}")
endif()
message("${IMAGE}: no floating-point helper, libm function or VFP instruction")
