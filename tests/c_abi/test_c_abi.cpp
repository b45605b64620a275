// The C interface's contract (maif/maif.h): memory queries and init over caller memory, every error
// code on its misuse, the fault word, no allocation in a step, and the same output bits as the C++
// kernel it wraps.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "allocation_counter.hpp"
#include "c_abi_common.hpp"  // the descriptor's layout, to forge one of another ABI version
#include "maif/kernel/bpc.hpp"
#include "maif/kernel/encoder.hpp"
#include "maif/kernel/maif.hpp"
#include "maif/kernel/paif.hpp"
#include "maif/maif.h"
#include "maif/model/fixture32.h"
#include "maif/model/fixture32p_random.h"
#include "maif/model/fixture32p_random.hpp"

namespace {

// A block of `size` bytes at an address that is `align` aligned, or deliberately misaligned by `skew`.
struct Block {
  std::vector<unsigned char> raw;
  void* p = nullptr;
  Block(std::size_t size, std::size_t align, std::size_t skew = 0) : raw(size + 2 * align + skew) {
    auto a = reinterpret_cast<std::uintptr_t>(raw.data());
    a = (a + align - 1) / align * align + skew;
    p = reinterpret_cast<void*>(a);
  }
};

maif_sensors rest_sensors() {
  maif_sensors s{};
  const float q[7] = {0.1f, -0.3f, 0.0f, -2.0f, 0.0f, 1.9f, 0.8f};
  std::memcpy(s.q, q, sizeof q);
  return s;
}

constexpr float goal[7] = {0.5f, -0.1f, 0.2f, -1.6f, 0.3f, 1.5f, 0.6f};

// A 32 x 32 camera frame for the fixture models: a smooth pattern in [0.1, 0.9].
std::vector<float> fixture_image() {
  std::vector<float> image(32 * 32);
  for (std::size_t i = 0; i < image.size(); ++i) image[i] = 0.5f + 0.4f * std::sin(0.05f * float(i));
  return image;
}

}  // namespace

