// MAIF's time-sliced visual pathway (maif.hpp "Time-sliced visual pathway", sliced_decoder.hpp) on the
// fixture32 model: the image dz that a sequence of S slices applies equals the unsliced visual step's
// dz at the snapshot z (bit for bit on the reference path, to rounding on the fast path), it enters z
// once, on the S-th step, with the unsliced scaling; each step's share of the work is bounded and the
// shares add up to the whole; no allocation; bad parameters and bad images are refused.
// Built with -ffp-contract=off (tests/maif/CMakeLists.txt), so that the bit-for-bit comparisons do not
// depend on how the compiler fuses the two loop nests' products.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <random>

#include "maif/kernel/maif.hpp"
#include "maif/kernel/maif_fixed.hpp"
#include "maif/model/fixture32.hpp"
#include "maif/model/fixture32_q16.hpp"
#include "allocation_counter.hpp"

namespace {

using namespace maif::kernel;
using Model = maif::model::fixture32;
constexpr std::size_t kLatent = Model::latent_size, kPixels = Model::image_size;

std::array<float, kLatent> seeded_latent(std::uint64_t seed, double offset) {
  std::mt19937_64 rng(seed);
  std::array<float, kLatent> z{};
  for (auto& v : z) v = static_cast<float>(offset + 0.5 * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0));
  return z;
}

MaifParameters<float, Model> parameters(int period, int slices) {
  MaifParameters<float, Model> p = tuned_parameters<float, Model>(MaifTuning<float>{}, 0.001f);
  p.k_v = 1e-3f;  // the fixture's random decoders: an image term that moves z visibly
  p.visual_period = period;
  p.visual_slices = slices;
  return p;
}

// A controller started at g_q(z0), a sensed image g_v(z_seen) and a goal image g_v(z_goal).
template <DecoderPath Path>
struct Rig {
  using K = Maif<float, Model, Path>;
  K maif;
  typename K::State state{};
  typename K::Workspace ws{};
  std::array<float, kPixels> image{}, goal_image{};
  JointSensors<float, 7> sensors{};
  MaifGoal<float, 7> goal{};

  explicit Rig(const MaifParameters<float, Model>& p) : maif(p, panda_joint_limits<float>()) {
    const auto z0 = seeded_latent(11, 0.2), z_seen = seeded_latent(12, 0.3), z_goal = seeded_latent(13, 0.25);
    DecoderWorkspace<float, Model::visual_decoder> v;
    decoder_forward<DecoderPath::reference>(z_seen.data(), v);
    std::copy(v.output(), v.output() + kPixels, image.begin());
    decoder_forward<DecoderPath::reference>(z_goal.data(), v);
    std::copy(v.output(), v.output() + kPixels, goal_image.begin());
    state.z = z_goal;
    goal.q = maif.decode_joints(state, ws);
    goal.image = goal_image.data();
    state.z = z0;
    sensors.q = maif.decode_joints(state, ws);
    REQUIRE_FALSE(maif.reset(state, z0.data(), sensors).fault());
    REQUIRE_FALSE(maif.warm_up(state, ws, sensors, image.data(), 5).fault());
  }
  typename K::Output step() { return maif.step(state, ws, sensors, image.data(), goal); }
};

float max_abs(const std::array<float, kLatent>& a) {
  float m = 0;
  for (float v : a) m = std::max(m, std::fabs(v));
  return m;
}

