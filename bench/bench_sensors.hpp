#pragma once
// The bench plant (decoupled_joints.hpp) read as the kernel's float sensors, and the goal in force at
// step k as a kernel vector: what every timed controller is fed.
#include <cstddef>

#include "decoupled_joints.hpp"
#include "maif/kernel/joint_types.hpp"

namespace maif::bench {

inline kernel::JointSensors<float, 7> sensors_of(const DecoupledJoints& p) {
  kernel::JointSensors<float, 7> s{};
  for (std::size_t i = 0; i < 7; ++i) {
    s.q[i] = static_cast<float>(p.q[i]);
    s.qdot[i] = static_cast<float>(p.qdot[i]);
  }
  return s;
}

inline kernel::JointVector<float, 7> goal_at(int k) {
  const auto& g = bench_goal(k);
  kernel::JointVector<float, 7> r{};
  for (std::size_t i = 0; i < 7; ++i) r[i] = static_cast<float>(g[i]);
  return r;
}

}  // namespace maif::bench
