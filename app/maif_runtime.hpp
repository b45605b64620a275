#pragma once
// The MAIF kernel with the compiled-in model behind a plain interface (arrays of float, no Eigen, no
// templates): maif_runtime.cpp is the one translation unit built with the kernel's fast flags
// (maif_kernel_fast: -O3 and the host's vector instruction set), and nothing that crosses this
// interface depends on those flags. The shape is that of a C ABI for embedding the controller.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace maif::app {

inline constexpr std::size_t kMaifJoints = 7;

struct MaifModelInfo {
  bool available = false;
  std::string name, architecture, weights_file, weights_sha256;
  std::size_t latent_size = 0, image_size = 0, image_height = 0, image_width = 0;
  std::uint64_t decoder_multiply_adds = 0;
};

struct MaifRuntimeParameters {
  float dt = 0.001f;
  float k_q = -1, k_v = -1, z_rate = -1, k_a = -1, k_a_v = -1;  // < 0: the kernel's defaults
  float var_q = -1, var_qdot = -1, var_mu = -1, var_muprime = -1, k_mu = -1;  // one value for every joint
  int visual_period = 1;
  float tau_max[kMaifJoints] = {87, 87, 87, 87, 12, 12, 12};
  float dtau_max = 1000;
};

struct MaifStepResult {
  float torque[kMaifJoints] = {};
  float mu[kMaifJoints] = {};        // g_q(z), rad
  const float* predicted_image = nullptr;  // g_v(z), image_size values, valid until the next call
  float image_error = 0, goal_image_error = 0, free_energy = 0;
  bool fault = false;
};

class MaifRuntime {
 public:
  // Throws std::invalid_argument on bad parameters, std::runtime_error without a compiled-in model.
  explicit MaifRuntime(const MaifRuntimeParameters& p);
  ~MaifRuntime();
  MaifRuntime(const MaifRuntime&) = delete;
  MaifRuntime& operator=(const MaifRuntime&) = delete;

  static MaifModelInfo model();
  float k_q() const;  // the parameters in force (defaults resolved)
  float k_v() const;
  float z_rate() const;
  float k_a() const;

  void reset(const float* z0, const float* q, const float* qdot);
  void warm_up(const float* q, const float* qdot, const float* image, int iterations);
  // image / goal_image: image_size values in [0,1] or nullptr.
  MaifStepResult step(const float* q, const float* qdot, const float* image, const float* q_goal,
                      const float* goal_image, bool new_frame);
  MaifStepResult imagine(const float* q_goal, const float* goal_image);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace maif::app
