#pragma once
// The instruction counter of the golden images under QEMU: SysTick counts the CPU clock, and under
// -icount shift=0 QEMU's virtual clock advances one nanosecond per instruction, so ticks are
// proportional to instructions; calibration_ticks() times a loop of known length to give the ratio.
// A measurement of QEMU's instruction count, not of a real core's cycles, and never a pass/fail
// criterion. Integer only (the Cortex-M3 image links no floating point).
#include <cstdint>

namespace maif::mps2 {

inline volatile std::uint32_t& syst_csr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
inline volatile std::uint32_t& syst_rvr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u);
inline volatile std::uint32_t& syst_cvr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u);
inline std::uint32_t last_value = 0xFFFFFFu, ticks = 0;

inline void start_systick() {
  syst_rvr = 0xFFFFFFu;
  syst_cvr = 0;
  syst_csr = 5u;  // enable, processor clock, no interrupt
}

// SysTick counts down from 0xFFFFFF; this extends it to a 32-bit up-counter (called at least once per
// 2^24 ticks, which every step and every file read is well within).
inline std::uint32_t now() {
  const std::uint32_t v = syst_cvr & 0xFFFFFFu;
  ticks += (last_value - v) & 0xFFFFFFu;
  last_value = v;
  return ticks;
}

inline constexpr std::uint32_t calibration_instructions = 2000000;

// Ticks for calibration_instructions instructions: a loop of 2 instructions per iteration (subs, bne).
inline std::uint32_t calibration_ticks() {
  const std::uint32_t t0 = now();
  std::uint32_t n = calibration_instructions / 2;
  __asm volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
  return now() - t0;
}

}  // namespace maif::mps2
