#pragma once
// What every benchmark here shares: the distribution of per-iteration timings (p50/p99/p99.9/max by
// nearest rank, and the mean; never one mean alone), pinning the process to one CPU, and writing the
// JSON result.
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "maif/atomic_file.hpp"

namespace maif::bench {

struct LatencyStats {
  std::size_t count = 0;
  double p50 = 0, p99 = 0, p999 = 0, max = 0, mean = 0;  // same unit as the samples

  // Nearest rank: the smallest sample with at least p of the samples at or below it.
  static double nearest_rank(const std::vector<double>& sorted, double p) {
    const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
    return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
  }

  static LatencyStats of(std::vector<double> samples) {
    LatencyStats s;
    if (samples.empty()) return s;
    std::sort(samples.begin(), samples.end());
    s.count = samples.size();
    s.p50 = nearest_rank(samples, 0.5);
    s.p99 = nearest_rank(samples, 0.99);
    s.p999 = nearest_rank(samples, 0.999);
    s.max = samples.back();
    double sum = 0;
    for (double v : samples) sum += v;
    s.mean = sum / static_cast<double>(samples.size());
    return s;
  }

  nlohmann::ordered_json to_json() const {
    return {{"count", count}, {"p50", p50}, {"p99", p99}, {"p99_9", p999}, {"max", max}, {"mean", mean}};
  }
};

// --cpu convention of the benchmarks: -2 = the CPU we start on, -1 = do not pin. Updates `cpu` to the
// CPU actually used; prints a one-line error and returns false if pinning fails.
inline bool pin_to_cpu(int& cpu, const char* program) {
  if (cpu == -2) cpu = sched_getcpu();
  if (cpu < 0) return true;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof(set), &set) != 0) {
    std::fprintf(stderr, "%s: cannot pin to CPU %d\n", program, cpu);
    return false;
  }
  return true;
}

// Writes `json` (indented, newline-terminated) to `path`; prints a one-line error and returns false
// if the file cannot be opened or written. Works for nlohmann::json and nlohmann::ordered_json.
template <class Json>
bool write_json(const std::string& path, const Json& json, const char* program) {
  try {
    maif::write_file_atomically(path, json.dump(2) + "\n");
  } catch (const maif::FileWriteError& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return false;
  }
  return true;
}

}  // namespace maif::bench
