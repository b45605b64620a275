#pragma once
#include <Eigen/Core>
#include <initializer_list>

#include "maif/plant/arm_description.hpp"
#include "maif/plant/plant.hpp"

namespace maif::test {

inline Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

// Poses used across the plant tests: the paper's home (joint 4 at its upper limit) and goals, and ready.
inline Eigen::VectorXd home() { return vec({0, 0, 0, -0.0698, 0, 0, 0}); }
inline Eigen::VectorXd ready() { return vec({0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398}); }
inline Eigen::VectorXd goal1() { return vec({1.0, 0.5, 0.0, -2.0, 0.0, 2.5, 0.0}); }
inline Eigen::VectorXd goal2() { return vec({0.0, 0.2, 0.0, -1.0, 0.0, 1.2, 0.9}); }
inline Eigen::VectorXd goal3() { return vec({-1.0, 0.5, 0.0, -1.2, 0.0, 1.6, 0.0}); }

inline const plant::ArmDescription& panda() {
  static const plant::ArmDescription arm = plant::load_shipped_arm();
  return arm;
}

}  // namespace maif::test
