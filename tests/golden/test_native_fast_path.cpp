// The host's real-time build of the MAIF kernel (maif_kernel_fast: -O3 -march=native, FMA contraction
// allowed, the decoders' AVX/AVX-512 blocking) against the pinned golden recordings: the same inputs
// give outputs within a stated relative tolerance, and the same fault decisions, on every step.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "golden_check.hpp"
#include "maif/model/fixture32.h"
#ifdef MAIF_GOLDEN_HAS_MVAE128
#include "maif/model/mvae128.h"
#endif

extern "C" const maif_model maif_model_fixture32_native;
#ifdef MAIF_GOLDEN_HAS_MVAE128
extern "C" const maif_model maif_model_mvae128_native;
#endif

namespace {
// The stated tolerance: |native - golden| <= 1e-4 * max(1, |golden|) for every float output.
constexpr float tolerance = 1e-4f;

// Replays `file` with the native build (within the tolerance) and with the pinned one (bit for bit),
// both linked into this one binary: the second check also guards against the two builds' kernel
// instantiations being merged by the linker (maif_c_model.cpp gives the pinned ones internal linkage).
void check_native(const char* file, const maif_model* native, const maif_model* pinned) {
  std::vector<unsigned char> arena(16u << 20);
  const std::string path = std::string(MAIF_SOURCE_DIR) + "/data/golden/" + file;
  for (int build = 0; build < 2; ++build) {
    const maif_model* models[] = {build == 0 ? native : pinned};
    const maif::golden::CheckResult r = maif::golden::check_file(path.c_str(), models, 1, arena.data(),
                                                                 arena.size(), build == 0 ? tolerance : 0.0f);
    std::printf("%s: %s\n", build == 0 ? "native fast path" : "pinned golden build", r.message);
    INFO(r.message);
    CHECK(r.ok);
  }
}
}  // namespace

TEST_CASE("the -march=native fast path agrees with the pinned golden trace (fixture32)") {
  check_native("maif_fixture32.golden", &maif_model_fixture32_native, &maif_model_fixture32);
}

#ifdef MAIF_GOLDEN_HAS_MVAE128
TEST_CASE("the -march=native fast path agrees with the pinned golden trace (shipped mvae128)") {
  check_native("maif_mvae128.golden", &maif_model_mvae128_native, &maif_model_mvae128);
}
#endif
