#include "maif_controller.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "maif/nets/mvae.hpp"
#include "maif_runtime.hpp"

namespace maif::app {
namespace {

constexpr std::size_t kJoints = kMaifJoints;

// A given --maif-* value must be finite and not below 0 (gains may be 0, variances and rates must be
// > 0: `strict`); unset means the tuned value (kernel::MaifTuning). Never silently replaced.
void pick(const std::optional<double>& given, double& value, const char* flag, bool strict) {
  if (!given) return;
  const double v = *given;
  if (!std::isfinite(v) || v < 0 || (strict && v == 0))
    throw std::invalid_argument(std::string(flag) + (strict ? " must be finite and > 0" : " must be finite and >= 0"));
  value = v;
}

kernel::MaifTuning<float> tuning_of(const MaifOptions& o) {
  kernel::MaifTuning<double> t;
  pick(o.k_q, t.k_q, "--maif-k-q", false);
  pick(o.k_v, t.k_v, "--maif-k-v", false);
  pick(o.z_rate, t.z_rate, "--maif-z-rate", true);
  pick(o.k_a, t.k_a, "--maif-k-a", false);
  pick(o.var_q, t.var_q, "--maif-var-q", true);
  pick(o.var_qdot, t.var_qdot, "--maif-var-qdot", true);
  pick(o.var_mu, t.var_mu, "--maif-var-mu", true);
  pick(o.var_muprime, t.var_muprime, "--maif-var-muprime", true);
  pick(o.k_mu, t.k_mu, "--maif-k-mu", true);
  pick(o.k_a_v, t.k_a_v, "--maif-k-a-v", false);
  const auto f = [](double v) { return static_cast<float>(v); };
  kernel::MaifTuning<float> out;
  out.k_q = f(t.k_q);
  out.k_v = f(t.k_v);
  out.z_rate = f(t.z_rate);
  out.k_a = f(t.k_a);
  out.k_a_v = f(t.k_a_v);
  out.var_q = f(t.var_q);
  out.var_qdot = f(t.var_qdot);
  out.var_mu = f(t.var_mu);
  out.var_muprime = f(t.var_muprime);
  out.k_mu = f(t.k_mu);
  return out;
}

// The trainer's encoders (nets::Mvae, enc_v and enc_q only) with the compiled-in weights: the
// start-up estimate z0 = enc_q(q_n) + mu_v(enc_v(I_n)) is computed with the trainer's arithmetic,
// off the real-time path. (The kernel's own encode_latent, maif/kernel/encoder.hpp, computes the
// same to float rounding, tests/maif; the closed loop carries a last-bit change of z0 into
// millimetre-level changes of the reached poses, so the shipped results are kept on this one.)
nets::Network<float> network_of(const nets::NetworkDesc& desc, const std::vector<MaifLayerParameters>& layers) {
  if (layers.size() != desc.count) throw std::runtime_error("MAIF: the compiled-in encoders do not match nets' architecture");
  nets::Network<float> net = nets::make_zero_network<float>(desc);
  for (std::size_t l = 0; l < desc.count; ++l) {
    const MaifLayerParameters& p = layers[l];
    auto& dst = net.layers[l];
    if (!(p.desc == desc[l]) || static_cast<std::size_t>(dst.weight.size()) != p.weight_count ||
        static_cast<std::size_t>(dst.bias.size()) != p.bias_count)
      throw std::runtime_error("MAIF: the compiled-in encoders do not match nets' architecture");
    std::copy(p.weight, p.weight + p.weight_count, dst.weight.data());
    std::copy(p.bias, p.bias + p.bias_count, dst.bias.data());
  }
  return net;
}

nets::Mvae<float> compiled_in_encoders(const MaifModelInfo& info, const MaifEncoders& e) {
  nets::Mvae<float> m;
  if (!nets::find_architecture(info.architecture, m.arch))
    throw std::runtime_error("MAIF: unknown architecture '" + info.architecture + "'");
  m.enc_v = network_of(m.arch.visual_encoder, e.visual);
  m.enc_q = network_of(m.arch.proprio_encoder, e.proprio);
  return m;
}

class MaifController final : public LoopController, public MentalSimulation {
 public:
  MaifController(const plant::ArmDescription& arm, const ControllerOptions& o) : options_(o.maif) {
    info_ = MaifRuntime::model();
    if (!info_.available)
      throw std::invalid_argument("controller 'maif' needs data/weights/mvae128.safetensors at build time");
    if (o.maif.warm_up < 0) throw std::invalid_argument("--maif-warm-up must be >= 0");
    if (o.maif.visual_period < 1) throw std::invalid_argument("--maif-visual-period must be >= 1");
    if (o.maif.visual_slices < 1) throw std::invalid_argument("--maif-visual-slices must be >= 1");
    if (o.maif.visual_slices > o.maif.visual_period)
      throw std::invalid_argument("--maif-visual-slices (" + std::to_string(o.maif.visual_slices) +
                                  ") must be <= --maif-visual-period (" + std::to_string(o.maif.visual_period) +
                                  "): a frame's sliced work must end before the next frame's starts");
    MaifRuntimeParameters p;
    p.dt = static_cast<float>(o.dt_s);
    p.tuning = tuning_of(o.maif);
    p.visual_period = o.maif.visual_period;
    p.visual_slices = o.maif.visual_slices;
    if (o.maif.precision == "q16") {
      p.precision = MaifPrecision::q16;
    } else if (o.maif.precision == "q8") {
      p.precision = MaifPrecision::q8;
    } else if (o.maif.precision != "float") {
      throw std::invalid_argument("--precision must be float, q16 or q8");
    }
    for (std::size_t i = 0; i < kJoints; ++i) p.tau_max[i] = static_cast<float>(arm.joints[i].effort * o.tau_max_scale);
    runtime_ = std::make_unique<MaifRuntime>(p);
    encoders_ = MaifRuntime::encoders();
    mvae_ = compiled_in_encoders(info_, encoders_);
    belief_.mu = Eigen::VectorXd::Zero(kJoints);
    belief_.predicts_images = true;
  }