// The sliced sequence against an unsliced twin started from the same state (the snapshot).
template <DecoderPath Path>
void check_sliced_against_unsliced(int slices, float relative_tolerance) {
  CAPTURE(slices);
  const int period = std::max(slices, 10);
  auto sliced = std::make_unique<Rig<Path>>(parameters(period, slices));
  auto twin = std::make_unique<Rig<Path>>(parameters(period, 1));
  REQUIRE(sliced->state.visual_phase == 0);
  twin->state = sliced->state;  // the snapshot moment: the twin runs the whole visual step now
  const auto twin_out = twin->step();
  REQUIRE(twin_out.visual_updated);
  const std::array<float, kLatent> dz_unsliced = twin->ws.dz_visual;
  REQUIRE(max_abs(dz_unsliced) > 0.0f);

  const float z_step = sliced->maif.parameters().dt * sliced->maif.parameters().z_rate;
  int updates = 0;
  for (int k = 0; k < period; ++k) {
    CAPTURE(k);
    const auto z_before = sliced->state.z;
    const auto out = sliced->step();
    REQUIRE_FALSE(out.status.fault());
    CHECK(out.visual_updated == (k == slices - 1));
    updates += out.visual_updated ? 1 : 0;
    // Every step: z moves by the joint pathway of this step, plus the image dz on the S-th step only.
    for (std::size_t i = 0; i < kLatent; ++i) {
      const float zdot = sliced->ws.dz_proprio[i] + (out.visual_updated ? sliced->ws.dz_visual[i] : 0.0f);
      REQUIRE(sliced->state.z[i] == z_before[i] + z_step * zdot);
    }
    if (out.visual_updated) {
      // The pixel errors: the same bits on the reference path; on the fast path its g_v differs to rounding.
      const auto close = [&](float a, float b) { return std::fabs(a - b) <= relative_tolerance * std::fabs(b); };
      CHECK(close(out.image_error, twin_out.image_error));
      CHECK(close(out.goal_image_error, twin_out.goal_image_error));
      float worst = 0;
      for (std::size_t i = 0; i < kLatent; ++i)
        worst = std::max(worst, std::fabs(sliced->ws.dz_visual[i] - dz_unsliced[i]));
      MESSAGE("visual_slices " << slices << ": largest |dz_sliced - dz_unsliced| " << worst << " (largest |dz| "
                               << max_abs(dz_unsliced) << ")");
      CHECK(worst <= relative_tolerance * max_abs(dz_unsliced));
    }
  }
  CHECK(updates == 1);
}

TEST_CASE("sliced image dz equals the unsliced step's at the snapshot z, applied once on the S-th step") {
  SUBCASE("reference path: bit for bit") {
    for (int s : {2, 3, 7, 10, 50}) check_sliced_against_unsliced<DecoderPath::reference>(s, 0.0f);
  }
  SUBCASE("fast path: to rounding (the sliced units sum in the reference order)") {
    for (int s : {2, 7, 50}) check_sliced_against_unsliced<DecoderPath::fast>(s, 1e-5f);
  }
}

// The tap pairs of a transposed convolution counted the slow way: every (output, input, tap) triple.
template <class L>
std::uint64_t conv_t_pairs_brute_force() {
  constexpr auto d = L::desc;
  std::uint64_t rows = 0, cols = 0;
  for (int o = 0; o < d.out.h; ++o)
    for (int i = 0; i < d.in.h; ++i)
      for (int t = 0; t < d.kernel; ++t) rows += (i * d.stride - d.padding + t == o) ? 1 : 0;
  for (int o = 0; o < d.out.w; ++o)
    for (int i = 0; i < d.in.w; ++i)
      for (int t = 0; t < d.kernel; ++t) cols += (i * d.stride - d.padding + t == o) ? 1 : 0;
  return rows * cols * static_cast<std::uint64_t>(d.in.c) * d.out.c;
}

