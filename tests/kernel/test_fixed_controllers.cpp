// PAIF and BPC in Q15.16 (q_formats.hpp) against the double kernels: the torque error along a closed
// loop (same sensor stream, and each controller closing its own loop), the goals reached, the rate limit
// exact at 1 N m per step, and the overflow marker taking the fault path that NaN takes in float.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "decoupled_joints.hpp"
#include "maif/kernel/bpc.hpp"
#include "maif/kernel/paif.hpp"
#include "maif/kernel/q_formats.hpp"

using maif::kernel::JointSensors;
using maif::kernel::JointVector;
using maif::kernel::panda_joint_limits;
using maif::test::DecoupledJoints;
using maif::test::kLoad;
using maif::test::max_abs_diff;
using Q = maif::kernel::Q15_16;

namespace {

constexpr JointVector<double, 7> kFixedGoal = {0.5, -0.3, 0.2, -0.4, 0.6, 0.3, -0.5};

template <class T>
JointVector<T, 7> convert(const JointVector<double, 7>& v) {
  JointVector<T, 7> out{};
  for (std::size_t i = 0; i < 7; ++i) out[i] = T(v[i]);
  return out;
}

template <class T>
JointVector<double, 7> to_double(const JointVector<T, 7>& v) {
  JointVector<double, 7> out{};
  for (std::size_t i = 0; i < 7; ++i) out[i] = double(v[i]);
  return out;
}

// The sensors and goals as Q15.16 holds them, back in double: so that a double kernel sees the same
// inputs.
JointSensors<double, 7> quantised(const JointSensors<double, 7>& s) {
  return {to_double(convert<Q>(s.q)), to_double(convert<Q>(s.qdot))};
}
JointVector<double, 7> quantised(const JointVector<double, 7>& v) { return to_double(convert<Q>(v)); }

// Double parameters that give the double kernel the constants the Q15.16 kernel computes from its own
// (rounded) parameters: the precisions 1/Sigma, k_mu, k_a (dt stays 0.001: Q4.27's dt differs by 1.5e-6
// relative, and the rate limit 1000 dt rounds to exactly 1 N m in Q15.16, as in double). Comparing with these isolates the arithmetic.
maif::kernel::PaifParameters<double, 7> as_q_rounds_them(maif::kernel::PaifParameters<double, 7> p) {
  for (auto* v : {&p.var_q, &p.var_qdot, &p.var_mu, &p.var_muprime})
    for (double& x : *v) x = 1.0 / double(Q(1) / Q(x));
  p.k_mu = double(Q(p.k_mu));
  p.k_a = double(Q(p.k_a));
  return p;
}


const maif::kernel::Paif<double, 7> paif_d(maif::kernel::PaifParameters<double, 7>{}, panda_joint_limits<double>());
const maif::kernel::Paif<Q, 7> paif_q(maif::kernel::PaifParameters<Q, 7>{}, panda_joint_limits<Q>());
const maif::kernel::Bpc<Q, 7> bpc_q(maif::kernel::libfranka_joint_impedance<Q>(), panda_joint_limits<Q>());

}  // namespace

TEST_CASE("Q15.16 PAIF: same sensor stream as the double PAIF's closed loop, torque within 5 mN m") {
  // Same inputs and the same rounded constants: the arithmetic's error. Against the double kernel with
  // the exact parameters and sensors: what a user of the Q15.16 controller sees in all.
  const maif::kernel::Paif<double, 7> paif_same(as_q_rounds_them(maif::kernel::PaifParameters<double, 7>{}),
                                                panda_joint_limits<double>());
  maif::kernel::PaifState<double, 7> s_same, s_exact;
  maif::kernel::PaifState<Q, 7> sq;
  DecoupledJoints plant;
  paif_same.reset(s_same, quantised(plant.sensors<double>()));
  paif_d.reset(s_exact, plant.sensors<double>());
  paif_q.reset(sq, plant.sensors<Q>());
  double worst = 0.0, worst_exact = 0.0, worst_energy = 0.0;
  for (int k = 0; k < 10000; ++k) {  // 10 s: the reach and the settling under the load
    const auto od = paif_same.step(s_same, quantised(plant.sensors<double>()), quantised(kFixedGoal));
    const auto oe = paif_d.step(s_exact, plant.sensors<double>(), kFixedGoal);
    const auto oq = paif_q.step(sq, plant.sensors<Q>(), convert<Q>(kFixedGoal));
    REQUIRE_FALSE(oq.status.fault());
    worst = std::max(worst, max_abs_diff(od.torque, to_double(oq.torque)));
    worst_exact = std::max(worst_exact, max_abs_diff(oe.torque, to_double(oq.torque)));
    worst_energy = std::max(worst_energy, std::abs(od.free_energy - double(oq.free_energy)));
    plant.advance(oe.torque);
  }
  MESSAGE("PAIF Q15.16 vs double: same inputs and constants: max |tau| error "
          << worst << " N m, max |F| error " << worst_energy << "; vs exact parameters and sensors " << worst_exact
          << " N m");
  // Measured 2.2 mN m and 9.9 mN m (1e-4 of the 25 N m loads): the remaining constants' roundings
  // (dt in Q4.27, k_mu P_mu' in Q15.16) integrated by the beliefs and the action.
  CHECK(worst < 5e-3);
  CHECK(worst_energy < 1e-3);
  CHECK(worst_exact < 2e-2);
}

