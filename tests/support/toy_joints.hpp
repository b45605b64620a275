#pragma once
// The kernel tests' stand-in plant: seven decoupled joints, each a 0.5 kg m^2 inertia with viscous
// damping 2 N m s/rad under the controller's torque, explicit Euler at the 1 ms control period. Reads
// and writes any scalar that converts from and to double (float, double, the Q formats), so a float and
// a fixed-point controller can close the same loop.
#include <array>
#include <cstddef>

#include "maif/kernel/joint_types.hpp"

namespace maif::test {

struct ToyJoints {
  std::array<double, 7> q{}, qd{};

  template <class T>
  kernel::JointSensors<T, 7> sensors() const {
    kernel::JointSensors<T, 7> s{};
    for (std::size_t j = 0; j < 7; ++j) {
      s.q[j] = T(q[j]);
      s.qdot[j] = T(qd[j]);
    }
    return s;
  }

  // One 1 ms step under `torque`; returns the torque as doubles.
  template <class T>
  std::array<double, 7> advance(const kernel::JointVector<T, 7>& torque) {
    std::array<double, 7> tau{};
    for (std::size_t j = 0; j < 7; ++j) {
      tau[j] = double(torque[j]);
      qd[j] += 0.001 * (tau[j] - 2.0 * qd[j]) / 0.5;
      q[j] += 0.001 * qd[j];
    }
    return tau;
  }
};

}  // namespace maif::test
