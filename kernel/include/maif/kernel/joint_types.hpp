#pragma once
// Joint-space value types shared by every controller kernel: a fixed-size joint vector, the sensor
// sample a controller reads each control step, and the two helpers the kernels need on them.
// Scalar-generic (T may be float, double or a fixed-point type), no heap, standard library only.
#include "maif/kernel/build_checks.hpp"

#include <array>
#include <cmath>
#include <cstddef>

namespace maif::kernel {

// One value per joint (angles in rad, velocities in rad/s, torques in N m, depending on use).
template <class T, std::size_t N>
using JointVector = std::array<T, N>;

// What a joint-space controller reads from the robot each control step.
template <class T, std::size_t N>
struct JointSensors {
  JointVector<T, N> q{};     // measured joint angles, rad
  JointVector<T, N> qdot{};  // measured joint velocities, rad/s
};

// A joint vector with every entry equal to `value`.
template <class T, std::size_t N>
constexpr JointVector<T, N> filled(T value) {
  JointVector<T, N> v{};
  for (T& x : v) x = value;
  return v;
}

// True when no entry is NaN or +-Inf. `isfinite` is found by argument-dependent lookup for a custom
// scalar type, and is std::isfinite for float and double.
template <class T, std::size_t N>
bool all_finite(const JointVector<T, N>& v) {
  using std::isfinite;
  for (const T& x : v) {
    if (!isfinite(x)) return false;
  }
  return true;
}

template <class T, std::size_t N>
bool all_finite(const JointSensors<T, N>& s) {
  return all_finite(s.q) && all_finite(s.qdot);
}

}  // namespace maif::kernel