TEST_CASE("Q15.16 PAIF closes the loop: goal within 1 mrad and load absorbed, like double") {
  maif::kernel::PaifState<Q, 7> state;
  DecoupledJoints plant, plant_d;
  maif::kernel::PaifState<double, 7> sd;
  paif_q.reset(state, plant.sensors<Q>());
  paif_d.reset(sd, plant_d.sensors<double>());
  maif::kernel::PaifOutput<Q, 7> out;
  int faults = 0;
  double worst_track = 0.0;
  for (int k = 0; k < 30000; ++k) {
    out = paif_q.step(state, plant.sensors<Q>(), convert<Q>(kFixedGoal));
    faults += out.status.fault() ? 1 : 0;
    plant.advance(to_double(out.torque));
    plant_d.advance(paif_d.step(sd, plant_d.sensors<double>(), kFixedGoal).torque);
    worst_track = std::max(worst_track, max_abs_diff(plant.q, plant_d.q));
  }
  const double q_error = max_abs_diff(plant.q, kFixedGoal);
  const double load_error = max_abs_diff(to_double(out.torque), kLoad);
  MESSAGE("PAIF Q15.16 after 30 s: max |q - q_d| = " << q_error << " rad, max |tau - load| = " << load_error
                                                    << " N m; largest distance from the double loop " << worst_track
                                                    << " rad");
  CHECK(faults == 0);
  CHECK(q_error < 1e-3);
  CHECK(load_error < 1e-2);
  CHECK(worst_track < 1e-4);
}

TEST_CASE("Q15.16 BPC: torque equal to double's on the same inputs, within 10 mN m with the sensors' rounding") {
  for (const double tau : {0.0, 0.05}) {
    auto gains_d = maif::kernel::libfranka_joint_impedance<double>();
    auto gains_q = maif::kernel::libfranka_joint_impedance<Q>();
    gains_q.goal_time_constant = Q(tau);
    gains_d.goal_time_constant = double(gains_q.goal_time_constant);  // the same rounded constant
    const maif::kernel::Bpc<double, 7> bd(gains_d, panda_joint_limits<double>());
    const maif::kernel::Bpc<Q, 7> bq(gains_q, panda_joint_limits<Q>());
    maif::kernel::BpcState<double, 7> sd, sd_raw;
    maif::kernel::BpcState<Q, 7> sq;
    DecoupledJoints plant;
    plant.q = {0.1, -0.2, 0.3, -0.1, 0.2, 0.1, -0.1};
    bd.reset(sd, quantised(plant.sensors<double>()));
    bd.reset(sd_raw, plant.sensors<double>());
    bq.reset(sq, plant.sensors<Q>());
    double worst_same = 0.0, worst_raw = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const auto od = bd.step(sd, quantised(plant.sensors<double>()), quantised(kFixedGoal));
      const auto od_raw = bd.step(sd_raw, plant.sensors<double>(), kFixedGoal);
      const auto oq = bq.step(sq, plant.sensors<Q>(), convert<Q>(kFixedGoal));
      REQUIRE_FALSE(oq.status.fault());
      worst_same = std::max(worst_same, max_abs_diff(od.torque, to_double(oq.torque)));
      worst_raw = std::max(worst_raw, max_abs_diff(od_raw.torque, to_double(oq.torque)));
      plant.advance(od_raw.torque);
    }
    MESSAGE("BPC Q15.16 (goal filter " << tau << " s) vs double: same inputs " << worst_same
                                       << " N m, double on unrounded sensors " << worst_raw << " N m");
        // Without the filter the law is exact on Q15.16 inputs; with it, the filter gain dt / (tau + dt)
    // is formed from Q4.27's dt (1.5e-6 relative) and rounded to Q4.27 (measured 0.9 mN m).
    CHECK(worst_same <= (tau > 0 ? 2e-3 : 0.0));
    // The rounding of q and the goal to Q15.16 (half an LSB each) times K, of qdot times D.
    CHECK(worst_raw <= (2 * 600 + 50) * 0.5 / 65536 + 3.0 / 65536);
  }
}

