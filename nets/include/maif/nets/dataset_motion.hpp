#pragma once
// How much a babbling dataset moves: the joint-space distance between consecutive samples (a frame
// that repeats its predecessor teaches the model nothing new) and how the samples cover each joint's
// range. Babbling with a BPC goal every few seconds rests at each goal once it is reached, so a long
// goal time fills the dataset with near-duplicates; `maif dataset-stats` prints these figures.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace maif::nets {

struct DatasetMotion {
  std::size_t samples = 0;
  // Distance |q_i - q_{i-1}| (rad, over all 7 joints) between consecutive samples: nearest-rank
  // percentiles p10, p50, p90, and the shares below 0.005 rad ("at rest") and 0.02 rad.
  double step_p10 = 0, step_p50 = 0, step_p90 = 0, share_below_0005 = 0, share_below_002 = 0;
  // Per joint: nearest-rank percentiles p2, p50, p98 of q (rad).
  std::array<double, 7> q_p2{}, q_p50{}, q_p98{};
};

// q: samples x 7, row-major (Dataset::q). Throws std::invalid_argument for fewer than 2 samples,
// a size that is not a multiple of 7, or a non-finite angle.
DatasetMotion dataset_motion(const std::vector<float>& q);

// Reads DIR/q.npy alone (not the images): float32, shape (N, 7). Throws NpyError or
// std::invalid_argument naming the file.
std::vector<float> read_joint_angles(const std::string& dir);

}  // namespace maif::nets
