#pragma once
// Shared fixtures of the camera tests: the Panda (with its hand, as the camera sees it), the paper's goal
// poses, seeded poses from the babbling ranges, and small image measurements.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "maif/plant/arm_description.hpp"
#include "maif/plant/rigid_body_model.hpp"

namespace maif::test {

inline const plant::ArmDescription& panda_with_hand() {
  static const plant::ArmDescription arm = [] {
    plant::ArmLoadOptions options;
    options.with_hand = true;
    return plant::load_shipped_arm(options);
  }();
  return arm;
}

inline Eigen::VectorXd joints(std::array<double, 7> q) { return Eigen::Map<const Eigen::VectorXd>(q.data(), 7); }

// Home (q4 at its upper limit) and the paper's three goals (maif-code-facts.md).
inline std::vector<Eigen::VectorXd> paper_poses() {
  return {joints({0, 0, 0, -0.0698, 0, 0, 0}), joints({1, 0.5, 0, -2, 0, 2.5, 0}),
          joints({0, 0.2, 0, -1, 0, 1.2, 0}), joints({-1, 0.5, 0, -1.2, 0, 1.6, 0})};
}

// The reach box (app/reach_tasks.cpp reach_box()): the shipped model's babbling ranges and the random
// goals' box, which the default camera view is framed for.
inline constexpr std::array<double, 7> reach_lower{-1.2, -0.2, -0.5, -2.3, -0.5, 0.0, -0.5};
inline constexpr std::array<double, 7> reach_upper{1.2, 0.6, 0.5, -0.0698, 0.5, 2.7, 1.2};

// Uniform draws from the reach box.
inline std::vector<Eigen::VectorXd> babbling_poses(int count, std::uint64_t seed) {
  const std::array<double, 7>& lower = reach_lower;
  const std::array<double, 7>& upper = reach_upper;
  std::mt19937_64 engine(seed);
  std::vector<Eigen::VectorXd> poses;
  for (int n = 0; n < count; ++n) {
    Eigen::VectorXd q(7);
    for (int j = 0; j < 7; ++j) q[j] = lower[j] + (upper[j] - lower[j]) * (double(engine() >> 11) * 0x1p-53);
    poses.push_back(q);
  }
  return poses;
}

// The 128 corners of the reach box: where the arm reaches furthest.
inline std::vector<Eigen::VectorXd> babbling_corners() {
  std::vector<Eigen::VectorXd> poses;
  for (int corner = 0; corner < 128; ++corner) {
    Eigen::VectorXd q(7);
    for (int j = 0; j < 7; ++j) q[j] = (corner >> j & 1) ? reach_upper[j] : reach_lower[j];
    poses.push_back(q);
  }
  return poses;
}

inline int covered_pixels(std::span<const std::uint8_t> image, std::uint8_t background = 0) {
  int count = 0;
  for (std::uint8_t p : image) count += p != background;
  return count;
}

// Arm pixels on the outermost rows and columns.
inline int border_pixels(std::span<const std::uint8_t> image, int width, int height, std::uint8_t background = 0) {
  int count = 0;
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      if (r == 0 || c == 0 || r == height - 1 || c == width - 1)
        count += image[static_cast<std::size_t>(r * width + c)] != background;
  return count;
}

}  // namespace maif::test
