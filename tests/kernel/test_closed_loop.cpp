// Both controllers closing the loop around a test-local plant: seven decoupled joints, each a rigid
// inertia with viscous damping (Gazebo's URDF joint damping 1 N m s/rad) under a constant load that
// stands in for gravity. PAIF must reach the goal and absorb the load through its integrating action;
// BPC must settle at the impedance law's steady-state error q_d - L/K. Also float vs double agreement.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "maif/kernel/bpc.hpp"
#include "maif/kernel/paif.hpp"
#include "decoupled_joints.hpp"

using maif::kernel::JointSensors;
using maif::kernel::JointVector;
using maif::kernel::panda_joint_limits;

using maif::test::DecoupledJoints;
using maif::test::kLoad;
using maif::test::max_abs_diff;

namespace {

constexpr JointVector<double, 7> kGoal = {0.5, -0.3, 0.2, -0.4, 0.6, 0.3, -0.5};


}  // namespace

TEST_CASE("closed loop: PAIF reaches the goal under a constant load, which its action absorbs") {
  const maif::kernel::Paif<double, 7> paif(maif::kernel::PaifParameters<double, 7>{}, panda_joint_limits<double>());
  maif::kernel::PaifState<double, 7> state;
  DecoupledJoints plant;
  paif.reset(state, plant.sensors<double>());
  maif::kernel::PaifOutput<double, 7> out;
  int faults = 0;
  const int steps = 30000;  // 30 s: PAIF is the slow one (the paper's finding)
  for (int k = 0; k < steps; ++k) {
    out = paif.step(state, plant.sensors<double>(), kGoal);
    faults += out.status.fault() ? 1 : 0;
    plant.advance(out.torque);
  }
  const double q_error = max_abs_diff(plant.q, kGoal);
  const double load_error = max_abs_diff(out.torque, kLoad);
  const double belief_error = max_abs_diff(state.mu, plant.q);
  MESSAGE("PAIF after 30 s: max |q - q_d| = " << q_error << " rad, max |tau - load| = " << load_error
                                             << " N m, max |mu - q| = " << belief_error << " rad");
  CHECK(faults == 0);
  CHECK(q_error < 1e-3);
  CHECK(load_error < 1e-2);
  CHECK(belief_error < 1e-3);
}

namespace {

// Runs BPC from rest for `steps` control steps; returns the largest |q - (q_d - L/K)| over the last
// second, i.e. the distance from the impedance law's equilibrium once transients should be over.
double bpc_distance_from_equilibrium(const maif::kernel::BpcParameters<double, 7>& gains,
                                     const JointVector<double, 7>& goal, int steps, DecoupledJoints& plant) {
  const maif::kernel::Bpc<double, 7> bpc(gains, panda_joint_limits<double>());
  maif::kernel::BpcState<double, 7> state;
  bpc.reset(state, plant.sensors<double>());
  JointVector<double, 7> equilibrium{};
  for (std::size_t i = 0; i < 7; ++i) equilibrium[i] = goal[i] - kLoad[i] / gains.stiffness[i];
  double distance = 0.0;
  for (int k = 0; k < steps; ++k) {
    const auto out = bpc.step(state, plant.sensors<double>(), goal);
    plant.advance(out.torque);
    if (k >= steps - 1000) distance = std::max(distance, max_abs_diff(plant.q, equilibrium));
  }
  return distance;
}

}  // namespace

TEST_CASE("closed loop: BPC settles with the steady-state error K^-1 L under an uncompensated load") {
  const auto gains = maif::kernel::libfranka_joint_impedance<double>();
  const JointVector<double, 7> small_goal = {0.2, -0.2, 0.15, -0.2, 0.3, 0.2, -0.3};
  DecoupledJoints plant;
  const double distance = bpc_distance_from_equilibrium(gains, small_goal, 8000, plant);
  MESSAGE("BPC, 0.15-0.3 rad steps, last second of 8 s: max |q - (q_d - L/K)| = "
          << distance << " rad; joint 2 offset q_d - q = " << small_goal[1] - plant.q[1] << " rad");
  CHECK(distance < 1e-6);
  // The offset is really there: 25 N m against 600 N m/rad.
  CHECK(plant.q[1] - small_goal[1] == doctest::Approx(25.0 / 600.0).epsilon(1e-4));
}

TEST_CASE("closed loop: BPC with rate limit oscillates on large goal steps unless the goal is filtered") {
  auto gains = maif::kernel::libfranka_joint_impedance<double>();
  // 0.5 rad on joint 1 (0.8 kg m^2) and 0.4 rad on joint 4 (0.5 kg m^2): the rate limit lags the
  // damping term and the joints fall into a limit cycle instead of settling.
  DecoupledJoints unfiltered_plant;
  const double unfiltered = bpc_distance_from_equilibrium(gains, kGoal, 10000, unfiltered_plant);
  gains.goal_time_constant = 0.1;
  DecoupledJoints filtered_plant;
  const double filtered = bpc_distance_from_equilibrium(gains, kGoal, 10000, filtered_plant);
  MESSAGE("BPC, 0.2-0.6 rad steps, last second of 10 s: max |q - (q_d - L/K)| = "
          << unfiltered << " rad unfiltered, " << filtered << " rad with a 0.1 s goal filter");
  CHECK(unfiltered > 0.3);
  CHECK(filtered < 1e-6);
}