TEST_CASE("C ABI: size and alignment queries, and init refuses misuse with the matching error code") {
  maif_limits limits;
  maif_limits_panda(&limits);
  maif_paif_params p;
  maif_paif_default_params(&p);
  CHECK(maif_paif_size() > 0);
  CHECK(maif_paif_align() > 0);
  CHECK(maif_limits_check(&limits) == nullptr);
  CHECK(maif_paif_params_check(&p) == nullptr);

  maif_paif* h = nullptr;
  Block ok(maif_paif_size(), maif_paif_align());
  CHECK(maif_paif_init(nullptr, maif_paif_size(), &p, &limits, &h) == MAIF_E_NULL);
  CHECK(maif_paif_init(ok.p, maif_paif_size(), nullptr, &limits, &h) == MAIF_E_NULL);
  CHECK(maif_paif_init(ok.p, maif_paif_size() - 1, &p, &limits, &h) == MAIF_E_SIZE);
  if (maif_paif_align() > 1) {
    Block skewed(maif_paif_size(), maif_paif_align(), 1);
    CHECK(maif_paif_init(skewed.p, maif_paif_size(), &p, &limits, &h) == MAIF_E_ALIGNMENT);
  }
  maif_paif_params bad = p;
  bad.var_q[3] = 0.0f;
  CHECK(maif_paif_params_check(&bad) != nullptr);
  CHECK(maif_paif_init(ok.p, maif_paif_size(), &bad, &limits, &h) == MAIF_E_PARAMETERS);
  maif_limits bad_limits = limits;
  bad_limits.tau_max[0] = std::numeric_limits<float>::quiet_NaN();
  CHECK(maif_limits_check(&bad_limits) != nullptr);
  CHECK(maif_paif_init(ok.p, maif_paif_size(), &p, &bad_limits, &h) == MAIF_E_LIMITS);
  CHECK(h == nullptr);  // nothing handed out on a refusal

  REQUIRE(maif_paif_init(ok.p, maif_paif_size(), &p, &limits, &h) == MAIF_OK);
  CHECK(static_cast<void*>(h) == ok.p);
  maif_output out{};
  const maif_sensors s = rest_sensors();
  CHECK(maif_paif_step(h, &s, goal, &out) == MAIF_E_NOT_RESET);
  maif_sensors nan = s;
  nan.qdot[2] = std::numeric_limits<float>::quiet_NaN();
  CHECK(maif_paif_reset(h, &nan) == MAIF_E_NON_FINITE);
  CHECK(maif_paif_step(h, &s, goal, &out) == MAIF_E_NOT_RESET);
  CHECK(maif_paif_reset(h, &s) == MAIF_OK);
  CHECK(maif_paif_step(h, &s, goal, &out) == MAIF_OK);
  CHECK(maif_paif_step(h, &s, goal, nullptr) == MAIF_E_NULL);

  // A handle of another kind, or memory that was never initialised, is refused.
  CHECK(maif_bpc_step(reinterpret_cast<maif_bpc*>(h), &s, goal, &out) == MAIF_E_NOT_INITIALISED);
  Block zeros(maif_bpc_size(), maif_bpc_align());
  CHECK(maif_bpc_reset(static_cast<maif_bpc*>(zeros.p), &s) == MAIF_E_NOT_INITIALISED);
  CHECK(maif_maif_step(reinterpret_cast<maif_maif*>(h), &s, nullptr, goal, nullptr, 0, nullptr) == MAIF_E_NULL);
  maif_maif_output mo{};
  CHECK(maif_maif_step(reinterpret_cast<maif_maif*>(h), &s, nullptr, goal, nullptr, 0, &mo) == MAIF_E_NOT_INITIALISED);

  for (int e = MAIF_OK; e <= MAIF_E_VERSION; ++e) CHECK(std::strlen(maif_error_string(static_cast<maif_error>(e))) > 0);
}