TEST_CASE("each slice's work is at most ceil(total / S) plus one unit, and the slices add up to the total") {
  using K = Maif<float, Model>;
  using L0 = std::tuple_element_t<0, Model::visual_decoder>;
  using L1 = std::tuple_element_t<1, Model::visual_decoder>;
  using L2 = std::tuple_element_t<2, Model::visual_decoder>;
  static_assert(L0::desc.kind == LayerKind::fully_connected && L1::desc.kind == LayerKind::conv_transpose2d &&
                L2::desc.kind == LayerKind::conv_transpose2d && std::tuple_size_v<Model::visual_decoder> == 3);
  const std::uint64_t expected = 2 * (L0::desc.in.size() * L0::desc.out.size() + conv_t_pairs_brute_force<L1>() +
                                      conv_t_pairs_brute_force<L2>()) +
                                 std::uint64_t{K::sliced_pixel_work} * kPixels;
  const std::uint32_t total = K::sliced_visual_work_total(), unit = K::sliced_visual_work_max_unit();
  REQUIRE(total == expected);
  MESSAGE("fixture32 sliced visual work " << total << ", largest unit " << unit);
  for (int s : {2, 3, 7, 10, 50, 100, 400}) {
    CAPTURE(s);
    auto rig = std::make_unique<Rig<DecoderPath::fast>>(parameters(s, s));
    const std::uint32_t bound = (total + static_cast<std::uint32_t>(s) - 1) / static_cast<std::uint32_t>(s) + unit;
    std::uint64_t sum = 0;
    std::uint32_t worst = 0;
    for (int k = 0; k < s; ++k) {
      const auto out = rig->step();
      REQUIRE_FALSE(out.status.fault());
      CHECK(out.visual_work <= bound);
      worst = std::max(worst, out.visual_work);
      sum += out.visual_work;
    }
    CHECK(sum == total);
    // The next sequence starts on the next phase 0 and costs the same.
    const auto next = rig->step();
    CHECK(next.visual_work > 0);
    MESSAGE("S = " << s << ": worst slice " << worst << " (bound " << bound << ")");
  }
}

TEST_CASE("the sliced visual pathway allocates nothing") {
  auto rig = std::make_unique<Rig<DecoderPath::fast>>(parameters(20, 20));
  rig->step();  // any lazy initialisation of the test harness out of the way
  maif::test::AllocationCounter counter;
  for (int k = 0; k < 200; ++k) REQUIRE_FALSE(rig->step().status.fault());
  CHECK(counter.count() == 0);
}

TEST_CASE("a non-finite image abandons the sequence with a fault; the next frame's sequence runs") {
  auto rig = std::make_unique<Rig<DecoderPath::fast>>(parameters(10, 5));
  rig->image[17] = std::numeric_limits<float>::quiet_NaN();
  int faults = 0;
  for (int k = 0; k < 10; ++k) {
    const auto out = rig->step();
    faults += out.status.fault() ? 1 : 0;
    CHECK_FALSE(out.visual_updated);
  }
  CHECK(faults == 1);
  CHECK_FALSE(rig->state.visual_sequence.active);
  rig->image[17] = 0.5f;
  int updates = 0;
  for (int k = 0; k < 10; ++k) {
    const auto out = rig->step();
    REQUIRE_FALSE(out.status.fault());
    updates += out.visual_updated ? 1 : 0;
  }
  CHECK(updates == 1);
}

