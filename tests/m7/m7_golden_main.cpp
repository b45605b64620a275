// The Cortex-M7 golden check: replays data/golden's PAIF, BPC and fixture32 MAIF traces through the C
// interface built for the M7 (arm-none-eabi, fpv5-d16, hard float) and requires every output bit to
// equal the x86-64 recording. Runs under `qemu-system-arm -M mps2-an500 -semihosting`; the files are
// read from the host through semihosting. All memory is static (no heap use by the kernel).
#include <cstdio>

#include "golden_check.hpp"
#include "maif/model/fixture32.h"

namespace {
alignas(16) unsigned char arena[1u << 20];
}

int main() {
  const maif_model* models[] = {&maif_model_fixture32};
  const char* files[] = {MAIF_GOLDEN_DIR "/paif.golden", MAIF_GOLDEN_DIR "/bpc.golden",
                         MAIF_GOLDEN_DIR "/maif_fixture32.golden"};
  int failed = 0;
  for (const char* file : files) {
    const maif::golden::CheckResult r = maif::golden::check_file(file, models, 1, arena, sizeof arena);
    std::printf("m7-golden: %s %s\n", r.ok ? "pass" : "FAIL", r.message);
    failed += r.ok ? 0 : 1;
  }
  std::printf("m7-golden: %s (%d of %d files failed)\n", failed ? "FAILED" : "ALL PASSED", failed,
              static_cast<int>(sizeof files / sizeof files[0]));
  return failed ? 1 : 0;
}
