#pragma once
// One line of per-step instruction counts for the QEMU images (Cortex-M3 and M7): worst, p99 (nearest
// rank) and mean over a run's SysTick durations, converted to instructions with the calibration of
// systick.hpp. Integer arithmetic only (the Cortex-M3 image links no floating point), no library call
// but printf; sorts `durations` in place.
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "systick.hpp"

namespace maif::mps2 {

inline void report_steps(const char* tag, const char* name, std::uint32_t* durations, std::size_t count,
                         std::uint32_t calibration_ticks) {
  if (count == 0 || calibration_ticks == 0) return;
  for (std::size_t i = 1; i < count; ++i) {  // insertion sort: a few thousand values
    const std::uint32_t v = durations[i];
    std::size_t j = i;
    for (; j > 0 && durations[j - 1] > v; --j) durations[j] = durations[j - 1];
    durations[j] = v;
  }
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < count; ++i) sum += durations[i];
  auto instructions = [&](std::uint64_t t) {
    return static_cast<unsigned long>(t * calibration_instructions / calibration_ticks);
  };
  const std::size_t p99 = (count * 99 + 99) / 100 - 1;
  std::printf("%s: %-16s %5u steps: instructions per step worst %8lu  p99 %8lu  mean %8lu\n", tag, name,
              static_cast<unsigned>(count), instructions(durations[count - 1]), instructions(durations[p99]),
              instructions(sum / count));
}

}  // namespace maif::mps2
