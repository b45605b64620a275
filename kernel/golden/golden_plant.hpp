#pragma once
// What the golden recorders (golden_record.cpp, golden_fixed_record.cpp) share: the seeded random
// stream and the stand-in plant their controllers close the loop around. Host only.
#include <array>
#include <cstddef>
#include <cstdint>

#include "splitmix64.hpp"

namespace maif::golden {

// The stand-in plant: joint i is an inertia under torque - load - damping * qdot, semi-implicit Euler
// at dt / 10 (the loads are of the order of the Panda's gravity torques, below tau_max).
struct Joints {
  static constexpr std::array<double, 7> inertia = {0.8, 0.8, 0.5, 0.5, 0.1, 0.1, 0.05};
  static constexpr std::array<double, 7> load = {10.0, -25.0, 4.0, 15.0, -2.0, 1.5, 0.5};
  std::array<double, 7> q{0.0, -0.3, 0.0, -2.0, 0.0, 1.9, 0.8}, qdot{};
  template <class Torque>
  void advance(const Torque* tau, double dt) {
    const double h = dt / 10;
    for (int s = 0; s < 10; ++s)
      for (std::size_t i = 0; i < 7; ++i) {
        qdot[i] += h * (double(tau[i]) - load[i] - 1.0 * qdot[i]) / inertia[i];
        q[i] += h * qdot[i];
      }
  }
};

}  // namespace maif::golden
