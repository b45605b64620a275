// The host's real-time build of the MAIF kernel (maif_kernel_fast: -O3 -march=native, FMA contraction
// allowed, the decoders' AVX/AVX-512 blocking) against the pinned golden recordings: the same inputs
// give outputs within a stated relative tolerance, and the same fault decisions, on every step.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "golden_check.hpp"
#include "golden_record.hpp"
#include "scratch_dir.hpp"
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

#ifdef MAIF_GOLDEN_HAS_MVAE128
// The explicit z step's stability edge (maif.hpp: z += dt z_rate zdot, one forward Euler step per
// period). The image terms' stiffness grows with k_v z_rate: past the step's stability limit the
// iteration amplifies rounding, which shows as the native fast path (FMA contraction, AVX blocking)
// parting from the pinned build on the same inputs. The joint terms' weight k_q z_rate does not
// matter here (k_q 0.3 and 0.6 at the same k_v z_rate part at the same step). Measured on the shipped
// model (mvae128ps trained on the supersampled camera), 100 steps of the standard trace, this test's
// output: k_v z_rate 0.8 (the default, 1e-4 x 8000) and 1.2 (1.5e-4 x 8000, 3e-4 x 4000, 6e-4 x 2000)
// agree within 5e-6 relative; 1.6 (2e-4 x 8000) parts beyond 1e-4 at step 91, 2.0 (2.5e-4 x 8000,
// 5e-4 x 4000, 1e-3 x 2000) at steps 61, 66 and 17, 3.2 and 4.0 sooner (the model before it, on the
// one-sample camera, held to 2.0). So the image weight that the loop can use is bounded by the step,
// not by k_v alone: a larger k_v needs a proportionally smaller z_rate (a slower joint belief) or an
// implicit step. The stable settings are checked; the unstable ones are printed (whether rounding
// differences exist at all depends on the host's vector unit).
TEST_CASE("the z step's stability edge on the shipped model: k_v z_rate up to 1.2 stays within tolerance") {
  struct Setting { float k_v, z_rate; bool stable; };
  const Setting settings[] = {{1e-4f, 8000.0f, true},    {1.5e-4f, 8000.0f, true},  {3e-4f, 4000.0f, true},
                              {6e-4f, 2000.0f, true},    {2e-4f, 8000.0f, false},   {2.5e-4f, 8000.0f, false},
                              {5e-4f, 4000.0f, false},   {1e-3f, 2000.0f, false},   {4e-4f, 8000.0f, false},
                              {5e-4f, 8000.0f, false}};
  const std::filesystem::path dir = maif::test::scratch_dir("maif_stability_edge");
  std::filesystem::create_directories(dir);
  std::vector<unsigned char> arena(16u << 20);
  for (const Setting& s : settings) {
    maif::golden::RecordOptions o;
    REQUIRE(maif::golden::standard_options("maif_mvae128", o));
    o.model = &maif_model_mvae128;
    maif_maif_params params;
    maif_maif_tuned_params(o.model, &params, 0.001f);
    params.k_v = s.k_v;
    params.z_rate = s.z_rate;
    o.maif_params = &params;
    const std::string path = (dir / "edge.golden").string();
    REQUIRE(maif::golden::record_file(path, o).empty());
    const maif_model* models[] = {&maif_model_mvae128_native};
    const maif::golden::CheckResult r =
        maif::golden::check_file(path.c_str(), models, 1, arena.data(), arena.size(), tolerance);
    std::printf("k_v %g, z_rate %g (k_v z_rate %g): %s\n", double(s.k_v), double(s.z_rate),
                double(s.k_v) * double(s.z_rate), r.message);
    if (s.stable) {
      INFO(r.message);
      CHECK(r.ok);
    }
  }
  std::filesystem::remove_all(dir);
}
#endif
