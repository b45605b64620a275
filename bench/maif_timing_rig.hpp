#pragma once
// The timing loop shared by the model files of maif_timing.hpp (templates over the scalar, the model
// and the decoder path; included only by maif_timing_*.cpp).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <type_traits>

#include "bench_sensors.hpp"
#include "maif/kernel/maif.hpp"
#include "maif/kernel/maif_fixed.hpp"
#include "maif_timing.hpp"

namespace maif::bench::timing {

using Clock = std::chrono::steady_clock;
using namespace maif::kernel;

template <class T>
JointSensors<T, 7> sensors_as(const JointSensors<float, 7>& f) {
  JointSensors<T, 7> s{};
  for (std::size_t i = 0; i < 7; ++i) {
    s.q[i] = T(f.q[i]);
    s.qdot[i] = T(f.qdot[i]);
  }
  return s;
}

template <class T>
JointVector<T, 7> vector_as(const JointVector<float, 7>& f) {
  JointVector<T, 7> v{};
  for (std::size_t i = 0; i < 7; ++i) v[i] = T(f[i]);
  return v;
}

// T is float or a fixed-point format (maif_fixed.hpp: the model's int16 decoders, the law in Q formats);
// the parameters are the tuned float defaults, converted once for fixed point.
template <class T, class Model, DecoderPath Path>
struct MaifRig {
  Maif<T, Model, Path> maif;
  MaifState<T, Model> state{};
  MaifWorkspace<T, Model> ws{};
  std::array<T, Model::image_size> image{}, goal_image{};
  static MaifParameters<T, Model> parameters(int visual_period) {
    // The tuned defaults (maif_parameters.hpp), as `maif sim` runs them. A step's cost does not depend
    // on the values as long as it does not fault (a fault returns early): each row counts its faults.
    auto p = tuned_parameters<float, Model>(MaifTuning<float>{}, 0.001f);
    p.visual_period = visual_period;
    if constexpr (std::is_same_v<T, float>) {
      return p;
    } else {
      return fixed_parameters<T>(p);
    }
  }
  explicit MaifRig(int visual_period) : maif(parameters(visual_period), panda_joint_limits<T>()) {
    for (std::size_t i = 0; i < image.size(); ++i) {
      const double x = static_cast<double>(i % Model::image_width), y = static_cast<double>(i / Model::image_width);
      image[i] = T(0.5 + 0.4 * std::sin(0.05 * x) * std::cos(0.07 * y));
      goal_image[i] = T(0.5 + 0.4 * std::cos(0.06 * x) * std::sin(0.04 * y));
    }
  }
};

template <class T, class Model, DecoderPath Path>
StepTimes time_maif(int steps, int visual_period, double& checksum) {
  auto rig = std::make_unique<MaifRig<T, Model, Path>>(visual_period);
  DecoupledJoints plant;
  std::array<T, Model::latent_size> z0{};
  for (std::size_t i = 0; i < z0.size(); ++i) z0[i] = T(0.3f * std::sin(0.41f * static_cast<float>(i)));
  rig->maif.reset(rig->state, z0.data(), sensors_as<T>(sensors_of(plant)));
  rig->maif.warm_up(rig->state, rig->ws, sensors_as<T>(sensors_of(plant)), rig->image.data(), 10);
  StepTimes times;
  times.wall_us.reserve(static_cast<std::size_t>(steps));
  times.cpu_us.reserve(static_cast<std::size_t>(steps));
  const int warmup = std::min(steps / 10, 1000);
  for (int k = -warmup; k < steps; ++k) {
    const JointSensors<T, 7> sensors = sensors_as<T>(sensors_of(plant));
    const MaifGoal<T, 7> goal{vector_as<T>(goal_at(k + warmup)), rig->goal_image.data()};
    const double c0 = thread_cpu_us();
    const auto t0 = Clock::now();
    const auto out = rig->maif.step(rig->state, rig->ws, sensors, rig->image.data(), goal);
    const auto t1 = Clock::now();
    const double c1 = thread_cpu_us();
    if (k >= 0) {
      times.wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      times.cpu_us.push_back(c1 - c0);
      times.faults += out.status.fault() ? 1 : 0;
    }
    std::array<double, 7> tau{};
    for (std::size_t i = 0; i < 7; ++i) tau[i] = static_cast<double>(out.torque[i]);
    plant.advance(tau);
    checksum += tau[0] + static_cast<double>(out.free_energy) * 1e-9;
  }
  return times;
}

template <class Model>
TimedModel timed_model() {
  TimedModel m;
  m.name = std::string(Model::name);
  m.architecture = std::string(Model::architecture);
  m.weights_sha256 = std::string(Model::weights_sha256);
  m.weights_file = std::string(Model::weights_file);
  m.multiply_adds = Maif<float, Model>::multiply_adds(true);
  m.latent_size = Model::latent_size;
  m.image_size = Model::image_size;
  m.joint_count = Model::joint_count;
  m.has_int16 = QuantizedMaifModel<Model>;
  return m;
}

template <class Model>
KernelDecoding decode(const float* z, const float* w_v, const float* w_q) {
  auto visual = std::make_unique<DecoderWorkspace<float, typename Model::visual_decoder>>();
  auto proprio = std::make_unique<DecoderWorkspace<float, typename Model::proprio_decoder>>();
  decoder_forward<DecoderPath::fast>(z, *visual);
  decoder_forward<DecoderPath::fast>(z, *proprio);
  KernelDecoding d;
  d.image.assign(visual->output(), visual->output() + Model::image_size);
  d.joints.assign(proprio->output(), proprio->output() + Model::joint_count);
  std::copy(w_v, w_v + Model::image_size, visual->output_cotangent());
  std::copy(w_q, w_q + Model::joint_count, proprio->output_cotangent());
  std::vector<float> dz_visual(Model::latent_size), dz_proprio(Model::latent_size);
  decoder_vjp<DecoderPath::fast>(*visual, dz_visual.data());
  decoder_vjp<DecoderPath::fast>(*proprio, dz_proprio.data());
  d.dz.resize(Model::latent_size);
  for (std::size_t i = 0; i < d.dz.size(); ++i) d.dz[i] = dz_visual[i] + dz_proprio[i];
  return d;
}

}  // namespace maif::bench::timing