TEST_CASE("C ABI: PAIF and BPC give the C++ kernel's bits, flag faults and limits, and do not allocate") {
  namespace k = maif::kernel;
  maif_limits limits;
  maif_limits_panda(&limits);
  maif_paif_params pp;
  maif_paif_default_params(&pp);
  maif_bpc_params bp;
  maif_bpc_default_params(&bp);
  Block pb(maif_paif_size(), maif_paif_align()), bb(maif_bpc_size(), maif_bpc_align());
  maif_paif* paif = nullptr;
  maif_bpc* bpc = nullptr;
  REQUIRE(maif_paif_init(pb.p, maif_paif_size(), &pp, &limits, &paif) == MAIF_OK);
  REQUIRE(maif_bpc_init(bb.p, maif_bpc_size(), &bp, &limits, &bpc) == MAIF_OK);

  const k::Paif<float, 7> cpp_paif(k::PaifParameters<float, 7>{}, k::panda_joint_limits<float>());
  const k::Bpc<float, 7> cpp_bpc(k::libfranka_joint_impedance<float>(), k::panda_joint_limits<float>());
  k::PaifState<float, 7> ps;
  k::BpcState<float, 7> bs;
  maif_sensors s = rest_sensors();
  k::JointSensors<float, 7> ks;
  std::memcpy(ks.q.data(), s.q, sizeof s.q);
  std::memcpy(ks.qdot.data(), s.qdot, sizeof s.qdot);
  REQUIRE(maif_paif_reset(paif, &s) == MAIF_OK);
  REQUIRE(maif_bpc_reset(bpc, &s) == MAIF_OK);
  cpp_paif.reset(ps, ks);
  cpp_bpc.reset(bs, ks);
  k::JointVector<float, 7> g{};
  std::memcpy(g.data(), goal, sizeof goal);

  maif::test::AllocationCounter allocations;
  int mismatches = 0, limited = 0;
  for (int step = 0; step < 200; ++step) {
    s.q[0] += 1e-4f;
    ks.q[0] = s.q[0];
    maif_output a{}, b{};
    REQUIRE(maif_paif_step(paif, &s, goal, &a) == MAIF_OK);
    REQUIRE(maif_bpc_step(bpc, &s, goal, &b) == MAIF_OK);
    const auto ca = cpp_paif.step(ps, ks, g);
    const auto cb = cpp_bpc.step(bs, ks, g);
    mismatches += std::memcmp(a.torque, ca.torque.data(), sizeof a.torque) != 0;
    mismatches += std::memcmp(b.torque, cb.torque.data(), sizeof b.torque) != 0;
    mismatches += std::memcmp(&a.free_energy, &ca.free_energy, sizeof(float)) != 0;
    limited += (b.fault & MAIF_LIMIT_RATE) != 0;
    CHECK((a.fault & MAIF_FAULT_MASK) == 0);
  }
  CHECK(allocations.count() == 0);
  CHECK(mismatches == 0);
  CHECK(limited > 0);  // BPC's 0.4 rad goal step starts rate-limited

  // A NaN sensor holds the last torque and sets the fault bit; the next good sample continues.
  maif_output last{}, held{};
  REQUIRE(maif_bpc_step(bpc, &s, goal, &last) == MAIF_OK);
  maif_sensors bad = s;
  bad.q[5] = std::numeric_limits<float>::quiet_NaN();
  REQUIRE(maif_bpc_step(bpc, &bad, goal, &held) == MAIF_OK);
  CHECK(held.fault == MAIF_FAULT_NON_FINITE_INPUT);
  CHECK(std::memcmp(held.torque, last.torque, sizeof held.torque) == 0);
  maif_sensors huge = s;
  huge.qdot[1] = 1e30f;
  REQUIRE(maif_paif_step(paif, &huge, goal, &held) == MAIF_OK);
  CHECK((held.fault & MAIF_FAULT_NON_FINITE_COMMAND) != 0);
}

TEST_CASE("C ABI: MAIF over the fixture model: descriptor, reset through the encoders, steps, faults") {
  const maif_model* model = &maif_model_fixture32;
  maif_model_info info{};
  maif_maif_model_info_get(model, &info);
  CHECK(std::strcmp(info.name, "fixture32") == 0);
  CHECK(std::strlen(info.weights_sha256) == 64);
  CHECK(info.image_height == 32);
  CHECK(info.latent_size == 64);
  CHECK(info.joint_noise_input == 0);  // the paper's sum fusion
  CHECK(maif_maif_size(nullptr) == 0);

  maif_limits limits;
  maif_limits_panda(&limits);
  maif_maif_params p;
  maif_maif_default_params(model, &p);
  CHECK(maif_maif_params_check(model, &p) == nullptr);
  maif_maif_params bad = p;
  bad.visual_period = 0;
  CHECK(maif_maif_params_check(model, &bad) != nullptr);

  Block block(maif_maif_size(model), maif_maif_align(model));
  maif_maif* h = nullptr;
  CHECK(maif_maif_init(model, block.p, maif_maif_size(model), &bad, &limits, &h) == MAIF_E_PARAMETERS);
  CHECK(maif_maif_init(nullptr, block.p, maif_maif_size(model), &p, &limits, &h) == MAIF_E_NULL);
  REQUIRE(maif_maif_init(model, block.p, maif_maif_size(model), &p, &limits, &h) == MAIF_OK);

  const std::vector<float> image = fixture_image();
  const maif_sensors s = rest_sensors();
  maif_maif_output out{};
  CHECK(maif_maif_step(h, &s, image.data(), goal, nullptr, 1, &out) == MAIF_E_NOT_RESET);
  std::vector<float> nan_image = image;
  nan_image[100] = std::numeric_limits<float>::quiet_NaN();
  CHECK(maif_maif_reset(h, &s, nan_image.data(), 5) == MAIF_E_NON_FINITE);
  REQUIRE(maif_maif_reset(h, &s, image.data(), 5) == MAIF_OK);

  maif::test::AllocationCounter allocations;
  REQUIRE(maif_maif_step(h, &s, image.data(), goal, nullptr, 1, &out) == MAIF_OK);
  CHECK(out.visual_updated == 1);
  CHECK(out.image_error > 0.0f);
  CHECK((out.fault & MAIF_FAULT_MASK) == 0);
  REQUIRE(maif_maif_step(h, &s, nan_image.data(), goal, nullptr, 1, &out) == MAIF_OK);
  CHECK(out.fault == MAIF_FAULT_NON_FINITE_INPUT);
  REQUIRE(maif_maif_step(h, &s, nullptr, goal, nullptr, 0, &out) == MAIF_OK);
  CHECK(out.visual_updated == 0);
  CHECK(allocations.count() == 0);
}