// The sequence's stages overwrite the buffers that earlier stages read (decoder.hpp's ping-pong
// schedule), so a slice cannot run twice: a step refused for bad sensors runs none, and a step that
// faults after its slice ran keeps the slice's progress. Either way the frame's dz is the undisturbed
// twin's, bit for bit (it depends only on the snapshot z and the images).
TEST_CASE("a fault step mid-sequence: refused input runs no slice, a later fault keeps the slice's progress") {
  constexpr int period = 10, slices = 5;
  auto twin = std::make_unique<Rig<DecoderPath::fast>>(parameters(period, slices));
  std::array<float, kLatent> dz_twin{};
  int twin_update_step = -1;
  {
    auto copy = std::make_unique<Rig<DecoderPath::fast>>(parameters(period, slices));
    for (int k = 0; k < period; ++k) {
      const auto out = copy->step();
      REQUIRE_FALSE(out.status.fault());
      if (out.visual_updated) {
        dz_twin = copy->ws.dz_visual;
        twin_update_step = k;
      }
    }
  }
  REQUIRE(twin_update_step == slices - 1);
  REQUIRE(max_abs(dz_twin) > 0.0f);

  SUBCASE("NaN sensors on slice 2: no work that step, the frame completes one step later") {
    int update_step = -1;
    for (int k = 0; k < period; ++k) {
      CAPTURE(k);
      if (k == 2) {
        const auto before = twin->state.visual_sequence;
        auto bad = twin->sensors;
        bad.q[3] = std::numeric_limits<float>::quiet_NaN();
        const auto out = twin->maif.step(twin->state, twin->ws, bad, twin->image.data(), twin->goal);
        CHECK(out.status.fault());
        CHECK(out.visual_work == 0);
        CHECK(twin->state.visual_sequence.cursor.work_done == before.cursor.work_done);
        continue;
      }
      const auto out = twin->step();
      REQUIRE_FALSE(out.status.fault());
      if (out.visual_updated) update_step = k;
    }
    CHECK(update_step == slices);  // the refused step ran no slice
    CHECK(std::memcmp(twin->ws.dz_visual.data(), dz_twin.data(), sizeof dz_twin) == 0);
  }
  SUBCASE("a non-finite update on slice 2 (a goal so far that F overflows): the slice's work is kept") {
    int update_step = -1;
    for (int k = 0; k < period; ++k) {
      CAPTURE(k);
      if (k == 2) {
        const auto before = twin->state;
        auto far = twin->goal;
        far.q[1] = 1e30f;  // finite, so the step runs; its F (e_mu^2) overflows after the slice
        const auto out = twin->maif.step(twin->state, twin->ws, twin->sensors, twin->image.data(), far);
        CHECK(out.status.fault());
        CHECK(out.visual_work > 0);
        CHECK(twin->state.visual_sequence.cursor.work_done == before.visual_sequence.cursor.work_done + out.visual_work);
        CHECK(twin->state.z == before.z);  // nothing else committed
        CHECK(twin->state.step_count == before.step_count);
        continue;
      }
      const auto out = twin->step();
      REQUIRE_FALSE(out.status.fault());
      if (out.visual_updated) update_step = k;
    }
    CHECK(update_step == slices - 1);  // the fault step's slice counted
    CHECK(std::memcmp(twin->ws.dz_visual.data(), dz_twin.data(), sizeof dz_twin) == 0);
  }
  SUBCASE("the same fault on the last slice drops that frame's dz; the next frame's runs") {
    int updates = 0;
    for (int k = 0; k < 2 * period; ++k) {
      CAPTURE(k);
      if (k == slices - 1) {
        auto far = twin->goal;
        far.q[1] = 1e30f;
        const auto out = twin->maif.step(twin->state, twin->ws, twin->sensors, twin->image.data(), far);
        CHECK(out.status.fault());  // (visual_updated: the decoder ran, as on an unsliced fault step)
        CHECK_FALSE(twin->state.visual_sequence.active);
        continue;
      }
      const auto out = twin->step();
      REQUIRE_FALSE(out.status.fault());
      updates += out.visual_updated ? 1 : 0;
    }
    CHECK(updates == 1);  // the second frame's
  }
}

// The fixed-point MAIF (maif_fixed.hpp) over fixture32's int16 decoders, started as the float rig.
using QModel = maif::model::fixture32_q16;

template <DecoderPath Path>
struct FixedRig {
  using K = Maif<Q15_16, QModel, Path>;
  K maif;
  typename K::State state{};
  typename K::Workspace ws{};
  std::array<Q15_16, kPixels> image{}, goal_image{};
  JointSensors<Q15_16, 7> sensors{};
  MaifGoal<Q15_16, 7> goal{};

