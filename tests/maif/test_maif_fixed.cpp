// MAIF in fixed point (maif_fixed.hpp): Maif<Q15_16, fixture32_q16> (int16 decoders, the law in Q
// formats) against Maif<float> on the same model, along a short closed loop on a toy plant with a
// visual goal term every 10th step; bit-for-bit repeatable; faults through the overflow marker.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "maif/kernel/maif.hpp"
#include "maif/kernel/maif_fixed.hpp"
#include "maif/model/fixture32_q16.hpp"
#include "maif_q16_run.hpp"
#include "toy_joints.hpp"

namespace {

using namespace maif::kernel;
using Model = maif::model::fixture32_q16;
using Q = Q15_16;

template <class T>
struct Rig {
  Maif<T, Model> maif;
  MaifState<T, Model> state{};
  MaifWorkspace<T, Model> ws{};
  std::array<T, Model::image_size> goal_image{};
  Rig(const MaifParameters<T, Model>& p, const JointLimits<T, 7>& l) : maif(p, l) {}
};

MaifParameters<float, Model> float_parameters() {
  MaifParameters<float, Model> p = tuned_parameters<float, Model>(MaifTuning<float>{}, 0.001f);
  p.k_v = 1e-3f;  // the fixture's random decoders: a visual term that moves z visibly in 1 s
  p.visual_period = 10;
  return p;
}

std::array<float, Model::latent_size> seeded_latent(std::uint64_t seed, double offset) {
  std::mt19937_64 rng(seed);
  std::array<float, Model::latent_size> z{};
  for (auto& v : z) v = static_cast<float>(offset + 0.5 * (static_cast<double>(rng() % 2001) / 1000.0 - 1.0));
  return z;
}

struct Run {
  std::vector<std::array<double, 7>> torques;
  double final_goal_error = 0;
  int faults = 0;
};

// Starts at g_q(z0) (decoded in float), goal g_q, g_v of a nearby latent; 1 s at 1 kHz.
template <class T>
Run closed_loop(const MaifParameters<T, Model>& p, const JointLimits<T, 7>& limits, int steps) {
  auto ref = std::make_unique<Rig<float>>(float_parameters(), panda_joint_limits<float>());
  const auto z0 = seeded_latent(5, 0.2), z_goal = seeded_latent(6, 0.25);
  MaifState<float, Model> s0{};
  s0.z = z0;
  const auto q0 = ref->maif.decode_joints(s0, ref->ws);
  s0.z = z_goal;
  const auto q_goal = ref->maif.decode_joints(s0, ref->ws);
  decoder_forward<DecoderPath::reference>(z_goal.data(), ref->ws.visual);

  auto rig = std::make_unique<Rig<T>>(p, limits);
  for (std::size_t i = 0; i < Model::image_size; ++i) rig->goal_image[i] = T(ref->ws.visual.output()[i]);
  maif::test::ToyJoints plant;
  for (std::size_t j = 0; j < 7; ++j) plant.q[j] = q0[j];
  auto sensors = [&] { return plant.sensors<T>(); };
  std::array<T, Model::latent_size> z0_t{};
  for (std::size_t i = 0; i < z0.size(); ++i) z0_t[i] = T(z0[i]);
  REQUIRE_FALSE(rig->maif.reset(rig->state, z0_t.data(), sensors()).fault());
  REQUIRE_FALSE(rig->maif.warm_up(rig->state, rig->ws, sensors(), nullptr, 30).fault());
  MaifGoal<T, 7> goal{{}, rig->goal_image.data()};
  for (std::size_t j = 0; j < 7; ++j) goal.q[j] = T(q_goal[j]);
  Run run;
  for (int k = 0; k < steps; ++k) {
    const auto out = rig->maif.step(rig->state, rig->ws, sensors(), nullptr, goal);
    run.faults += out.status.fault() ? 1 : 0;
    const std::array<double, 7> tau = plant.advance(out.torque);
    run.torques.push_back(tau);
  }
  double sq = 0;
  for (std::size_t j = 0; j < 7; ++j) sq += (plant.q[j] - q_goal[j]) * (plant.q[j] - q_goal[j]);
  run.final_goal_error = std::sqrt(sq);
  return run;
}

// The largest |float - fixed| torque over a run, and the largest float torque.
std::pair<double, double> torque_gap(const Run& f, const Run& q) {
  double worst = 0, scale = 0;
  for (std::size_t k = 0; k < f.torques.size(); ++k)
    for (std::size_t j = 0; j < 7; ++j) {
      worst = std::fmax(worst, std::fabs(f.torques[k][j] - q.torques[k][j]));
      scale = std::fmax(scale, std::fabs(f.torques[k][j]));
    }
  return {worst, scale};
}

JointLimits<Q, 7> fixed_limits() {
  const auto f = panda_joint_limits<float>();
  JointLimits<Q, 7> l{};
  for (std::size_t j = 0; j < 7; ++j) {
    l.tau_max[j] = Q(f.tau_max[j]);
    l.dtau_max[j] = Q(f.dtau_max[j]);
  }
  return l;
}

}  // namespace

