#pragma once
// A small fixture model that satisfies maif/kernel/model.hpp's contract: a 4-dimensional latent, a
// visual decoder FC + transposed convolution to a 4x4 image, a linear joint decoder. Runs the MAIF step
// in microseconds, for tests that need many steps or every path of the law.
#include <cstddef>
#include <tuple>

#include "test_layer_fixtures.hpp"

namespace maif::test {

// latent 1x2x2 -> FC -> 2x2x2 -> transposed convolution k4 s2 p1 -> a 1x4x4 image; FC 4 -> 7 joints.
using TinyVisual = std::tuple<TestLayer<maif::nets::fc({1, 2, 2}, {2, 2, 2}, maif::kernel::Activation::relu), 51>,
                              TestLayer<maif::nets::conv_t({2, 2, 2}, 1, 4, 2, 1, maif::kernel::Activation::identity), 52>>;
using TinyProprio = std::tuple<TestLayer<maif::nets::fc({1, 2, 2}, {7, 1, 1}, maif::kernel::Activation::identity), 53>>;

struct TinyModel {
  static constexpr std::size_t joint_count = 7, latent_size = 4, image_height = 4, image_width = 4, image_size = 16;
  static constexpr float q_mean[7] = {0.1f, -0.2f, 0, -1, 0, 1, 0.2f};
  static constexpr float q_std[7] = {0.5f, 0.4f, 0.3f, 0.6f, 0.5f, 0.4f, 0.3f};
  static constexpr float sigma_q[7] = {0.1f, 0.1f, 0.2f, 0.1f, 0.3f, 0.1f, 0};
  static constexpr float sigma_v[16] = {0, 0.01f, 0.02f, 0.005f, 0.01f, 0, 0.03f, 0.01f,
                                       0.02f, 0.01f, 0, 0.004f, 0.01f, 0.02f, 0.01f, 0};  // variances >= 0
  using visual_decoder = TinyVisual;
  using proprio_decoder = TinyProprio;
};

}  // namespace maif::test
