#include "maif/nets/dataset_motion.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "maif/nets/npy.hpp"

namespace maif::nets {

namespace {
// Nearest-rank percentile of sorted values.
double percentile(const std::vector<double>& sorted, double p) {
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[rank == 0 ? 0 : rank - 1];
}
}  // namespace

DatasetMotion dataset_motion(const std::vector<float>& q) {
  if (q.size() % 7 != 0) throw std::invalid_argument("dataset motion: joint array size is not a multiple of 7");
  const std::size_t n = q.size() / 7;
  if (n < 2) throw std::invalid_argument("dataset motion: fewer than 2 samples");
  for (float v : q)
    if (!std::isfinite(v)) throw std::invalid_argument("dataset motion: a joint angle is NaN or Inf");
  DatasetMotion m;
  m.samples = n;
  std::vector<double> steps(n - 1);
  for (std::size_t i = 1; i < n; ++i) {
    double s = 0;
    for (std::size_t j = 0; j < 7; ++j) {
      const double d = static_cast<double>(q[7 * i + j]) - static_cast<double>(q[7 * (i - 1) + j]);
      s += d * d;
    }
    steps[i - 1] = std::sqrt(s);
  }
  std::sort(steps.begin(), steps.end());
  m.step_p10 = percentile(steps, 0.10);
  m.step_p50 = percentile(steps, 0.50);
  m.step_p90 = percentile(steps, 0.90);
  const auto below = [&](double bound) {
    return static_cast<double>(std::lower_bound(steps.begin(), steps.end(), bound) - steps.begin()) /
           static_cast<double>(steps.size());
  };
  m.share_below_0005 = below(0.005);
  m.share_below_002 = below(0.02);
  std::vector<double> joint(n);
  for (std::size_t j = 0; j < 7; ++j) {
    for (std::size_t i = 0; i < n; ++i) joint[i] = q[7 * i + j];
    std::sort(joint.begin(), joint.end());
    m.q_p2[j] = percentile(joint, 0.02);
    m.q_p50[j] = percentile(joint, 0.50);
    m.q_p98[j] = percentile(joint, 0.98);
  }
  return m;
}

std::vector<float> read_joint_angles(const std::string& dir) {
  const std::string path = dir + "/q.npy";
  const NpyArray a = read_npy(path);
  if (a.type != NpyType::float32 || a.shape.size() != 2 || a.shape[1] != 7)
    throw std::invalid_argument(path + ": expected float32 joint angles of shape (N, 7)");
  std::vector<float> q(a.element_count());
  std::memcpy(q.data(), a.data.data(), q.size() * sizeof(float));
  return q;
}

}  // namespace maif::nets
