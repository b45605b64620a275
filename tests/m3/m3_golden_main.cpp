// The Cortex-M3 fixed-point golden check: a core without an FPU (soft-float ABI) replays the Q15.16
// PAIF, BPC and (where the tree generated the quantised fixture) MAIF traces of data/golden through the same kernels and replay the x86-64 build recorded
// them with (golden_fixed.hpp), and every output word must be equal. Runs under
// `qemu-system-arm -M mps2-an385 -cpu cortex-m3 -semihosting -icount shift=0`; files through
// semihosting; all memory static. The image links no floating point at all (tests/m3/check_no_float
// .cmake inspects it), so the output is integer-only: instructions per step as QEMU counts them
// (tests/mps2/systick.hpp), never a pass/fail criterion.
#include <cstdint>
#include <cstdio>

#include "golden_fixed.hpp"
#ifdef MAIF_GOLDEN_HAS_MAIF_Q16
#include "golden_maif_fixed.hpp"
#endif
#include "step_report.hpp"
#include "systick.hpp"

namespace {
std::uint32_t durations[4096];
}  // namespace

int main() {
  maif::mps2::start_systick();
  const std::uint32_t calibration = maif::mps2::calibration_ticks();
  std::printf("m3-golden: controllers (RAM): PAIF-Q16 %u B + state %u B, BPC-Q16 %u B + state %u B\n",
              static_cast<unsigned>(sizeof(maif::golden::FixedPaif)),
              static_cast<unsigned>(sizeof(maif::kernel::PaifState<maif::golden::Q, 7>)),
              static_cast<unsigned>(sizeof(maif::golden::FixedBpc)),
              static_cast<unsigned>(sizeof(maif::kernel::BpcState<maif::golden::Q, 7>)));
  struct File {
    const char* path;
    const char* name;
  };
  const File files[] = {
      {MAIF_GOLDEN_DIR "/paif_q16.golden", "PAIF-Q16"},
      {MAIF_GOLDEN_DIR "/bpc_q16.golden", "BPC-Q16"},
#ifdef MAIF_GOLDEN_HAS_MAIF_Q16
      {MAIF_GOLDEN_DIR "/maif_q16.golden", "MAIF-Q16"},
#endif
  };
  int failed = 0;
  for (const File& file : files) {
    maif::golden::StepTimer timer{maif::mps2::now, durations, sizeof durations / sizeof durations[0], 0};
#ifdef MAIF_GOLDEN_HAS_MAIF_Q16
    const bool maif_q16 =
        maif::golden::peek_controller(file.path) == static_cast<std::uint32_t>(maif::golden::Controller::maif_q16);
    const maif::golden::CheckResult r = maif_q16 ? maif::golden::check_maif_q16_file(file.path, &timer)
                                                 : maif::golden::check_fixed_file(file.path, &timer);
#else
    const maif::golden::CheckResult r = maif::golden::check_fixed_file(file.path, &timer);
#endif
    std::printf("m3-golden: %s %s\n", r.ok ? "pass" : "FAIL", r.message);
    failed += r.ok ? 0 : 1;
    if (r.ok) maif::mps2::report_steps("m3-icount", file.name, durations, timer.count, calibration);
  }
  std::printf("m3-golden: %s (%d of %d files failed)\n", failed ? "FAILED" : "ALL PASSED", failed,
              static_cast<int>(sizeof files / sizeof files[0]));
  return failed ? 1 : 0;
}
