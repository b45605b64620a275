// Robot-side behaviour of the plant (limits, sensors, determinism, no allocation) and a PD law.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "allocation_counter.hpp"
#include "plant_test_helpers.hpp"

using namespace maif;
using maif::test::vec;

TEST_CASE("a test-local PD law reaches a target pose; torque and rate limits are never exceeded") {
  plant::PlantConfig cfg;
  plant::Plant p(test::panda(), cfg);
  p.reset(test::home());
  const Eigen::VectorXd target = test::goal3();
  const Eigen::VectorXd kp = vec({400, 400, 400, 400, 100, 60, 20}), kd = vec({40, 40, 40, 40, 10, 6, 2});
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(7);
  double worst_rate = 0.0;
  bool within_tau_max = true;
  for (int k = 0; k < 4000; ++k) {
    const auto& s = p.sensors();
    const Eigen::VectorXd tau = (kp.array() * (target - s.q).array() - kd.array() * s.qdot.array()).matrix();
    p.step(tau);
    worst_rate = std::max(worst_rate, (p.state().tau_command - prev).cwiseAbs().maxCoeff() / 1e-3);
    prev = p.state().tau_command;
    for (int i = 0; i < 7; ++i) within_tau_max &= std::abs(p.state().tau_motor(i)) <= test::panda().joints[i].effort;
  }
  CHECK((p.state().q - target).cwiseAbs().maxCoeff() < 0.01);
  CHECK(worst_rate <= 1000.0 * (1 + 1e-9));
  CHECK(within_tau_max);
}

TEST_CASE("motor torque saturates at tau_max and the command is rate-limited at 1000 N m/s") {
  plant::PlantConfig cfg;
  plant::Plant p(test::panda(), cfg);
  p.reset(test::goal2());
  const Eigen::VectorXd huge = Eigen::VectorXd::Constant(7, 500.0);
  p.step(huge);
  CHECK(p.state().tau_command.maxCoeff() == doctest::Approx(1.0));  // 1000 N m/s * 1 ms
  for (int k = 0; k < 200; ++k) p.step(huge);
  for (int i = 0; i < 7; ++i) CHECK(std::abs(p.state().tau_motor(i)) <= test::panda().joints[i].effort);
  CHECK(p.state().tau_motor(0) == doctest::Approx(87.0).epsilon(1e-3));  // g_comp moves within the period
  CHECK(p.state().tau_motor(6) == doctest::Approx(12.0).epsilon(1e-3));
}

TEST_CASE("non-finite torque commands are replaced by zero and counted") {
  plant::Plant p(test::panda(), plant::PlantConfig{});
  p.reset(test::ready());
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  tau(2) = std::numeric_limits<double>::quiet_NaN();
  p.step(tau);
  CHECK(p.state().nonfinite_commands == 1);
  CHECK(p.state().tau_command.allFinite());
  CHECK(p.state().q.allFinite());
}

TEST_CASE("same seed gives identical trajectories, another seed other noise") {
  auto run = [](std::uint64_t seed) {
    plant::PlantConfig cfg;
    cfg.seed = seed;
    cfg.noise_q_var = Eigen::VectorXd::Constant(7, 1e-4);
    cfg.noise_qdot_var = Eigen::VectorXd::Constant(7, 1e-3);
    cfg.sigmoid_friction = true;
    plant::Plant p(test::panda(), cfg);
    p.reset(test::goal1());
    std::vector<double> trace;
    for (int k = 0; k < 300; ++k) {
      Eigen::VectorXd tau = -5.0 * p.sensors().qdot;
      p.step(tau);
      for (int i = 0; i < 7; ++i) trace.push_back(p.sensors().q(i));
    }
    return trace;
  };
  const auto a = run(7), b = run(7), c = run(8);
  CHECK(a == b);  // bit-identical
  CHECK(a != c);
}