// visual_slices through the C interface (kernel/maif.hpp, "Time-sliced visual pathway"): one frame's
// visual work over 4 steps finishes on the 4th, with the image error the unsliced step reports for the
// same frame and belief; the range is checked, and 0 (a zero-filled struct) reads as unsliced.
TEST_CASE("C ABI: MAIF with visual_slices spreads a frame's visual work over the steps") {
  const maif_model* model = &maif_model_fixture32;
  maif_limits limits;
  maif_limits_panda(&limits);
  maif_maif_params p;
  maif_maif_default_params(model, &p);
  CHECK(p.visual_slices == 1);
  p.visual_period = 4;
  p.visual_slices = 5;
  CHECK(maif_maif_params_check(model, &p) != nullptr);  // more slices than steps between frames
  p.visual_slices = -1;
  CHECK(maif_maif_params_check(model, &p) != nullptr);
  p.visual_slices = 0;
  CHECK(maif_maif_params_check(model, &p) == nullptr);

  const std::vector<float> image = fixture_image();
  const maif_sensors s = rest_sensors();
  auto first_frame_error = [&](std::int32_t slices, std::vector<int>& updated_steps) {
    maif_maif_params q = p;
    q.visual_slices = slices;
    Block block(maif_maif_size(model), maif_maif_align(model));
    maif_maif* h = nullptr;
    REQUIRE(maif_maif_init(model, block.p, maif_maif_size(model), &q, &limits, &h) == MAIF_OK);
    REQUIRE(maif_maif_reset(h, &s, image.data(), 5) == MAIF_OK);
    float first_error = -1.0f;
    for (int k = 0; k < 12; ++k) {
      maif_maif_output out{};
      REQUIRE(maif_maif_step(h, &s, image.data(), goal, nullptr, k % 4 == 0, &out) == MAIF_OK);
      CHECK((out.fault & MAIF_FAULT_MASK) == 0);
      if (out.visual_updated) {
        updated_steps.push_back(k);
        if (first_error < 0) first_error = out.image_error;
      }
    }
    return first_error;
  };
  std::vector<int> unsliced_steps, sliced_steps;
  const float unsliced = first_frame_error(1, unsliced_steps);
  const float sliced = first_frame_error(4, sliced_steps);
  CHECK(unsliced_steps == std::vector<int>{0, 4, 8});
  CHECK(sliced_steps == std::vector<int>{3, 7, 11});
  CHECK(unsliced > 0.0f);
  CHECK(sliced == doctest::Approx(unsliced).epsilon(1e-5));
}