  // z0 = enc_q(q0) + enc_v(I0) with the model's encoders (deterministic, no sampling; a precision-fusion
  // model's fused z0, told the sensors' noise std), then warm-up.
  void reset(const plant::SensorReading& s, const Vision& vision) override {
    const float* image = image_of(vision.frame, "camera image");
    nets::Matrix<float> joints(7, 1), image_n(static_cast<Eigen::Index>(info_.image_size), 1);
    for (int k = 0; k < 7; ++k)
      joints(k, 0) = (static_cast<float>(s.q(k)) - encoders_.q_mean[k]) / encoders_.q_std[k];
    if (image)
      for (std::size_t p = 0; p < info_.image_size; ++p)
        image_n(static_cast<Eigen::Index>(p), 0) = (image[p] - encoders_.image_mean) / encoders_.image_std;
    const nets::Matrix<float> z = nets::encode(mvae_, image ? &image_n : nullptr, &joints, options_.joint_noise_sd);
    std::vector<float> z0(info_.latent_size);
    for (std::size_t i = 0; i < z0.size(); ++i) z0[i] = z(static_cast<Eigen::Index>(i), 0);
    load(s);
    runtime_->reset(z0.data(), q_.data(), qdot_.data());
    if (options_.warm_up > 0) runtime_->warm_up(q_.data(), qdot_.data(), image, options_.warm_up);
    MaifStepResult start{};
    std::copy(q_.begin(), q_.end(), start.mu);
    keep(start);
  }

  bool step(const plant::SensorReading& s, const Eigen::VectorXd& goal, const Vision& vision,
            Eigen::VectorXd& tau) override {
    load(s);
    const std::array<float, kJoints> qd = joint_floats(goal);
    const MaifStepResult r = runtime_->step(q_.data(), qdot_.data(), image_of(vision.frame, "camera image"), qd.data(),
                                            image_of(vision.goal_image, "goal image"), vision.new_frame);
    keep(r);
    belief_.predicted_image = {runtime_->predicted_image(), info_.image_size};
    tau.resize(kJoints);
    for (std::size_t i = 0; i < kJoints; ++i) tau(static_cast<Eigen::Index>(i)) = r.torque[i];
    return r.fault;
  }

  const BeliefView* belief() const override { return &belief_; }

  const BeliefView& imagine(const Eigen::VectorXd& goal, std::span<const float> goal_image,
                            double& goal_image_error) override {
    const std::array<float, kJoints> qd = joint_floats(goal);
    const MaifStepResult r = runtime_->imagine(qd.data(), image_of(goal_image, "goal image"));
    keep(r);
    belief_.predicted_image = {runtime_->predicted_image(), info_.image_size};
    goal_image_error = r.goal_image_error;
    return belief_;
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
  // The kernel reads the loop's buffers in place (nullptr: none); only their size is checked.
  const float* image_of(std::span<const float> image, const char* what) const {
    if (image.empty()) return nullptr;
    if (image.size() != info_.image_size)
      throw std::invalid_argument(std::string("MAIF: the ") + what + " has " + std::to_string(image.size()) +
                                  " pixels, the model expects " + std::to_string(info_.image_size) + " (--image-size)");
    return image.data();
  }
  // The beliefs after a step (the predicted image is the kernel's own buffer: no per-step copy).
  void keep(const MaifStepResult& r) {
    for (std::size_t i = 0; i < kJoints; ++i) belief_.mu(static_cast<Eigen::Index>(i)) = r.mu[i];
    belief_.free_energy = r.free_energy;
    belief_.image_error = r.image_error;
    belief_.latent_max_abs = runtime_->latent_max_abs();
  }

  MaifOptions options_;
  MaifModelInfo info_;
  MaifEncoders encoders_;
  nets::Mvae<float> mvae_;
  std::unique_ptr<MaifRuntime> runtime_;
  std::array<float, kJoints> q_{}, qdot_{};
  BeliefView belief_;
};

}  // namespace

bool maif_available() { return MaifRuntime::model().available; }

int model_camera_supersampling() {
  const MaifModelInfo m = MaifRuntime::model();
  return m.available ? m.camera_supersampling : 1;
}

bool model_hand() {
  const MaifModelInfo m = MaifRuntime::model();
  return m.available && m.hand;
}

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
