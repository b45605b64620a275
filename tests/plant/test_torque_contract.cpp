// The plant's torque contract on every step, whatever it is fed: the command (gravity excluded) and
// the motor torque are finite, within tau_max, and change by at most dtau_max * period per step; the
// plant state counts which stage acted. Seeded random commands (normal, huge, NaN, +-Inf, denormals,
// bang-bang, wrong-sized), Earth and Jupiter gravity (the robot's compensation assumes Earth), random
// starting poses near the joint limits.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "plant_test_helpers.hpp"

using namespace maif;

namespace {

struct Contract {
  double worst_command_step = 0, worst_motor_step = 0;  // [N m] per period
  double worst_command_ratio = 0, worst_motor_ratio = 0;  // |tau| / tau_max
  bool finite = true;
};

// One random command per step, of a kind drawn for a segment of 1 to 200 steps (long enough for a
// sustained huge command to drive the torque from -tau_max to +tau_max at the rate limit).
Eigen::VectorXd random_command(std::mt19937_64& rng, const plant::Plant& p, int k, double& kind, int& segment_end) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = p.dof();
  Eigen::VectorXd tau(n);
  if (k >= segment_end) {
    kind = u(rng);
    segment_end = k + 1 + static_cast<int>(200 * u(rng));
  }
  for (int i = 0; i < n; ++i) {
    const double effort = p.arm().joints[i].effort;
    if (kind < 0.4) tau(i) = 0.5 * effort * normal(rng);
    else if (kind < 0.55) tau(i) = (k / 180) % 2 ? 1e30 : -1e30;  // bang-bang far beyond tau_max
    else if (kind < 0.65) tau(i) = std::numeric_limits<double>::quiet_NaN();
    else if (kind < 0.72) tau(i) = (i % 2 ? 1 : -1) * std::numeric_limits<double>::infinity();
    else if (kind < 0.8) tau(i) = std::numeric_limits<double>::denorm_min() * (i + 1);
    else if (kind < 0.9) tau(i) = 3.0 * effort * (u(rng) < 0.5 ? -1 : 1);
    else tau(i) = -5.0 * p.sensors().qdot(i) + 0.1 * effort * normal(rng);
  }
  if (u(rng) < 0.02) return Eigen::VectorXd::Zero(n + 1);  // wrong size: counted as non-finite
  return tau;
}

Contract run(const plant::PlantConfig& cfg, std::uint64_t seed, int steps, std::int64_t* nonfinite = nullptr) {
  const plant::ArmDescription& arm = test::panda();
  plant::Plant p(arm, cfg);
  std::mt19937_64 rng(seed);
  // A start near the joint limits: each joint within 5 % of its range from one of its ends.
  Eigen::VectorXd q0(arm.dof());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < arm.dof(); ++i) {
    const double lo = arm.joints[i].lower, hi = arm.joints[i].upper, margin = 0.05 * (hi - lo) * u(rng);
    q0(i) = u(rng) < 0.5 ? lo + margin : hi - margin;
  }
  p.reset(q0);
  const double max_step = cfg.dtau_max * cfg.control_period_s * (1 + 1e-12);
  Contract c;
  Eigen::VectorXd prev_command = p.state().tau_command, prev_motor = p.state().tau_motor;
  double kind = 0;
  int segment_end = 0;
  for (int k = 0; k < steps; ++k) {
    p.step(random_command(rng, p, k, kind, segment_end));
    const auto& s = p.state();
    c.finite &= s.tau_command.allFinite() && s.tau_motor.allFinite() && s.q.allFinite() && s.qdot.allFinite();
    for (int i = 0; i < arm.dof(); ++i) {
      const double effort = arm.joints[i].effort;
      c.worst_command_ratio = std::max(c.worst_command_ratio, std::abs(s.tau_command(i)) / effort);
      c.worst_motor_ratio = std::max(c.worst_motor_ratio, std::abs(s.tau_motor(i)) / effort);
    }
    c.worst_command_step = std::max(c.worst_command_step, (s.tau_command - prev_command).cwiseAbs().maxCoeff());
    c.worst_motor_step = std::max(c.worst_motor_step, (s.tau_motor - prev_motor).cwiseAbs().maxCoeff());
    prev_command = s.tau_command;
    prev_motor = s.tau_motor;
    REQUIRE(c.finite);
    REQUIRE(c.worst_command_step <= max_step);
    REQUIRE(c.worst_motor_step <= max_step);
    REQUIRE(c.worst_command_ratio <= 1.0);
    REQUIRE(c.worst_motor_ratio <= 1.0);
  }
  if (nonfinite) *nonfinite = p.state().nonfinite_commands;
  return c;
}

}  // namespace

