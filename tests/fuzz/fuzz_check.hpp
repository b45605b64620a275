#pragma once
// What a fuzz target asserts beyond "no crash, no sanitizer report": an input the reader accepts must
// give a value that obeys the format's promises. A broken promise aborts with a message, which
// libFuzzer reports as a crash and saves as a reproducer.
#include <cstdio>
#include <cstdlib>

#define FUZZ_REQUIRE(condition)                                                           \
  do {                                                                                    \
    if (!(condition)) {                                                                   \
      std::fprintf(stderr, "fuzz check failed: %s (%s:%d)\n", #condition, __FILE__, __LINE__); \
      std::abort();                                                                       \
    }                                                                                     \
  } while (0)