TEST_CASE("closed loop: float and double PAIF agree along 2 s of the loop") {
  const maif::kernel::Paif<double, 7> paif_d(maif::kernel::PaifParameters<double, 7>{}, panda_joint_limits<double>());
  const maif::kernel::Paif<float, 7> paif_f(maif::kernel::PaifParameters<float, 7>{}, panda_joint_limits<float>());
  maif::kernel::PaifState<double, 7> state_d;
  maif::kernel::PaifState<float, 7> state_f;
  DecoupledJoints plant_d;
  DecoupledJoints plant_f;
  paif_d.reset(state_d, plant_d.sensors<double>());
  paif_f.reset(state_f, plant_f.sensors<float>());
  double max_q_diff = 0.0;
  double max_tau_diff = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const auto out_d = paif_d.step(state_d, plant_d.sensors<double>(), kGoal);
    JointVector<float, 7> goal_f{};
    for (std::size_t i = 0; i < 7; ++i) goal_f[i] = static_cast<float>(kGoal[i]);
    const auto out_f = paif_f.step(state_f, plant_f.sensors<float>(), goal_f);
    JointVector<double, 7> tau_f{};
    for (std::size_t i = 0; i < 7; ++i) tau_f[i] = out_f.torque[i];
    plant_d.advance(out_d.torque);
    plant_f.advance(tau_f);
    max_q_diff = std::max(max_q_diff, max_abs_diff(plant_d.q, plant_f.q));
    max_tau_diff = std::max(max_tau_diff, max_abs_diff(out_d.torque, tau_f));
  }
  MESSAGE("float vs double PAIF over 2 s: max |dq| = " << max_q_diff << " rad, max |dtau| = " << max_tau_diff
                                                       << " N m");
  CHECK(max_q_diff < 1e-4);
  CHECK(max_tau_diff < 1e-2);
}

TEST_CASE("closed loop: float and double BPC agree along 2 s of the loop") {
  const maif::kernel::Bpc<double, 7> bpc_d(maif::kernel::libfranka_joint_impedance<double>(),
                                           panda_joint_limits<double>());
  const maif::kernel::Bpc<float, 7> bpc_f(maif::kernel::libfranka_joint_impedance<float>(), panda_joint_limits<float>());
  maif::kernel::BpcState<double, 7> state_d;
  maif::kernel::BpcState<float, 7> state_f;
  DecoupledJoints plant_d;
  DecoupledJoints plant_f;
  bpc_d.reset(state_d, plant_d.sensors<double>());
  bpc_f.reset(state_f, plant_f.sensors<float>());
  JointVector<float, 7> goal_f{};
  for (std::size_t i = 0; i < 7; ++i) goal_f[i] = static_cast<float>(kGoal[i]);
  double max_q_diff = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const auto out_d = bpc_d.step(state_d, plant_d.sensors<double>(), kGoal);
    const auto out_f = bpc_f.step(state_f, plant_f.sensors<float>(), goal_f);
    JointVector<double, 7> tau_f{};
    for (std::size_t i = 0; i < 7; ++i) tau_f[i] = out_f.torque[i];
    plant_d.advance(out_d.torque);
    plant_f.advance(tau_f);
    max_q_diff = std::max(max_q_diff, max_abs_diff(plant_d.q, plant_f.q));
  }
  MESSAGE("float vs double BPC over 2 s: max |dq| = " << max_q_diff << " rad");
  CHECK(max_q_diff < 1e-4);
}

TEST_CASE("closed loop: PAIF's speed is set by its attractor mu' = mu_d - mu (unit rate), not by its gains") {
  // The dynamics prior e_mu = mu' + mu - mu_d says the joints should approach the goal as exp(-t):
  // one e-fold per second, whatever k_a and k_mu are. This is why PAIF needs about ln(e0 / e_final)
  // seconds per goal (the paper found it much slower than BPC).
  auto decay_rate = [](double k_a, double k_mu) {
    maif::kernel::PaifParameters<double, 7> p;
    p.k_a = k_a;
    p.k_mu = k_mu;
    const maif::kernel::Paif<double, 7> paif(p, panda_joint_limits<double>());
    maif::kernel::PaifState<double, 7> state;
    DecoupledJoints plant;
    paif.reset(state, plant.sensors<double>());
    JointVector<double, 7> at2{};
    for (int k = 1; k <= 4000; ++k) {
      plant.advance(paif.step(state, plant.sensors<double>(), kGoal).torque);
      if (k == 2000) at2 = plant.q;
    }
    double slowest = 1e9;
    double fastest = 0.0;
    for (std::size_t i = 0; i < 7; ++i) {
      const double rate = std::log(std::abs(at2[i] - kGoal[i]) / std::abs(plant.q[i] - kGoal[i])) / 2.0;
      slowest = std::min(slowest, rate);
      fastest = std::max(fastest, rate);
    }
    return std::pair{slowest, fastest};
  };
  for (const auto& [k_a, k_mu] : {std::pair{700.0, 11.67}, std::pair{2000.0, 11.67}, std::pair{700.0, 30.0}}) {
    const auto [slowest, fastest] = decay_rate(k_a, k_mu);
    MESSAGE("PAIF k_a " << k_a << ", k_mu " << k_mu << ": joint error decay rate between 2 s and 4 s "
                        << slowest << " .. " << fastest << " 1/s");
    CHECK(slowest > 0.9);
    CHECK(fastest < 1.3);
  }
}
