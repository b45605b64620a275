#include "maif/nets/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "maif/nets/random.hpp"
#include "maif/nets/trainer.hpp"

namespace maif::nets {
namespace {

struct Accumulator {
  std::array<double, 7> joint_sq{};
  double image_sq = 0, arm_sq = 0;
  std::size_t arm_pixels = 0;
  void add(const Matrix<float>& z, const TrainedModel& m, const MvaeBatch<float>& b, const Dataset& data,
           const std::size_t* samples) {
    NetworkTape<float> tv, tq;
    forward(m.model.dec_v, z, tv);
    forward(m.model.dec_q, z, tq);
    image_sq += (tv.output() - b.image_target).cast<double>().squaredNorm();
    for (Eigen::Index j = 0; j < z.cols(); ++j)
      for (Eigen::Index p = 0; p < b.image_target.rows(); ++p)
        if (b.image_target(p, j) > 0.0f) {
          const double e = static_cast<double>(tv.output()(p, j)) - static_cast<double>(b.image_target(p, j));
          arm_sq += e * e;
          ++arm_pixels;
        }
    for (Eigen::Index j = 0; j < z.cols(); ++j) {
      const float* q = data.joints(samples[j]);
      for (int k = 0; k < 7; ++k) {
        const double predicted = m.normalisation.q_mean[k] + static_cast<double>(m.normalisation.q_std[k]) * tq.output()(k, j);
        joint_sq[k] += (predicted - q[k]) * (predicted - q[k]);
      }
    }
  }
  ReconstructionScores scores(std::size_t n, std::size_t pixels) const {
    ReconstructionScores s;
    for (int k = 0; k < 7; ++k) s.joint_rmse_rad[k] = std::sqrt(joint_sq[k] / static_cast<double>(n));
    s.image_mse = image_sq / (static_cast<double>(n) * static_cast<double>(pixels));
    s.image_psnr_db = 10.0 * std::log10(1.0 / s.image_mse);
    s.arm_image_mse = arm_pixels ? arm_sq / static_cast<double>(arm_pixels) : 0.0;
    s.arm_image_psnr_db = arm_pixels ? 10.0 * std::log10(1.0 / s.arm_image_mse) : 0.0;
    return s;
  }
};

void check_fits(const TrainedModel& m, const Dataset& data) {
  if (data.height != m.model.arch.image_height || data.width != m.model.arch.image_width)
    throw DatasetError("evaluate: dataset images are " + std::to_string(data.height) + "x" +
                       std::to_string(data.width) + ", the model needs " + std::to_string(m.model.arch.image_height) +
                       "x" + std::to_string(m.model.arch.image_width));
}

}  // namespace

EvaluationReport evaluate_model(const TrainedModel& m, const Dataset& data, const EvaluationOptions& options) {
  check_fits(m, data);
  if (!(options.joint_noise_var >= 0) || !std::isfinite(options.joint_noise_var))
    throw std::invalid_argument("evaluate: joint noise variance must be a finite value >= 0");
  const std::size_t count = options.count;
  const std::size_t n = count == 0 ? data.size() : std::min(count, data.size());
  const double noise_sd = std::sqrt(options.joint_noise_var);
  if (n == 0) throw DatasetError("evaluate: no samples");
  Accumulator both, joints, image;
  std::vector<std::size_t> idx;
  constexpr std::size_t chunk = 64;
  for (std::size_t begin = 0; begin < n; begin += chunk) {
    idx.clear();
    for (std::size_t i = begin; i < std::min(n, begin + chunk); ++i) idx.push_back(i);
    const MvaeBatch<float> b = make_batch(data, m.normalisation, idx.data(), idx.size());
    Matrix<float> sensed = b.joints;  // what the joint encoder sees
    if (noise_sd > 0)
      for (Eigen::Index j = 0; j < sensed.cols(); ++j) {
        Rng rng(mix_key(options.seed, 0x5e75ed, idx[static_cast<std::size_t>(j)]));
        for (Eigen::Index k = 0; k < sensed.rows(); ++k)
          sensed(k, j) += static_cast<float>(rng.normal() * noise_sd / m.normalisation.q_std[static_cast<std::size_t>(k)]);
      }
    const Matrix<float>* none = nullptr;
    both.add(encode(m.model, &b.image_input, &sensed, noise_sd), m, b, data, idx.data());
    joints.add(encode(m.model, none, &sensed, noise_sd), m, b, data, idx.data());
    image.add(encode(m.model, &b.image_input, none), m, b, data, idx.data());
  }
  EvaluationReport r;
  r.samples = n;
  r.joint_noise_var = options.joint_noise_var;
  r.both = both.scores(n, data.image_size());
  r.joints_only = joints.scores(n, data.image_size());
  r.image_only = image.scores(n, data.image_size());
  return r;
}

nlohmann::json to_json(const EvaluationReport& r) {
  auto one = [](const ReconstructionScores& s) {
    return nlohmann::json{{"joint_rmse_rad", s.joint_rmse_rad}, {"image_mse", s.image_mse},
                          {"image_psnr_db", s.image_psnr_db}, {"arm_image_mse", s.arm_image_mse},
                          {"arm_image_psnr_db", s.arm_image_psnr_db}};
  };
  return {{"samples", r.samples},
          {"joint_noise_var_rad2", r.joint_noise_var},
          {"z_from_both", one(r.both)},
          {"z_from_joints_only", one(r.joints_only)},
          {"z_from_image_only", one(r.image_only)}};
}

std::vector<std::uint8_t> reconstruct_images(const TrainedModel& m, const Dataset& data,
                                             const std::vector<std::size_t>& samples) {
  check_fits(m, data);
  std::vector<std::uint8_t> out;
  if (samples.empty()) return out;
  for (std::size_t i : samples)
    if (i >= data.size()) throw DatasetError("reconstruct: sample " + std::to_string(i) + " out of range");
  const MvaeBatch<float> b = make_batch(data, m.normalisation, samples.data(), samples.size());
  NetworkTape<float> t;
  forward(m.model.dec_v, encode(m.model, &b.image_input, &b.joints), t);
  out.reserve(static_cast<std::size_t>(t.output().size()));
  for (Eigen::Index i = 0; i < t.output().size(); ++i)
    out.push_back(static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(t.output().data()[i], 0.0f, 1.0f))));
  return out;
}

}  // namespace maif::nets