TEST_CASE("torque contract: random commands from poses near the limits, Earth and Jupiter gravity") {
  for (const double g : {9.81, 24.79}) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      CAPTURE(g);
      CAPTURE(seed);
      plant::PlantConfig cfg;
      cfg.gravity = Eigen::Vector3d(0, 0, -g);
      cfg.sigmoid_friction = seed % 2 == 0;
      std::int64_t nonfinite = 0;
      const Contract c = run(cfg, seed, 3000, &nonfinite);
      CHECK(c.finite);
      // The limits are reached, not just respected: the random commands drive every stage to its bound.
      CHECK(c.worst_command_step == doctest::Approx(1.0));
      CHECK(c.worst_motor_step == doctest::Approx(1.0));
      CHECK(c.worst_motor_ratio == doctest::Approx(1.0));
      CHECK(nonfinite > 0);
    }
  }
}

TEST_CASE("torque contract: the plant counts which limit acted") {
  plant::PlantConfig cfg;
  plant::Plant p(test::panda(), cfg);
  p.reset(test::ready());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 10; ++k) p.step(zero);
  CHECK(p.state().command_rate_limited == 0);  // holding still under gravity compensation: no limit acts
  CHECK(p.state().command_saturated == 0);
  CHECK(p.state().motor_rate_limited == 0);
  CHECK(p.state().motor_saturated == 0);
  // A huge constant command: the command slews at the rate limit for 87 steps (joint 1 to 87 N m),
  // then saturates; the motor torque saturates on the joints whose gravity load adds to the command.
  const Eigen::VectorXd huge = Eigen::VectorXd::Constant(7, 1e6);
  for (int k = 0; k < 200; ++k) p.step(huge);
  CHECK(p.state().command_rate_limited == 200);
  CHECK(p.state().command_saturated > 0);
  CHECK(p.state().motor_saturated > 0);
  for (int i = 0; i < 7; ++i) CHECK(p.state().tau_command(i) == doctest::Approx(test::panda().joints[i].effort));
  p.step(Eigen::VectorXd::Constant(7, std::numeric_limits<double>::quiet_NaN()));
  CHECK(p.state().nonfinite_commands == 1);
  // After reset() the counters start again and the motor holds the arm against gravity.
  p.reset(test::ready());
  CHECK(p.state().command_rate_limited == 0);
  CHECK(p.state().motor_saturated == 0);
  CHECK(p.state().tau_motor.norm() > 1.0);
}

TEST_CASE("torque contract: the motor torque's own rate limit acts when gravity compensation moves with the command") {
  // Joint 2 swung by a command at the rate limit: the gravity compensation changes with the pose in the
  // same direction, so command + g_comp would move faster than 1000 N m/s; the motor stage holds it.
  plant::PlantConfig cfg;
  plant::Plant p(test::panda(), cfg);
  p.reset(test::vec({0, -1.0, 0, -1.5, 0, 1.5, 0}));
  Eigen::VectorXd prev = p.state().tau_motor;
  double worst = 0;
  for (int k = 0; k < 600; ++k) {
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
    tau(1) = (k / 150) % 2 ? -80.0 : 80.0;
    p.step(tau);
    worst = std::max(worst, (p.state().tau_motor - prev).cwiseAbs().maxCoeff());
    prev = p.state().tau_motor;
  }
  CHECK(worst <= 1.0 + 1e-12);
  CHECK(p.state().motor_rate_limited > 0);
}