  explicit FixedRig(int period, int slices)
      : maif([&] {
          MaifParameters<float, QModel> f = tuned_parameters<float, QModel>(MaifTuning<float>{}, 0.001f);
          f.k_v = 1e-3f;
          f.visual_period = period;
          f.visual_slices = slices;
          return fixed_parameters<Q15_16>(f);
        }(),
             panda_joint_limits<Q15_16>()) {
    REQUIRE(fixed_parameters_error(maif.parameters()) == nullptr);
    auto f = std::make_unique<Rig<DecoderPath::reference>>(parameters(10, 1));  // images, joints and z0 in float
    for (std::size_t p = 0; p < kPixels; ++p) {
      image[p] = Q15_16(f->image[p]);
      goal_image[p] = Q15_16(f->goal_image[p]);
    }
    for (std::size_t j = 0; j < 7; ++j) {
      sensors.q[j] = Q15_16(f->sensors.q[j]);
      goal.q[j] = Q15_16(f->goal.q[j]);
    }
    goal.image = goal_image.data();
    const auto z0 = seeded_latent(11, 0.2);
    std::array<Q15_16, kLatent> z0_q{};
    for (std::size_t i = 0; i < kLatent; ++i) z0_q[i] = Q15_16(z0[i]);
    REQUIRE_FALSE(maif.reset(state, z0_q.data(), sensors).fault());
    REQUIRE_FALSE(maif.warm_up(state, ws, sensors, image.data(), 5).fault());
  }
  typename K::Output step() { return maif.step(state, ws, sensors, image.data(), goal); }
};

// Integer sums are exact: the sliced sequence's dz, image errors and F are the unsliced twin's bits.
template <DecoderPath Path>
void check_fixed_sliced_against_unsliced(int slices) {
  CAPTURE(slices);
  const int period = std::max(slices, 10);
  auto sliced = std::make_unique<FixedRig<Path>>(period, slices);
  auto twin = std::make_unique<FixedRig<Path>>(period, 1);
  twin->state = sliced->state;  // the snapshot moment
  const auto twin_out = twin->step();
  REQUIRE_FALSE(twin_out.status.fault());
  REQUIRE(twin_out.visual_updated);
  const auto dz_unsliced = twin->ws.dz_visual;
  int nonzero = 0;
  for (std::int32_t v : dz_unsliced) nonzero += v != 0 ? 1 : 0;
  REQUIRE(nonzero > 0);
  int updates = 0;
  for (int k = 0; k < period; ++k) {
    CAPTURE(k);
    const auto out = sliced->step();
    REQUIRE_FALSE(out.status.fault());
    CHECK(out.visual_updated == (k == slices - 1));
    CHECK((out.visual_work > 0) == (k < slices));
    updates += out.visual_updated ? 1 : 0;
    if (out.visual_updated) {
      CHECK(std::memcmp(sliced->ws.dz_visual.data(), dz_unsliced.data(), sizeof dz_unsliced) == 0);
      CHECK(out.image_error.raw() == twin_out.image_error.raw());
      CHECK(out.goal_image_error.raw() == twin_out.goal_image_error.raw());
    }
  }
  CHECK(updates == 1);
  // With S = 1 the same step applies dz at the start; S > 1 applies it S - 1 steps later, to a z the joint
  // pathway has moved: the step that applies it adds the same z_gain_v dz as the twin's (checked through
  // the bits of dz above; z itself differs by the S - 1 joint-only steps in between).
}

TEST_CASE("fixed point: the sliced image dz equals the unsliced step's bit for bit, applied once on the S-th step") {
  SUBCASE("reference path") {
    for (int s : {2, 3, 7, 50}) check_fixed_sliced_against_unsliced<DecoderPath::reference>(s);
  }
  SUBCASE("fast path (its unsliced twin runs the fast integer loops)") {
    for (int s : {2, 7, 50}) check_fixed_sliced_against_unsliced<DecoderPath::fast>(s);
  }
}

