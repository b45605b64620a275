// Physics of the ODE plant: holding under gravity compensation, energy conservation, agreement of the
// simulated bodies with the kinematic model.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "maif/plant/gaussian_noise.hpp"
#include "maif/plant/rigid_body_model.hpp"
#include "plant_test_helpers.hpp"

using namespace maif;
using maif::test::vec;

TEST_CASE("zero torque with gravity compensation holds the arm: drift < 1e-3 rad over 5 s") {
  plant::PlantConfig cfg;  // Earth gravity, compensation on, URDF damping
  plant::Plant p(test::panda(), cfg);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (const Eigen::VectorXd& q0 : {test::home(), test::ready(), test::goal1(), test::goal2(), test::goal3(),
                                    vec({0.8, -1.2, 0.4, -1.5, -0.9, 0.5, 1.2})}) {
    p.reset(q0);
    double drift = 0.0;
    for (int k = 0; k < 5000; ++k) {
      p.step(zero);
      drift = std::max(drift, (p.state().q - q0).cwiseAbs().maxCoeff());
    }
    CAPTURE(q0.transpose());
    CHECK(drift < 1e-3);
  }
}

TEST_CASE("without compensation or damping the mechanical energy drifts < 2% of the peak kinetic energy in 2 s") {
  plant::PlantConfig cfg;
  cfg.gravity_compensation = false;
  cfg.damping = Eigen::VectorXd::Zero(7);
  cfg.joint_limits = false;  // stops are inelastic contacts: keep the swing free
  plant::Plant p(test::panda(), cfg);
  for (const Eigen::VectorXd& q0 : {test::goal2(), vec({0.3, 0.6, -0.4, -1.2, 0.8, 1.0, 0.2})}) {
    p.reset(q0);
    const double e0 = p.kinetic_energy() + p.potential_energy();
    double peak_kinetic = 0.0, worst = 0.0;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
    for (int k = 0; k < 2000; ++k) {
      p.step(zero);
      peak_kinetic = std::max(peak_kinetic, p.kinetic_energy());
      worst = std::max(worst, std::abs(p.kinetic_energy() + p.potential_energy() - e0));
    }
    CAPTURE(peak_kinetic);
    CAPTURE(worst);
    CHECK(peak_kinetic > 1.0);  // the arm really swung
    CHECK(worst < 0.02 * peak_kinetic);
  }
}

TEST_CASE("ODE link and flange positions agree with the model's FK within 1 mm over 100 random poses") {
  plant::PlantConfig cfg;
  cfg.gravity_compensation = false;
  plant::Plant p(test::panda(), cfg);
  const plant::RigidBodyModel model(test::panda());
  plant::GaussianNoise rng(42);
  std::vector<Eigen::Isometry3d> fk;
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd q0(7), tau(7);
    for (int i = 0; i < 7; ++i) {
      const auto& j = test::panda().joints[i];
      const double margin = 0.2 * (j.upper - j.lower);
      q0(i) = j.lower + margin + (j.upper - j.lower - 2 * margin) * rng.uniform01();
      tau(i) = (rng.uniform01() - 0.5) * 0.5 * j.effort;
    }
    p.reset(q0);
    for (int k = 0; k < 50; ++k) p.step(tau);  // 50 ms of motion, so the check is not just the reset pose
    model.link_poses(p.state().q, fk);
    for (int i = 0; i <= 7; ++i) worst = std::max(worst, (fk[i].translation() - p.link_poses()[i].translation()).norm());
    worst = std::max(worst, (model.flange_pose(p.state().q).translation() - p.flange_pose().translation()).norm());
  }
  CAPTURE(worst);
  CHECK(worst < 1e-3);
}

TEST_CASE("stronger gravity pulls the arm down; the Earth compensation no longer holds it") {
  plant::PlantConfig cfg;
  cfg.gravity = Eigen::Vector3d(0, 0, -24.79);  // Jupiter, as in the paper
  plant::Plant p(test::panda(), cfg);
  p.reset(test::goal2());
  for (int k = 0; k < 500; ++k) p.step(Eigen::VectorXd::Zero(7));
  CHECK((p.state().q - test::goal2()).cwiseAbs().maxCoeff() > 0.05);
}

TEST_CASE("hard joint limits stop the arm at the URDF limits") {
  plant::PlantConfig cfg;
  cfg.torque_rate_limit = false;
  plant::Plant p(test::panda(), cfg);
  p.reset(test::home());
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
  tau(3) = 20.0;   // pushes joint 4 further into its upper limit (-0.0698)
  tau(0) = -30.0;  // drives joint 1 towards its lower limit (-2.8973)
  double q4_max = -10, q1_min = 10;
  for (int k = 0; k < 4000; ++k) {
    p.step(tau);
    q4_max = std::max(q4_max, p.state().q(3));
    q1_min = std::min(q1_min, p.state().q(0));
  }
  CHECK(q4_max < -0.0698 + 0.01);
  CHECK(q1_min > -2.8973 - 0.02);
  CHECK(q1_min < -2.8973 + 0.05);  // it got there
}

