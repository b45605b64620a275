// Replays fixed-point golden files (golden_fixed.hpp) with the replay and the kernels compiled by
// this target's flags (tests/golden/CMakeLists.txt builds it at -O3 -march=native): integer
// arithmetic must give the recorded bits whatever the optimisation and instruction set (for the MAIF-Q16
// trace: the integer decoders' AVX-512 fast path here, the generic loops elsewhere).
#include <cstdio>

#include "golden_fixed.hpp"
#include "golden_maif_fixed.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE...\n", argv[0]);
    return 2;
  }
  int failed = 0;
  for (int i = 1; i < argc; ++i) {
    using maif::golden::Controller;
    const bool maif_q16 = maif::golden::peek_controller(argv[i]) == static_cast<std::uint32_t>(Controller::maif_q16);
    const maif::golden::CheckResult r =
        maif_q16 ? maif::golden::check_maif_q16_file(argv[i]) : maif::golden::check_fixed_file(argv[i]);
    std::fprintf(r.ok ? stdout : stderr, "%s %s\n", r.ok ? "pass" : "FAIL", r.message);
    failed += r.ok ? 0 : 1;
  }
  return failed ? 1 : 0;
}
