// The Cortex-M3 fixed-point MAIF image: Maif<Q15_16, fixture32_q16> (int16 decoders, Q-format law)
// runs the shared integer-only run of maif_q16_run.hpp on a core without an FPU and must print the
// hash the x86-64 build recorded (bit for bit the same outputs), once with the visual term unsliced and
// once time-sliced over 10 periods (its own recorded hash). The image links no floating point
// (check_no_float.cmake inspects it). Instructions per step as QEMU counts them are reported, never
// a pass/fail criterion. All memory static.
#include <cstdint>
#include <cstdio>

#include "maif_q16_run.hpp"
#include "systick.hpp"

namespace {
maif::m3::MaifQ16Run run;
std::uint32_t worst_ticks = 0, total_ticks = 0, started = 0;

// The run of maif_q16_run.hpp with Slices visual slices and a frame every Period steps, `steps` long:
// the instructions per step, and its hash.
template <int Slices, int Period = 10>
std::uint64_t measured_run(const char* name, int steps, std::uint32_t calibration) {
  worst_ticks = total_ticks = 0;
  const std::uint64_t h = maif::m3::run_maif_q16<Slices, Period>(
      run, [] { started = maif::mps2::now(); },
      [] {
        const std::uint32_t t = maif::mps2::now() - started;
        worst_ticks = t > worst_ticks ? t : worst_ticks;
        total_ticks += t;
      },
      steps);
  if (calibration != 0) {
    auto instructions = [&](std::uint64_t t) {
      return static_cast<unsigned long>(t * maif::mps2::calibration_instructions / calibration);
    };
    std::printf("m3-icount: %s fixture32 %d steps: instructions per step worst %lu mean %lu\n", name, steps,
                instructions(worst_ticks), instructions(total_ticks / static_cast<std::uint32_t>(steps)));
  }
  return h;
}

template <int Slices>
bool check_run(const char* name, std::uint64_t expected, std::uint32_t calibration) {
  const std::uint64_t h = measured_run<Slices>(name, maif::m3::kMaifQ16Steps, calibration);
  const bool ok = h == expected;
  std::printf("m3-maif: %s hash %08lx%08lx %s (RAM: state %u B, workspace %u B)\n", name, static_cast<unsigned long>(h >> 32),
              static_cast<unsigned long>(h & 0xffffffffu), ok ? "matches" : "DIFFERS",
              static_cast<unsigned>(sizeof run.state), static_cast<unsigned>(sizeof run.ws));
  return ok;
}
}  // namespace

int main() {
  maif::mps2::start_systick();
  const std::uint32_t calibration = maif::mps2::calibration_ticks();
  // The visual term every 10th step, unsliced (the whole frame's work in one period), then sliced over
  // the 10 periods (a tenth of it per period).
  bool ok = check_run<1>("MAIF-Q16", maif::m3::kMaifQ16Hash, calibration);
  ok = check_run<maif::m3::kMaifQ16Slices>("MAIF-Q16 sliced 10", maif::m3::kMaifQ16SlicedHash, calibration) && ok;
  // A 10 Hz camera at 1 kHz (a frame every 100 periods), unsliced and sliced over 50 and 100 periods: the
  // instructions per control period only (three frames each).
  measured_run<1, 100>("MAIF-Q16 period 100 unsliced", 300, calibration);
  measured_run<50, 100>("MAIF-Q16 period 100 sliced 50", 300, calibration);
  measured_run<100, 100>("MAIF-Q16 period 100 sliced 100", 300, calibration);
  std::printf("m3-maif: %s\n", ok ? "ALL PASSED" : "FAILED");
  return ok ? 0 : 1;
}
