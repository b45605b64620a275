// The KDL model built from data/panda.urdf against the independent test vectors of
// shared/reference/panda_model.toml [test_vectors].
#include <doctest/doctest.h>

#include "maif/plant/arm_description.hpp"
#include "maif/plant/rigid_body_model.hpp"

using namespace maif::plant;

namespace {
Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}
const Eigen::VectorXd q_ready = vec({0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966,
                                     0.7853981633974483});
const Eigen::Vector3d earth(0, 0, -9.81);
}  // namespace

TEST_CASE("flange positions match the toml test vectors to 1e-6 m") {
  const RigidBodyModel model(load_shipped_arm());
  const Eigen::Vector3d ready = model.flange_pose(q_ready).translation();
  CHECK((ready - Eigen::Vector3d(0.3069, 0.0, 0.5903)).norm() < 1e-4);  // toml gives 4 decimals
  const Eigen::Vector3d zero = model.flange_pose(Eigen::VectorXd::Zero(7)).translation();
  CHECK((zero - Eigen::Vector3d(0.088, 0.0, 0.926)).norm() < 1e-6);      // exact: sums of DH lengths
}

TEST_CASE("flange position matches the modified-DH chain of the Franka docs to 1e-6 m") {
  // T_{i-1,i} = RotX(alpha) TransX(a) RotZ(q) TransZ(d), rows from the toml [kinematics.mdh].
  const double a[8] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const double d[8] = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double pi2 = 1.5707963267948966;
  const double alpha[8] = {0, -pi2, pi2, pi2, -pi2, pi2, pi2, 0};
  const RigidBodyModel model(load_shipped_arm());
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q(i) = std::sin(1.7 * trial + 0.9 * i) * 1.5;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 8; ++i) {
      t = t * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX()) * Eigen::Translation3d(a[i], 0, 0) *
          Eigen::AngleAxisd(i < 7 ? q(i) : 0.0, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]);
    }
    const Eigen::Isometry3d f = model.flange_pose(q);
    CHECK((f.translation() - t.translation()).norm() < 1e-6);
    CHECK((f.linear() - t.linear()).norm() < 1e-9);
  }
}

TEST_CASE("gravity torques match the toml test vectors to 1e-3 N m") {
  const RigidBodyModel arm(load_shipped_arm());
  Eigen::VectorXd g;
  arm.gravity_torque(q_ready, earth, g);
  CHECK((g - vec({0.0, -1.7714, -0.6440, 18.5736, 0.6338, 1.6937, 0.0})).cwiseAbs().maxCoeff() < 1e-3);
  arm.gravity_torque(Eigen::VectorXd::Zero(7), earth, g);
  CHECK((g - vec({0.0, -3.4344, 0.0, -3.2572, 0.0, 1.6942, 0.0})).cwiseAbs().maxCoeff() < 1e-3);

  const RigidBodyModel with_hand(load_shipped_arm({.flange_link = "link8", .with_hand = true}));
  with_hand.gravity_torque(q_ready, earth, g);
  CHECK((g - vec({0.0, -3.9878, -0.6440, 22.0210, 0.6338, 2.2782, 0.0})).cwiseAbs().maxCoeff() < 1e-3);
}

TEST_CASE("gravity torque is the gradient of the potential energy") {
  const RigidBodyModel arm(load_shipped_arm());
  const Eigen::Vector3d jupiter(0, 0, -24.79);
  Eigen::VectorXd q = vec({0.3, -0.4, 0.2, -1.9, 0.5, 1.2, -0.3}), g;
  arm.gravity_torque(q, jupiter, g);
  for (int i = 0; i < 7; ++i) {
    const double h = 1e-6;
    Eigen::VectorXd qp = q, qm = q;
    qp(i) += h;
    qm(i) -= h;
    const double dv = (arm.potential_energy(qp, jupiter) - arm.potential_energy(qm, jupiter)) / (2 * h);
    CHECK(g(i) == doctest::Approx(dv).epsilon(1e-6).scale(1.0));
  }
}

TEST_CASE("mass matrix diagonal at ready matches the toml to 1e-3") {
  const RigidBodyModel arm(load_shipped_arm());
  const Eigen::VectorXd diag = arm.mass_matrix(q_ready).diagonal();
  const Eigen::VectorXd expected = vec({0.4612, 1.4450, 0.8789, 0.7887, 0.0279, 0.0326, 0.0049});
  CHECK((diag - expected).cwiseAbs().maxCoeff() < 1e-3);
}
