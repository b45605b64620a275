#pragma once
// What the golden recorders (golden_record.cpp, golden_fixed_record.cpp, golden_maif_fixed_record.cpp)
// share: the seeded random stream, the stand-in plant their controllers close the loop around, and the
// synthetic camera frames of the MAIF traces. Host only.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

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

// The plant's joints as a sensor reads them, with seeded noise (+-1e-4 rad, +-1e-3 rad/s, uniform),
// into q[7] and qdot[7] of any scalar that converts from double (float, the Q formats).
template <class T>
void read_noisy(const Joints& plant, Rng& rng, T* q, T* qdot) {
  for (std::size_t i = 0; i < 7; ++i) {
    q[i] = T(plant.q[i] + rng.symmetric(1e-4));
    qdot[i] = T(plant.qdot[i] + rng.symmetric(1e-3));
  }
}

// A synthetic frame in [0, 1]: a bright blob whose place follows joints 1 and 2, on a dim background,
// with seeded pixel noise.
inline void render_blob(const std::array<double, 7>& q, std::uint32_t h, std::uint32_t w, Rng& rng,
                        std::vector<float>& image) {
  const double cx = 0.5 + 0.3 * std::sin(q[0]), cy = 0.5 + 0.3 * std::sin(q[1] + 0.3), r = 0.12;
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const double dx = (x + 0.5) / w - cx, dy = (y + 0.5) / h - cy;
      double v = 0.1 + 0.8 * std::exp(-(dx * dx + dy * dy) / (2 * r * r)) + rng.symmetric(0.01);
      image[std::size_t(y) * w + x] = static_cast<float>(v < 0 ? 0 : v > 1 ? 1 : v);
    }
}

}  // namespace maif::golden