TEST_CASE("sensor noise has the configured variance") {
  plant::PlantConfig cfg;
  cfg.noise_q_var = Eigen::VectorXd::Constant(7, 0.5);  // the paper's proprioceptive noise variance
  plant::Plant p(test::panda(), cfg);
  p.reset(test::ready());
  double sum = 0, sum2 = 0;
  int count = 0;
  for (int k = 0; k < 2000; ++k) {
    p.step(Eigen::VectorXd::Zero(7));
    for (int i = 0; i < 7; ++i) {
      const double e = p.sensors().q(i) - p.state().q(i);
      sum += e;
      sum2 += e * e;
      ++count;
    }
  }
  CHECK(std::abs(sum / count) < 0.02);
  CHECK(sum2 / count == doctest::Approx(0.5).epsilon(0.05));
}

TEST_CASE("an encoder bias offsets the measured angles only; the arm and its links stay where they are") {
  plant::PlantConfig biased;
  biased.q_bias = vec({0.1, 0.0, -0.1, 0.0, 0.0, 0.0, 0.0});
  plant::Plant with_bias(test::panda(), biased), without(test::panda(), plant::PlantConfig{});
  with_bias.reset(test::goal2());
  without.reset(test::goal2());
  const Eigen::VectorXd tau = vec({1.0, -2.0, 0.5, 1.0, 0.2, -0.1, 0.05});
  for (int k = 0; k < 200; ++k) {
    with_bias.step(tau);
    without.step(tau);
  }
  // Same physics bit for bit (the bias never enters the dynamics), measured q offset by exactly the bias.
  CHECK(with_bias.state().q == without.state().q);
  CHECK(with_bias.flange_pose().translation() == without.flange_pose().translation());
  CHECK((with_bias.sensors().q - without.sensors().q - biased.q_bias).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(with_bias.sensors().qdot == without.sensors().qdot);
  plant::PlantConfig bad;
  bad.q_bias = vec({0, 0, std::numeric_limits<double>::quiet_NaN(), 0, 0, 0, 0});
  CHECK_THROWS_WITH_AS(plant::Plant(test::panda(), bad), "plant: encoder bias must be finite", std::invalid_argument);
}

TEST_CASE("the qddot estimate follows a constant acceleration") {
  plant::PlantConfig cfg;
  cfg.gravity_compensation = true;
  cfg.damping = Eigen::VectorXd::Zero(7);
  cfg.torque_rate_limit = false;
  plant::Plant p(test::panda(), cfg);
  p.reset(test::ready());
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  tau(0) = 2.0;  // joint 1 about the vertical axis: roughly constant inertia over 0.2 s
  for (int k = 0; k < 200; ++k) p.step(tau);
  const double expected = (p.sensors().qdot(0)) / 0.2;
  CHECK(p.sensors().qddot(0) == doctest::Approx(expected).epsilon(0.1));
}

TEST_CASE("step() does not allocate") {
  plant::PlantConfig cfg;
  cfg.sigmoid_friction = true;
  cfg.noise_q_var = Eigen::VectorXd::Constant(7, 1e-4);
  plant::Plant p(test::panda(), cfg);
  p.reset(test::goal1());
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(7, 0.5);
  for (int k = 0; k < 10; ++k) p.step(tau);  // warm-up: ODE sizes its step arena
  test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) p.step(tau);
  CHECK(counter.count() == 0);
}

TEST_CASE("bad q0 is rejected with a clear message") {
  plant::Plant p(test::panda(), plant::PlantConfig{});
  CHECK_THROWS_WITH_AS(p.reset(Eigen::VectorXd::Zero(6)), doctest::Contains("6 values"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(p.reset(Eigen::VectorXd::Zero(7)), doctest::Contains("outside the joint limits"),
                       std::invalid_argument);  // q4 = 0 is beyond joint 4's upper limit -0.0698
  Eigen::VectorXd nan = test::home();
  nan(1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH_AS(p.reset(nan), doctest::Contains("not finite"), std::invalid_argument);
}
