#include "maif_controller.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "maif/nets/model_io.hpp"
#include "maif/nets/sha256.hpp"
#include "maif_runtime.hpp"

namespace maif::app {
namespace {

constexpr std::size_t kJoints = kMaifJoints;

// Defaults tuned on the shipped model in the paper's sequence task on this plant (README, "MAIF").
// The action law then equals PAIF's (Sigma_q = Sigma_qdot = 1, k_a = 700: with the dataset's joint
// variances, ~0.1 rad^2, the position term is ten times the velocity term and the arm oscillates);
// z_rate 8000/s lets the belief g_q(z) settle within ~50 ms; k_v = 2e-3 is the largest image weight
// (of 1e-4, 1e-3, 2e-3, 3e-3, 5e-3) at which the sequence still reaches 5/5 goals within 1 cm, and one
// at which covering the camera changes the result (at 1e-4 it does not): the decoder's arm pixels are
// inexact (15 dB PSNR over the arm), so at 3e-3 and above their mismatch biases the reached pose by
// 10-17 mm. k_a_v = 0: the paper's proprioceptive action law. Beliefs mu', mu'': the paper's
// Sigma_mu, Sigma_mu', k_mu.
struct TunedDefaults {
  double k_q = 0.6, k_v = 2e-3, z_rate = 8000, k_a = 700, var_q = 1, var_qdot = 1, var_mu = 2.5,
         var_muprime = 1, k_mu = 11.67, k_a_v = 0;
};
// A given --maif-* value must be finite and not below `lowest` (gains may be 0, variances and rates
// must be > 0: `strict`); unset means the tuned default. Never silently replaced.
float pick(const std::optional<double>& given, double tuned, const char* flag, bool strict) {
  if (!given) return static_cast<float>(tuned);
  const double v = *given;
  if (!std::isfinite(v) || v < 0 || (strict && v == 0))
    throw std::invalid_argument(std::string(flag) + (strict ? " must be finite and > 0" : " must be finite and >= 0"));
  return static_cast<float>(v);
}

class MaifController final : public LoopController {
 public:
  MaifController(const plant::ArmDescription& arm, const ControllerOptions& o) : options_(o.maif) {
    info_ = MaifRuntime::model();
    if (!info_.available)
      throw std::invalid_argument("controller 'maif' needs data/weights/mvae128.safetensors at build time");
    weights_ = o.maif.weights.empty() ? std::string(MAIF_DEFAULT_WEIGHTS) : o.maif.weights;
    if (nets::sha256_file_hex(weights_) != info_.weights_sha256)
      throw std::runtime_error("weights '" + weights_ + "' are not the ones compiled into the controller (" +
                               info_.weights_file + "); rebuild after changing data/weights/");
    trained_ = nets::load_model(weights_);
    if (o.maif.warm_up < 0) throw std::invalid_argument("--maif-warm-up must be >= 0");
    MaifRuntimeParameters p;
    p.dt = static_cast<float>(o.dt_s);
    const TunedDefaults d;
    p.k_q = pick(o.maif.k_q, d.k_q, "--maif-k-q", false);
    p.k_v = pick(o.maif.k_v, d.k_v, "--maif-k-v", false);
    p.z_rate = pick(o.maif.z_rate, d.z_rate, "--maif-z-rate", true);
    p.k_a = pick(o.maif.k_a, d.k_a, "--maif-k-a", false);
    p.var_q = pick(o.maif.var_q, d.var_q, "--maif-var-q", true);
    p.var_qdot = pick(o.maif.var_qdot, d.var_qdot, "--maif-var-qdot", true);
    p.var_mu = pick(o.maif.var_mu, d.var_mu, "--maif-var-mu", true);
    p.var_muprime = pick(o.maif.var_muprime, d.var_muprime, "--maif-var-muprime", true);
    p.k_mu = pick(o.maif.k_mu, d.k_mu, "--maif-k-mu", true);
    p.k_a_v = pick(o.maif.k_a_v, d.k_a_v, "--maif-k-a-v", false);
    p.visual_period = o.maif.visual_period;
    for (std::size_t i = 0; i < kJoints; ++i) p.tau_max[i] = static_cast<float>(arm.joints[i].effort * o.tau_max_scale);
    runtime_ = std::make_unique<MaifRuntime>(p);
    frame_.assign(info_.image_size, 0.0f);
    goal_image_.assign(info_.image_size, 0.0f);
  }

  bool uses_camera() const override { return true; }
  void on_frame(std::span<const float> image, double) override {
    if (image.size() != frame_.size())
      throw std::invalid_argument("MAIF: the camera image has " + std::to_string(image.size()) +
                                  " pixels, the model expects " + std::to_string(frame_.size()) + " (--image-size)");
    std::copy(image.begin(), image.end(), frame_.begin());
    have_frame_ = true;
    new_frame_ = true;
  }
  void on_goal_image(std::span<const float> image) override {
    if (image.size() != goal_image_.size()) throw std::invalid_argument("MAIF: goal image size mismatch");
    std::copy(image.begin(), image.end(), goal_image_.begin());
    have_goal_image_ = true;
  }

