# Runs a golden image under QEMU (-DMACHINE=mps2-an500 -DCPU=cortex-m7, or mps2-an385 / cortex-m3)
# and passes only when QEMU exits 0 AND the image printed its final line -DPASS (e.g. "m7-golden: ALL
# PASSED") (either alone could hide a failure: a semihosting exit without the extended
# exit code reports 0, and output alone says nothing about a crash after it). A hang is cut at 300 s.
execute_process(
  COMMAND ${QEMU} -M ${MACHINE} -cpu ${CPU} -nographic -monitor none -serial none
          -semihosting-config enable=on,target=native -icount shift=0,align=off,sleep=off -kernel ${IMAGE}
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 300)
message("${out}${err}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "${PASS}")
  message(FATAL_ERROR "${CPU} golden check failed under QEMU (exit ${rc})")
endif()
