# cmake -DNM=... -DOBJDUMP=... "-DPINNED=a.a;b.a" "-DOTHERS=c.a;d.o" -P check_shared_weak.cmake
# One executable links the pinned C interface of a model (maif_c_<model>: no -march, no contraction, the
# golden traces' arithmetic) beside objects built with the real-time flags (-O3 -march=native, FMA). Where
# both instantiate the same kernel template they emit the same weak symbol, and the linker keeps one
# copy for both callers: the pinned replay could then run the native code, or the native path the pinned
# code, and a test comparing the two would compare one with itself. This check lists the weak functions
# the pinned libraries share with the others and fails if any of them was compiled to different code,
# except those named in ALLOWED (functions whose results do not depend on the code: no floating-point
# arithmetic). The Cortex-M7 image has its own check (tests/m7/check_pinned_image.cmake).
cmake_minimum_required(VERSION 3.25)
set(allowed
  # Set and apply the ReLU bit masks (decoder.hpp): a copy or a zero per value, no rounding anywhere.
  _ZN4maif6kernel14decoder_detail15store_relu_bitsIfEEvPKT_mPj
  _ZN4maif6kernel14decoder_detail15apply_relu_bitsIfEEvPKjmPT_)

function(tool_output out)  # tool_output(out COMMAND...): COMMAND's standard output; stops if it fails
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN} failed")
  endif()
  set(${out} "${listing}" PARENT_SCOPE)
endfunction()

function(weak_functions out)  # weak_functions(out FILE...): the weak function symbols FILE... define
  set(names "")
  foreach(file IN LISTS ARGN)
    tool_output(listing ${NM} --defined-only ${file})
    string(REGEX MATCHALL "[0-9a-f]+ W [^\n]+" lines "${listing}")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[0-9a-f]+ W " "" name "${line}")
      list(APPEND names "${name}")
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES names)
  set(${out} "${names}" PARENT_SCOPE)
endfunction()

function(code_of out symbol)  # code_of(out SYMBOL FILE...): SYMBOL's instructions, addresses dropped
  set(code "")
  foreach(file IN LISTS ARGN)
    tool_output(listing ${OBJDUMP} -d --no-show-raw-insn --disassemble=${symbol} ${file})
    string(REGEX MATCHALL "\n *[0-9a-f]+:\t[^\n]+" lines "${listing}")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^\n *[0-9a-f]+:\t" "" instruction "${line}")
      string(APPEND code "${instruction}\n")
    endforeach()
    if(code)
      break()  # the first file that defines it: every copy in one file group is one build's
    endif()
  endforeach()
  set(${out} "${code}" PARENT_SCOPE)
endfunction()

weak_functions(pinned_names ${PINNED})
weak_functions(other_names ${OTHERS})
if(NOT pinned_names)
  message(FATAL_ERROR "no weak functions in ${PINNED} (a stale path or pattern)")
endif()
set(both "")
foreach(name IN LISTS pinned_names)
  if(name IN_LIST other_names)
    list(APPEND both "${name}")
  endif()
endforeach()
set(differing "")
foreach(name IN LISTS both)
  code_of(pinned_code ${name} ${PINNED})
  code_of(other_code ${name} ${OTHERS})
  if(NOT pinned_code STREQUAL other_code AND NOT name IN_LIST allowed)
    list(APPEND differing "${name}")
  endif()
endforeach()
list(LENGTH both shared_count)
if(differing)
  list(JOIN differing "\n  " listed)
  message(FATAL_ERROR "weak functions compiled differently in the pinned and the real-time objects of one "
                      "executable (the linker keeps one copy for both):\n  ${listed}")
endif()
message("${shared_count} weak functions shared by the pinned and the real-time objects, none that computes differently")