  // z0 = enc_q(q0) + enc_v(I0) with the nets encoders (deterministic, no sampling), then warm-up.
  void reset(const plant::SensorReading& s) override {
    const auto& norm = trained_.normalisation;
    nets::Matrix<float> joints(7, 1), image(static_cast<Eigen::Index>(info_.image_size), 1);
    for (int k = 0; k < 7; ++k) joints(k, 0) = (static_cast<float>(s.q(k)) - norm.q_mean[k]) / norm.q_std[k];
    for (std::size_t p = 0; p < info_.image_size; ++p)
      image(static_cast<Eigen::Index>(p), 0) = (frame_[p] - norm.image_mean) / norm.image_std;
    const nets::Matrix<float> z = nets::encode(trained_.model, have_frame_ ? &image : nullptr, &joints);
    std::vector<float> z0(info_.latent_size);
    for (std::size_t i = 0; i < z0.size(); ++i) z0[i] = z(static_cast<Eigen::Index>(i), 0);
    load(s);
    runtime_->reset(z0.data(), q_.data(), qdot_.data());
    if (options_.warm_up > 0) runtime_->warm_up(q_.data(), qdot_.data(), image_or_null(), options_.warm_up);
    last_ = {};
    std::copy(q_.begin(), q_.end(), last_.mu);
  }

  void compute(const plant::SensorReading& s, const Eigen::VectorXd& goal, Eigen::VectorXd& tau) override {
    load(s);
    const std::array<float, kJoints> qd = joint_floats(goal);
    last_ = runtime_->step(q_.data(), qdot_.data(), image_or_null(), qd.data(), goal_image_or_null(), new_frame_);
    new_frame_ = false;
    keep_prediction();
    tau.resize(kJoints);
    for (std::size_t i = 0; i < kJoints; ++i) tau(static_cast<Eigen::Index>(i)) = last_.torque[i];
  }

  bool last_step_faulted() const override { return last_.fault; }
  bool has_belief() const override { return true; }
  void belief(Eigen::VectorXd& mu) const override {
    mu.resize(kJoints);
    for (std::size_t i = 0; i < kJoints; ++i) mu(static_cast<Eigen::Index>(i)) = last_.mu[i];
  }
  double free_energy() const override { return last_.free_energy; }
  bool predicts_images() const override { return true; }
  std::span<const float> predicted_image() const override { return predicted_; }
  double image_error() const override { return last_.image_error; }

  bool can_imagine() const override { return true; }
  void imagine(const Eigen::VectorXd& goal, Eigen::VectorXd& mu, double& goal_image_error) override {
    const std::array<float, kJoints> qd = joint_floats(goal);
    last_ = runtime_->imagine(qd.data(), goal_image_or_null());
    keep_prediction();
    belief(mu);
    goal_image_error = last_.goal_image_error;
  }

 private:
  static std::array<float, kJoints> joint_floats(const Eigen::VectorXd& v) {
    std::array<float, kJoints> out{};
    for (std::size_t i = 0; i < kJoints; ++i) out[i] = static_cast<float>(v(static_cast<Eigen::Index>(i)));
    return out;
  }
  void load(const plant::SensorReading& s) {
    q_ = joint_floats(s.q);
    qdot_ = joint_floats(s.qdot);
  }
  const float* image_or_null() const { return have_frame_ ? frame_.data() : nullptr; }
  const float* goal_image_or_null() const { return have_goal_image_ ? goal_image_.data() : nullptr; }
  void keep_prediction() {
    if (last_.predicted_image) predicted_.assign(last_.predicted_image, last_.predicted_image + info_.image_size);
  }

  MaifOptions options_;
  MaifModelInfo info_;
  std::string weights_;
  nets::TrainedModel trained_;
  std::unique_ptr<MaifRuntime> runtime_;
  std::array<float, kJoints> q_{}, qdot_{};
  std::vector<float> frame_, goal_image_, predicted_;
  bool have_frame_ = false, have_goal_image_ = false, new_frame_ = false;
  MaifStepResult last_{};
};

}  // namespace

bool maif_available() { return MaifRuntime::model().available; }

std::string maif_model_summary() {
  const MaifModelInfo m = MaifRuntime::model();
  if (!m.available) return "no trained model compiled in (data/weights/mvae128.safetensors missing at build time)";
  return m.name + " (" + m.architecture + ", " + std::to_string(m.decoder_multiply_adds) +
         " decoder multiply-adds, weights sha256 " + m.weights_sha256.substr(0, 12) + ")";
}

std::unique_ptr<LoopController> make_maif_controller(const plant::ArmDescription& arm, const ControllerOptions& o) {
  if (arm.dof() != static_cast<int>(kJoints)) throw std::invalid_argument("MAIF drives a 7-joint arm");
  return std::make_unique<MaifController>(arm, o);
}

}  // namespace maif::app
