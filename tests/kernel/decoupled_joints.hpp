#pragma once
// The test-local plant the kernel's closed-loop tests run against (test_closed_loop.cpp, the
// fixed-point tests): seven decoupled joints, each a rigid inertia with viscous damping (Gazebo's URDF
// joint damping 1 N m s/rad) under a constant load that stands in for gravity, semi-implicit Euler.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "maif/kernel/joint_types.hpp"

namespace maif::test {

using maif::kernel::JointSensors;
using maif::kernel::JointVector;

inline constexpr double kControlDt = 0.001;
inline constexpr int kSubsteps = 10;  // semi-implicit Euler at 0.1 ms inside each control period

// Inertias of the order of the Panda's (smaller towards the wrist); loads of the order of its gravity
// torques, each below tau_max.
inline constexpr JointVector<double, 7> kInertia = {0.8, 0.8, 0.5, 0.5, 0.1, 0.1, 0.05};
inline constexpr JointVector<double, 7> kLoad = {10.0, -25.0, 4.0, 15.0, -2.0, 1.5, 0.5};
inline constexpr double kDamping = 1.0;

struct DecoupledJoints {
  JointVector<double, 7> q{};
  JointVector<double, 7> qdot{};

  void advance(const JointVector<double, 7>& tau) {
    const double h = kControlDt / kSubsteps;
    for (int s = 0; s < kSubsteps; ++s) {
      for (std::size_t i = 0; i < 7; ++i) {
        const double qddot = (tau[i] - kLoad[i] - kDamping * qdot[i]) / kInertia[i];
        qdot[i] += h * qddot;
        q[i] += h * qdot[i];
      }
    }
  }

  template <class T>
  JointSensors<T, 7> sensors() const {
    JointSensors<T, 7> s;
    for (std::size_t i = 0; i < 7; ++i) {
      s.q[i] = T(q[i]);
      s.qdot[i] = T(qdot[i]);
    }
    return s;
  }
};

// The largest per-joint difference of two joint vectors (torques, angles).
inline double max_abs_diff(const JointVector<double, 7>& a, const JointVector<double, 7>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < 7; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace maif::test