TEST_CASE("fixed point: each slice's work is at most ceil(total / S) plus one unit; the slices add up") {
  using K = Maif<Q15_16, QModel>;
  using F = Maif<float, Model>;
  static_assert(K::sliced_visual_work_total() - K::sliced_pixel_work * static_cast<std::uint32_t>(kPixels) ==
                    F::sliced_visual_work_total() - F::sliced_pixel_work * static_cast<std::uint32_t>(kPixels),
                "the same units and multiply-add counts as the float sequence (a pixel weighs more)");
  const std::uint32_t total = K::sliced_visual_work_total(), unit = K::sliced_visual_work_max_unit();
  for (int s : {2, 10, 50, 100}) {
    CAPTURE(s);
    auto rig = std::make_unique<FixedRig<DecoderPath::fast>>(s, s);
    const std::uint32_t bound = (total + static_cast<std::uint32_t>(s) - 1) / static_cast<std::uint32_t>(s) + unit;
    std::uint64_t sum = 0;
    for (int k = 0; k < s; ++k) {
      const auto out = rig->step();
      REQUIRE_FALSE(out.status.fault());
      CHECK(out.visual_work <= bound);
      sum += out.visual_work;
    }
    CHECK(sum == total);
  }
}

TEST_CASE("fixed point: an overflow-marker pixel abandons the sequence with a fault; the next frame's sequence runs") {
  auto rig = std::make_unique<FixedRig<DecoderPath::fast>>(10, 5);
  rig->image[123] = Q15_16::overflow();  // a pixel outside Q15.16: its error sums overflow
  int faults = 0, updates = 0;
  for (int k = 0; k < 5; ++k) {
    const auto out = rig->step();
    faults += out.status.fault() ? 1 : 0;
    updates += out.visual_updated ? 1 : 0;
  }
  CHECK(faults == 1);
  CHECK(updates == 0);
  CHECK_FALSE(rig->state.visual_sequence.active);
  rig->image[123] = Q15_16(0.5f);
  for (int k = 5; k < 20; ++k) updates += rig->step().visual_updated ? 1 : 0;
  CHECK(updates == 1);  // the frame at step 10 (step 5's phase was not 0)
}

TEST_CASE("visual_slices: bad values are refused with a reason; 1 is the unsliced pathway") {
  CHECK(parameters_error(parameters(10, 1)) == nullptr);
  CHECK(parameters_error(parameters(10, 10)) == nullptr);
  CHECK(std::strcmp(parameters_error(parameters(10, 0)), "MAIF visual_slices must be >= 1") == 0);
  const char* too_many = parameters_error(parameters(10, 11));
  REQUIRE(too_many != nullptr);
  CHECK(std::strstr(too_many, "visual_period must be >= visual_slices") != nullptr);
  auto p = parameters(10, 2);
  p.k_a_v = 1.0f;
  REQUIRE(parameters_error(p) != nullptr);
  CHECK(std::strstr(parameters_error(p), "k_a_v") != nullptr);
  // The fixed-point MAIF slices too, under the same rules.
  MaifParameters<float, QModel> f = tuned_parameters<float, QModel>(MaifTuning<float>{}, 0.001f);
  f.visual_period = 10;
  f.visual_slices = 2;
  CHECK(fixed_parameters_error(fixed_parameters<Q15_16>(f)) == nullptr);
  f.visual_slices = 11;
  REQUIRE(fixed_parameters_error(fixed_parameters<Q15_16>(f)) != nullptr);
  CHECK(std::strstr(fixed_parameters_error(fixed_parameters<Q15_16>(f)), "visual_period must be >= visual_slices") != nullptr);
  f.visual_slices = 1;
  CHECK(fixed_parameters_error(fixed_parameters<Q15_16>(f)) == nullptr);
}

TEST_CASE("with visual_slices = 1 no sliced work is reported and each visual step updates") {
  auto rig = std::make_unique<Rig<DecoderPath::fast>>(parameters(4, 1));
  for (int k = 0; k < 8; ++k) {
    const auto out = rig->step();
    CHECK(out.visual_work == 0);
    CHECK(out.visual_updated == (k % 4 == 0));
  }
}

}  // namespace
