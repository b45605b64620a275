# cmake -DOBJDUMP=... -DIMAGE=... -P check_pinned_image.cmake
# The golden image replays the pinned arithmetic (-ffp-contract=off: one rounding per product and per
# sum), so no function of ours in it may hold a fused multiply-add (VFMA, VFMS, VFNMA, VFNMS), whichever
# object the linker kept its copy from. Two objects that instantiate the same kernel template emit the
# same weak symbol and the linker keeps one; if one of them was compiled with contraction (the M7 has
# VFMA), the replay can run that copy: an earlier harness did exactly that (README, "Cortex-M7 under
# QEMU"), and the golden check then failed by 2 ULP instead of naming the cause. The C library's own
# functions (newlib's _dtoa_r uses VFMA) are not ours and are not checked.
execute_process(COMMAND ${OBJDUMP} -d --no-show-raw-insn ${IMAGE} OUTPUT_VARIABLE disassembly RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${OBJDUMP} -d ${IMAGE} failed")
endif()
string(REPLACE ";" "," disassembly "${disassembly}")
string(REPLACE "\n" ";" lines "${disassembly}")
set(function "")
set(ours 0)
set(checked 0)
set(fused "")
foreach(line IN LISTS lines)
  if(line MATCHES "^[0-9a-f]+ <([^>]+)>:$")
    set(function "${CMAKE_MATCH_1}")
    # Ours: the kernel's and the models' C++ symbols (namespace maif, mangled "4maif"), the C interface
    # (maif_*), and the golden harness's and tools' functions.
    if(function MATCHES "4maif|^maif_|golden")
      set(ours 1)
      math(EXPR checked "${checked} + 1")
    else()
      set(ours 0)
    endif()
  elseif(ours AND line MATCHES "\tvfn?m[as]\\.f(16|32|64)")
    list(APPEND fused "${function}")
  endif()
endforeach()
if(checked EQUAL 0)
  message(FATAL_ERROR "no function of ours found in ${IMAGE} (the symbol pattern is stale)")
endif()
list(REMOVE_DUPLICATES fused)
if(fused)
  list(JOIN fused "\n  " listed)
  message(FATAL_ERROR "fused multiply-adds in the pinned golden image, in:\n  ${listed}\n"
                      "(an object compiled without -ffp-contract=off instantiates these kernel functions)")
endif()
message("${checked} functions of ours in the golden image, none with a fused multiply-add")