// The joint sensors' noise std at reset (maif_maif_reset_with_noise): a precision-fusion model's joint
// encoder reads it and z0 follows it, bit for bit as the C++ encoder with the same std; the paper's
// sum fusion has no such input and ignores it; an unusable std is refused and leaves the handle unstarted.
TEST_CASE("C ABI: MAIF reset with the joint noise std: read by a precision-fusion model, ignored by the sum") {
  maif_limits limits;
  maif_limits_panda(&limits);
  const std::vector<float> image = fixture_image();
  const maif_sensors s = rest_sensors();
  // The first step's belief mu = g_q(z0) (no warm-up), after a reset with noise std `sd` (< 0: maif_maif_reset).
  auto first_mu = [&](const maif_model* model, float sd) {
    maif_maif_params p;
    maif_maif_default_params(model, &p);
    Block block(maif_maif_size(model), maif_maif_align(model));
    maif_maif* h = nullptr;
    REQUIRE(maif_maif_init(model, block.p, maif_maif_size(model), &p, &limits, &h) == MAIF_OK);
    REQUIRE((sd < 0 ? maif_maif_reset(h, &s, image.data(), 0) : maif_maif_reset_with_noise(h, &s, image.data(), 0, sd)) ==
            MAIF_OK);
    maif_maif_output out{};
    REQUIRE(maif_maif_step(h, &s, image.data(), goal, nullptr, 1, &out) == MAIF_OK);
    return std::vector<float>(out.mu, out.mu + 7);
  };

  maif_model_info info{};
  const maif_model* sum = &maif_model_fixture32;
  maif_maif_model_info_get(sum, &info);
  CHECK(info.joint_noise_input == 0);
  CHECK(first_mu(sum, 0.5f) == first_mu(sum, -1.0f));

  const maif_model* precision = &maif_model_fixture32p_random;
  maif_maif_model_info_get(precision, &info);
  CHECK(info.joint_noise_input == 1);
  CHECK(first_mu(precision, 0.0f) == first_mu(precision, -1.0f));  // maif_maif_reset is std 0
  const std::vector<float> noisy = first_mu(precision, 0.5f);
  CHECK(noisy != first_mu(precision, 0.0f));
  // The C++ kernel's encoder and decoder with the same std give the same bits.
  using M = maif::model::fixture32p_random;
  namespace k = maif::kernel;
  auto encoder = std::make_unique<k::EncoderWorkspace<float, M>>();
  float z0[M::latent_size];
  k::encode_latent<float, M>(s.q, image.data(), *encoder, z0, 0.5f);
  auto controller = std::make_unique<k::Maif<float, M, k::DecoderPath::fast>>(k::MaifParameters<float, M>{},
                                                                              k::panda_joint_limits<float>());
  auto state = std::make_unique<k::MaifState<float, M>>();
  auto ws = std::make_unique<k::MaifWorkspace<float, M>>();
  k::JointSensors<float, 7> sensors{};
  for (std::size_t j = 0; j < 7; ++j) sensors.q[j] = s.q[j], sensors.qdot[j] = s.qdot[j];
  REQUIRE(!controller->reset(*state, z0, sensors).fault());
  const auto expected = controller->decode_joints(*state, *ws);
  CHECK(std::memcmp(noisy.data(), expected.data(), sizeof(float) * 7) == 0);

  // An unusable std: MAIF_E_PARAMETERS, and the handle is not started (even one that was).
  maif_maif_params p;
  maif_maif_default_params(precision, &p);
  Block block(maif_maif_size(precision), maif_maif_align(precision));
  maif_maif* h = nullptr;
  REQUIRE(maif_maif_init(precision, block.p, maif_maif_size(precision), &p, &limits, &h) == MAIF_OK);
  REQUIRE(maif_maif_reset_with_noise(h, &s, image.data(), 0, 0.1f) == MAIF_OK);
  for (const float bad : {-0.1f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    CHECK(maif_maif_reset_with_noise(h, &s, image.data(), 0, bad) == MAIF_E_PARAMETERS);
    maif_maif_output out{};
    CHECK(maif_maif_step(h, &s, image.data(), goal, nullptr, 1, &out) == MAIF_E_NOT_RESET);
  }
  CHECK(maif_maif_reset_with_noise(nullptr, &s, image.data(), 0, 0.1f) == MAIF_E_NULL);
}

// The block's encoder and decoder workspaces share one region (maif_c_model.cpp): a second reset, after
// steps that filled the decoders' workspace, must start exactly as a fresh block does.
TEST_CASE("C ABI: MAIF reset after steps gives the bits of a fresh block") {
  const maif_model* model = &maif_model_fixture32;
  maif_limits limits;
  maif_limits_panda(&limits);
  maif_maif_params p;
  maif_maif_default_params(model, &p);
  const std::vector<float> image = fixture_image();
  std::vector<float> other(image.size());
  for (std::size_t i = 0; i < other.size(); ++i) other[i] = 0.5f + 0.4f * std::cos(0.03f * float(i));
  const maif_sensors s = rest_sensors();
  auto run = [&](maif_maif* h) {
    REQUIRE(maif_maif_reset(h, &s, image.data(), 5) == MAIF_OK);
    std::vector<maif_maif_output> outs(10);
    for (auto& out : outs) REQUIRE(maif_maif_step(h, &s, image.data(), goal, image.data(), 1, &out) == MAIF_OK);
    return outs;
  };
  Block fresh(maif_maif_size(model), maif_maif_align(model)), reused(maif_maif_size(model), maif_maif_align(model));
  maif_maif* a = nullptr;
  maif_maif* b = nullptr;
  REQUIRE(maif_maif_init(model, fresh.p, maif_maif_size(model), &p, &limits, &a) == MAIF_OK);
  REQUIRE(maif_maif_init(model, reused.p, maif_maif_size(model), &p, &limits, &b) == MAIF_OK);
  REQUIRE(maif_maif_reset(b, &s, other.data(), 5) == MAIF_OK);
  for (int k = 0; k < 7; ++k) {
    maif_maif_output out{};
    REQUIRE(maif_maif_step(b, &s, other.data(), goal, other.data(), 1, &out) == MAIF_OK);
  }
  const auto expected = run(a), again = run(b);
  for (std::size_t k = 0; k < expected.size(); ++k)
    CHECK(std::memcmp(&expected[k], &again[k], sizeof(maif_maif_output)) == 0);
}

// A model library built against another MAIF_ABI_VERSION (its descriptor's operations may sit elsewhere):
// refused with MAIF_E_VERSION, never called.
TEST_CASE("C ABI: a model descriptor of another ABI version is refused, not called") {
  maif_model other = maif_model_fixture32;  // the same operations, another version number
  other.abi_version = MAIF_ABI_VERSION - 1;
  maif_limits limits;
  maif_limits_panda(&limits);
  maif_maif_params p;
  maif_maif_default_params(&maif_model_fixture32, &p);
  CHECK(maif_maif_size(&other) == 0);
  CHECK(maif_maif_align(&other) == 0);
  REQUIRE(maif_maif_params_check(&other, &p) != nullptr);
  CHECK(std::strstr(maif_maif_params_check(&other, &p), "MAIF_ABI_VERSION") != nullptr);
  maif_model_info info{};
  maif_maif_model_info_get(&other, &info);
  CHECK(info.name == nullptr);
  maif_maif_params untouched{};
  maif_maif_default_params(&other, &untouched);
  CHECK(untouched.k_a == 0.0f);
  Block block(maif_maif_size(&maif_model_fixture32), maif_maif_align(&maif_model_fixture32));
  maif_maif* h = nullptr;
  CHECK(maif_maif_init(&other, block.p, maif_maif_size(&maif_model_fixture32), &p, &limits, &h) == MAIF_E_VERSION);
  CHECK(h == nullptr);
  CHECK(std::strstr(maif_error_string(MAIF_E_VERSION), "MAIF_ABI_VERSION") != nullptr);
}
