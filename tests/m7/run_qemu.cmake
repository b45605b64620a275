# Runs the M7 golden image under QEMU and passes only when QEMU exits 0 AND the image printed its
# final "ALL PASSED" line (either alone could hide a failure: a semihosting exit without the extended
# exit code reports 0, and output alone says nothing about a crash after it). A hang is cut at 300 s.
execute_process(
  COMMAND ${QEMU} -M mps2-an500 -cpu cortex-m7 -nographic -monitor none -serial none
          -semihosting-config enable=on,target=native -icount shift=0,align=off,sleep=off -kernel ${IMAGE}
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 300)
message("${out}${err}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "m7-golden: ALL PASSED")
  message(FATAL_ERROR "M7 golden check failed under QEMU (exit ${rc})")
endif()