namespace {
// The joint torque that holds a point mass `mass_kg` at `offset_m` beyond the flange (flange z) under
// Earth gravity: the gradient of its potential m g z(q), by central differences of the model's FK.
Eigen::VectorXd payload_holding_torque(const plant::RigidBodyModel& model, const Eigen::VectorXd& q, double mass_kg,
                                       double offset_m) {
  const auto height = [&](const Eigen::VectorXd& x) { return (model.flange_pose(x) * Eigen::Vector3d(0, 0, offset_m)).z(); };
  Eigen::VectorXd tau(q.size());
  const double h = 1e-6;
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    Eigen::VectorXd up = q, down = q;
    up(j) += h;
    down(j) -= h;
    tau(j) = mass_kg * 9.81 * (height(up) - height(down)) / (2 * h);
  }
  return tau;
}
}  // namespace

TEST_CASE("a 2 kg payload welded at the flange: its gravity torque holds the arm, without it the arm sags") {
  plant::PlantConfig cfg;  // Earth gravity, the robot's compensation knows nothing of the payload
  cfg.torque_rate_limit = false;  // the holding torque acts at once, as the payload's weight does
  const plant::RigidBodyModel model(test::panda());
  for (const Eigen::VectorXd& q0 : {test::goal1(), test::goal3(), vec({0.8, -1.2, 0.4, -1.5, -0.9, 0.5, 1.2})}) {
    CAPTURE(q0.transpose());
    plant::Plant p(test::panda(), cfg);
    p.reset(q0);
    CHECK_FALSE(p.has_payload());
    p.attach_payload(2.0);
    CHECK(p.has_payload());
    CHECK_THROWS_AS(p.attach_payload(1.0), std::logic_error);
    double held = 0.0;
    for (int k = 0; k < 2000; ++k) {  // the user torque adds exactly the payload's holding torque
      p.step(payload_holding_torque(model, p.state().q, 2.0, 0.1034));
      held = std::max(held, (p.state().q - q0).cwiseAbs().maxCoeff());
    }
    CHECK(held < 1e-3);  // the same bound as the arm alone under compensation
    p.reset(q0);
    CHECK_FALSE(p.has_payload());  // reset() removes it
    p.attach_payload(2.0);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
    for (int k = 0; k < 200; ++k) p.step(zero);
    CHECK((p.state().q - q0).cwiseAbs().maxCoeff() > 1e-2);  // unmodelled: 0.2 s and it has fallen > 0.01 rad
  }
}

TEST_CASE("with a payload attached mid-swing the mechanical energy still drifts < 2% of the peak kinetic energy") {
  plant::PlantConfig cfg;
  cfg.gravity_compensation = false;
  cfg.damping = Eigen::VectorXd::Zero(7);
  cfg.joint_limits = false;
  plant::Plant p(test::panda(), cfg);
  p.reset(vec({0.3, 0.6, -0.4, -1.2, 0.8, 1.0, 0.2}));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 300; ++k) p.step(zero);
  const double before = p.kinetic_energy() + p.potential_energy();
  p.attach_payload(2.0);
  // Welding a resting mass to a moving link at the link's own point velocity adds its kinetic and
  // potential energy; from then on the sum is conserved.
  const double e0 = p.kinetic_energy() + p.potential_energy();
  CHECK(e0 != doctest::Approx(before));
  double peak_kinetic = 0.0, worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    p.step(zero);
    peak_kinetic = std::max(peak_kinetic, p.kinetic_energy());
    worst = std::max(worst, std::abs(p.kinetic_energy() + p.potential_energy() - e0));
  }
  CAPTURE(peak_kinetic);
  CAPTURE(worst);
  CHECK(peak_kinetic > 1.0);
  CHECK(worst < 0.02 * peak_kinetic);
}

TEST_CASE("attach_payload refuses a non-positive or non-finite mass and a non-finite offset") {
  plant::Plant p(test::panda(), plant::PlantConfig{});
  p.reset(test::home());
  CHECK_THROWS_AS(p.attach_payload(0.0), std::invalid_argument);
  CHECK_THROWS_AS(p.attach_payload(-1.0), std::invalid_argument);
  CHECK_THROWS_AS(p.attach_payload(std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(p.attach_payload(1.0, std::numeric_limits<double>::infinity()), std::invalid_argument);
  CHECK_FALSE(p.has_payload());
}
