// The Cortex-M3 fixed-point MAIF image: Maif<Q15_16, fixture32_q16> (int16 decoders, Q-format law)
// runs the shared integer-only run of maif_q16_run.hpp on a core without an FPU and must print the
// hash the x86-64 build recorded (bit for bit the same outputs). The image links no floating point
// (check_no_float.cmake inspects it). Instructions per step as QEMU counts them are reported, never
// a pass/fail criterion. All memory static.
#include <cstdint>
#include <cstdio>

#include "maif_q16_run.hpp"
#include "systick.hpp"

namespace {
maif::m3::MaifQ16Run run;
std::uint32_t worst_ticks = 0, total_ticks = 0, started = 0;
}  // namespace

int main() {
  maif::mps2::start_systick();
  const std::uint32_t calibration = maif::mps2::calibration_ticks();
  const std::uint64_t h = maif::m3::run_maif_q16(
      run, [] { started = maif::mps2::now(); },
      [] {
        const std::uint32_t t = maif::mps2::now() - started;
        worst_ticks = t > worst_ticks ? t : worst_ticks;
        total_ticks += t;
      });
  const bool ok = h == maif::m3::kMaifQ16Hash;
  if (calibration != 0) {
    auto instructions = [&](std::uint64_t t) {
      return static_cast<unsigned long>(t * maif::mps2::calibration_instructions / calibration);
    };
    std::printf("m3-icount: MAIF-Q16 fixture32 %d steps: instructions per step worst %lu mean %lu\n",
                maif::m3::kMaifQ16Steps, instructions(worst_ticks), instructions(total_ticks / maif::m3::kMaifQ16Steps));
  }
  std::printf("m3-maif: hash %08lx%08lx %s (RAM: state %u B, workspace %u B)\n", static_cast<unsigned long>(h >> 32),
              static_cast<unsigned long>(h & 0xffffffffu), ok ? "matches" : "DIFFERS",
              static_cast<unsigned>(sizeof run.state), static_cast<unsigned>(sizeof run.ws));
  std::printf("m3-maif: %s\n", ok ? "ALL PASSED" : "FAILED");
  return ok ? 0 : 1;
}