TEST_CASE("fixed-point MAIF (int16 decoders, Q formats) follows the float MAIF along a 1 s closed loop") {
  const MaifParameters<Q, Model> pq = fixed_parameters<Q>(float_parameters());
  REQUIRE(fixed_parameters_error(pq) == nullptr);
  REQUIRE(Maif<Q, Model>(pq, fixed_limits()).constants_finite());
  const Run f = closed_loop<float>(float_parameters(), panda_joint_limits<float>(), 1000);
  const Run q = closed_loop<Q>(pq, fixed_limits(), 1000);
  const auto [worst, scale] = torque_gap(f, q);
  MESSAGE("largest float/Q16 torque difference over 1 s: " << worst << " N m (largest torque " << scale
                                                            << " N m); joint goal error after 1 s: float "
                                                            << f.final_goal_error << " rad, Q16 " << q.final_goal_error
                                                            << " rad");
  CHECK(f.faults == 0);
  CHECK(q.faults == 0);
  CHECK(scale > 0.1);  // the loop did something
  CHECK(worst < 1e-3 * scale);
  CHECK(std::fabs(q.final_goal_error - f.final_goal_error) < 1e-4);
  // Integer arithmetic: the same run again gives the same torques, bit for bit.
  CHECK(closed_loop<Q>(pq, fixed_limits(), 1000).torques == q.torques);
}

TEST_CASE("fixed-point MAIF with the inverse-variance pixel weights (squared Q1.30 roots) follows the float MAIF") {
  MaifParameters<float, Model> pf = float_parameters();
  pf.pixel_weighting = PixelWeighting::inverse_variance;
  pf.k_v = 1e-5f;  // w_p up to 1 / var_v_min = 1000: an image pull strong enough that unsquared roots fail
  const MaifParameters<Q, Model> pq = fixed_parameters<Q>(pf);
  REQUIRE(fixed_parameters_error(pq) == nullptr);
  REQUIRE(Maif<Q, Model>(pq, fixed_limits()).constants_finite());
  const Run f = closed_loop<float>(pf, panda_joint_limits<float>(), 1000);
  const Run q = closed_loop<Q>(pq, fixed_limits(), 1000);
  const auto [worst, scale] = torque_gap(f, q);
  MESSAGE("inverse variance: largest float/Q16 torque difference over 1 s: " << worst << " N m (largest " << scale << ")");
  CHECK(f.faults == 0);
  CHECK(q.faults == 0);
  CHECK(scale > 0.1);
  CHECK(worst < 1e-3 * scale);
}

TEST_CASE("fixed-point MAIF faults: a sensor outside Q15.16 holds the torque; an overflowing law commits nothing") {
  const MaifParameters<Q, Model> pq = fixed_parameters<Q>(float_parameters());
  auto rig = std::make_unique<Rig<Q>>(pq, fixed_limits());
  std::array<Q, Model::latent_size> z0{};
  JointSensors<Q, 7> s{};
  REQUIRE_FALSE(rig->maif.reset(rig->state, z0.data(), s).fault());
  MaifGoal<Q, 7> goal{};
  const auto good = rig->maif.step(rig->state, rig->ws, s, nullptr, goal);
  REQUIRE_FALSE(good.status.fault());
  const auto before = rig->state.z;
  s.q[2] = Q(1e6);  // out of range: the marker
  const auto bad = rig->maif.step(rig->state, rig->ws, s, nullptr, goal);
  CHECK(bad.status.non_finite_input);
  CHECK(rig->state.z == before);
  // A goal so far away that the law's errors leave their formats: held, not committed.
  s.q[2] = Q(0);
  for (auto& g : goal.q) g = Q(30000);
  const auto overflow = rig->maif.step(rig->state, rig->ws, s, nullptr, goal);
  CHECK(overflow.status.fault());
  CHECK(rig->state.z == before);
  CHECK(fixed_parameters_error([&] {
          auto p = pq;
          p.k_a_v = Q(1);
          return p;
        }()) != nullptr);
}

TEST_CASE("fixed-point MAIF: the recorded hash of the run the Cortex-M3 image replays (tests/m3/maif_q16_run.hpp)") {
  static maif::m3::MaifQ16Run run;
  const std::uint64_t h = maif::m3::run_maif_q16(run, [] {}, [] {});
  MESSAGE("maif-q16 hash: 0x" << std::hex << h);
  CHECK(h == maif::m3::kMaifQ16Hash);
  CHECK(run.state.step_count == maif::m3::kMaifQ16Steps);  // every step committed
}

TEST_CASE("fixed-point MAIF, visual pathway sliced over 10 periods: the recorded hash the Cortex-M3 image replays") {
  static maif::m3::MaifQ16Run run;
  const std::uint64_t h = maif::m3::run_maif_q16<maif::m3::kMaifQ16Slices>(run, [] {}, [] {});
  MESSAGE("maif-q16 sliced hash: 0x" << std::hex << h);
  CHECK(h == maif::m3::kMaifQ16SlicedHash);
  CHECK(run.state.step_count == maif::m3::kMaifQ16Steps);  // every step committed
  CHECK(h != maif::m3::kMaifQ16Hash);                      // the image term lands later: other outputs
}
