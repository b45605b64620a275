#pragma once
// Replays a golden file (golden_format.hpp) through the C interface and compares every output word
// bit for bit. Streams the file; all memory is the caller's arena (the controller block and, for
// MAIF, three image buffers), so it runs the same on a host and on a microcontroller under QEMU.
#include <cstddef>
#include <cstdarg>
#include <cstdint>
#include <cstdio>

#include "golden_format.hpp"
#include "maif/maif.h"

namespace maif::golden {

struct CheckResult {
  bool ok = false;
  std::uint32_t steps = 0;     // steps compared (all of them when ok)
  float worst = 0.0f;          // with a tolerance: the largest difference / max(1, |recorded|) seen
  char message[256] = {};      // one line: what failed, or a summary when ok
};

// Writes "PATH: " and the printf-formatted rest into r.message (truncated to fit); the float and the
// fixed-point replays share it (inline: the fixed-point replay links without golden_check.cpp).
__attribute__((format(printf, 3, 4))) inline void say(CheckResult& r, const char* path, const char* format, ...) {
  int n = std::snprintf(r.message, sizeof r.message, "%s: ", path);
  if (n < 0 || static_cast<std::size_t>(n) >= sizeof r.message) n = 0;
  va_list args;
  va_start(args, format);
  std::vsnprintf(r.message + n, sizeof r.message - static_cast<std::size_t>(n), format, args);
  va_end(args);
}

// A golden file opened for a check: closed when this goes out of scope (or by close()), so that every
// early return of a checker closes it; truncated() sets the result's message for a file that ends
// before its trailer. The three checkers (golden_check.cpp, golden_fixed_check.cpp,
// golden_maif_fixed_check.cpp) open their files through it.
class GoldenInput {
 public:
  GoldenInput(const char* path, CheckResult& result)
      : path_(path), result_(result), file_(std::fopen(path, "rb")), in_(file_) {
    if (!file_) say(result_, path_, "cannot open the golden file");
  }
  ~GoldenInput() { close(); }
  GoldenInput(const GoldenInput&) = delete;
  GoldenInput& operator=(const GoldenInput&) = delete;

  bool is_open() const { return file_ != nullptr; }
  WordReader& in() { return in_; }
  std::FILE* file() const { return file_; }
  void close() {
    if (file_) std::fclose(file_);
    file_ = nullptr;
  }
  CheckResult truncated() const {
    say(result_, path_, "truncated: the file ends at word %lu (format version %lu)",
        static_cast<unsigned long>(in_.words()), static_cast<unsigned long>(format_version));
    return result_;
  }

 private:
  const char* path_;
  CheckResult& result_;
  std::FILE* file_;
  WordReader in_;
};

// `models`: the MAIF models this binary links (a MAIF file names its model by hash); `arena`: memory
// for the controller and the frames (maif_X_size() + 3 * image_size floats, plus alignment).
// Optional timing of each replayed step (the controller's step call only): now() is any monotonic
// counter (wrapping at 2^32 is fine); up to `capacity` per-step differences land in `durations`.
struct StepTimer {
  std::uint32_t (*now)() = nullptr;
  std::uint32_t* durations = nullptr;
  std::size_t capacity = 0;
  std::size_t count = 0;  // written by check_file
};

// tolerance 0 (the golden check): every output word bit for bit. tolerance > 0 (only for comparing
// another build of the kernel, e.g. the host's -march=native fast path, with the pinned recording):
// each float within tolerance * max(1, |recorded|), the fault bits (MAIF_FAULT_MASK) and
// visual_updated equal; the limit bits are not compared (a limit may act one rounding earlier).
CheckResult check_file(const char* path, const maif_model* const* models, std::size_t model_count, void* arena,
                       std::size_t arena_size, float tolerance = 0.0f, StepTimer* timer = nullptr);

}  // namespace maif::golden
