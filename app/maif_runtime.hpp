#pragma once
// The MAIF kernel with the compiled-in model behind a plain interface (arrays of float, no Eigen, no
// templates): maif_runtime.cpp is the one translation unit built with the kernel's fast flags
// (maif_kernel_fast: -O3 and the host's vector instruction set), and nothing that crosses this
// interface depends on those flags. The shape is that of a C ABI for embedding the controller.
// Everything the controller needs is in the generated model (its decoders, encoders, normalisation
// and variances), compiled in: no weights file is read at run time.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "maif/kernel/layer_desc.hpp"
#include "maif/kernel/maif_parameters.hpp"

namespace maif::app {

inline constexpr std::size_t kMaifJoints = 7;

struct MaifModelInfo {
  bool available = false;
  std::string name, architecture, weights_file, weights_sha256;
  std::size_t latent_size = 0, image_size = 0, image_height = 0, image_width = 0;
  std::uint64_t decoder_multiply_adds = 0;
  int camera_supersampling = 1;  // the camera it was trained on (plant::CameraConfig::supersampling)
  bool hand = false;             // whether the arm it was trained on carried the Franka hand
};

// One layer's parameters as the compiled-in model holds them (PyTorch layout, read-only data of the
// model's object file), for code outside the real-time step that runs a network itself.
struct MaifLayerParameters {
  kernel::LayerDesc desc{};
  const float* weight = nullptr;
  std::size_t weight_count = 0;
  const float* bias = nullptr;
  std::size_t bias_count = 0;
};

// The compiled-in encoders and the normalisation of their inputs (the start-up estimate of z).
struct MaifEncoders {
  std::vector<MaifLayerParameters> visual, proprio;
  float q_mean[kMaifJoints] = {}, q_std[kMaifJoints] = {};
  float image_mean = 0, image_std = 1;
};

// The kernel's arithmetic: float (Maif<float>), or the fixed-point step (Maif<Q15_16> with the
// model's int16 decoders, q16, or its int8 ones, q8; kernel/maif_fixed.hpp; the floats crossing this
// interface are converted to and from the Q formats, each rounded to nearest once).
enum class MaifPrecision { float32, q16, q8 };

struct MaifRuntimeParameters {
  MaifPrecision precision = MaifPrecision::float32;
  float dt = 0.001f;
  kernel::MaifTuning<float> tuning{};  // gains and variances (one value for every joint)
  int visual_period = 1;
  int visual_slices = 1;  // the time-sliced visual pathway (kernel/maif.hpp); the runtime keeps the images
                          // of a sequence in flight (copies), as the kernel's caller contract asks
  float tau_max[kMaifJoints] = {87, 87, 87, 87, 12, 12, 12};
  float dtau_max = 1000;
};

struct MaifStepResult {
  float torque[kMaifJoints] = {};
  float mu[kMaifJoints] = {};        // g_q(z), rad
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
  static MaifEncoders encoders();

  // z = z0 (latent_size values, the start-up estimate), mu' = qdot, mu'' = 0, u = 0.
  void reset(const float* z0, const float* q, const float* qdot);
  void warm_up(const float* q, const float* qdot, const float* image, int iterations);
  // image / goal_image: image_size values in [0,1] or nullptr.
  MaifStepResult step(const float* q, const float* qdot, const float* image, const float* q_goal,
                      const float* goal_image, bool new_frame);
  MaifStepResult imagine(const float* q_goal, const float* goal_image);
  // g_v(z) of the last visual step (image_size values in the kernel's workspace, valid until the next
  // call): read it when it is needed, no copy is made per step. Fixed point: g_v(z) of the current
  // belief, decoded on this call (its workspace keeps no prediction past the step); nullptr on overflow.
  const float* predicted_image() const;
  // max_i |z_i| of the latent belief now (the soak's boundedness check).
  double latent_max_abs() const;

 public:
  struct Impl;  // public only so that maif_runtime.cpp's helpers can name it

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace maif::app