TEST_CASE("Q15.16 BPC closes the loop at the impedance law's equilibrium q_d - L/K") {
  maif::kernel::BpcState<Q, 7> state;
  DecoupledJoints plant;
  bpc_q.reset(state, plant.sensors<Q>());
  const auto goal = JointVector<double, 7>{0.1, -0.1, 0.15, -0.05, 0.1, 0.05, -0.1};
  const auto gains = maif::kernel::libfranka_joint_impedance<double>();
  for (int k = 0; k < 5000; ++k) plant.advance(to_double(bpc_q.step(state, plant.sensors<Q>(), convert<Q>(goal)).torque));
  double distance = 0.0;
  for (std::size_t i = 0; i < 7; ++i)
    distance = std::max(distance, std::abs(plant.q[i] - (goal[i] - kLoad[i] / gains.stiffness[i])));
  MESSAGE("BPC Q15.16 after 5 s: max distance from q_d - L/K = " << distance << " rad");
  CHECK(distance < 1e-4);
}

TEST_CASE("Q15.16 rate limit: a large goal step ramps the torque by exactly 1 N m per step") {
  maif::kernel::BpcState<Q, 7> state;
  JointSensors<Q, 7> s{};
  bpc_q.reset(state, s);
  JointVector<Q, 7> goal{};
  goal[0] = Q(1);
  for (int k = 1; k <= 20; ++k) {
    const auto out = bpc_q.step(state, s, goal);
    CHECK(out.status.rate_limited);
    CHECK(out.torque[0].raw() == k * 65536);  // dtau_max dt from the Q4.27 dt: 1.0, not 1.007
  }
}

TEST_CASE("Q15.16 faults: an unrepresentable sample or an overflow in the law holds the last torque") {
  maif::kernel::PaifState<Q, 7> state;
  DecoupledJoints plant;
  paif_q.reset(state, plant.sensors<Q>());
  for (int k = 0; k < 50; ++k) paif_q.step(state, plant.sensors<Q>(), convert<Q>(kFixedGoal));
  const auto before = state;
  const auto held = state.safety.last_torque;

  auto sensors = plant.sensors<Q>();
  sensors.qdot[2] = Q(1e6);  // outside Q15.16: the conversion gives the marker, as NaN would be
  auto out = paif_q.step(state, sensors, convert<Q>(kFixedGoal));
  CHECK(out.status.non_finite_input);
  CHECK(out.torque == held);

  sensors = plant.sensors<Q>();
  sensors.qdot[2] = Q(30000);  // representable, but e_qdot^2 overflows inside the law
  out = paif_q.step(state, sensors, convert<Q>(kFixedGoal));
  CHECK(out.status.non_finite_command);
  CHECK_FALSE(out.status.non_finite_input);
  CHECK(out.torque == held);
  for (std::size_t i = 0; i < 7; ++i) {
    CHECK(state.mu[i].raw() == before.mu[i].raw());
    CHECK(state.action[i].raw() == before.action[i].raw());
  }
  // And the next good sample continues from the committed state.
  out = paif_q.step(state, plant.sensors<Q>(), convert<Q>(kFixedGoal));
  CHECK_FALSE(out.status.fault());

  maif::kernel::BpcState<Q, 7> bs;
  bpc_q.reset(bs, plant.sensors<Q>());
  auto far = convert<Q>(kFixedGoal);
  far[0] = Q(100);  // K e = 6e4 > 2^15: overflow of the law, not a saturated torque
  CHECK(bpc_q.step(bs, plant.sensors<Q>(), far).status.non_finite_command);
}

TEST_CASE("Q15.16 parameters: dt k_a and tau + dt outside the step-constant format are refused") {
  maif::kernel::PaifParameters<Q, 7> p;
  CHECK(parameters_error(p) == nullptr);
  p.k_a = Q(20000);  // dt k_a = 20 > 16
  REQUIRE(parameters_error(p) != nullptr);
  CHECK(std::string(parameters_error(p)).find("dt * k_a") != std::string::npos);
  auto b = maif::kernel::libfranka_joint_impedance<Q>();
  CHECK(parameters_error(b) == nullptr);
  b.goal_time_constant = Q(20);
  CHECK(parameters_error(b) != nullptr);
  CHECK(limits_error(panda_joint_limits<Q>()) == nullptr);
}
