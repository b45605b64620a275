#include "maif_runtime.hpp"

#include <stdexcept>
#include <tuple>
#include <utility>

#if defined(MAIF_MODEL_HEADER)
#include "maif/kernel/maif.hpp"
#include MAIF_MODEL_HEADER
#endif

namespace maif::app {

#if defined(MAIF_MODEL_HEADER)

using Model = MAIF_MODEL_TYPE;
using Kernel = kernel::Maif<float, Model>;
static_assert(kernel::MaifStartupModel<Model>);
static_assert(Model::joint_count == kMaifJoints);

struct MaifRuntime::Impl {
  Kernel kernel;
  typename Kernel::State state{};
  typename Kernel::Workspace workspace{};
  Impl(const kernel::MaifParameters<float, Model>& p, const kernel::JointLimits<float, kMaifJoints>& l)
      : kernel(p, l) {}
};

namespace {
MaifStepResult to_result(const typename Kernel::Output& o) {
  MaifStepResult r;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    r.torque[i] = o.torque[i];
    r.mu[i] = o.mu[i];
  }
  r.image_error = o.image_error;
  r.goal_image_error = o.goal_image_error;
  r.free_energy = o.free_energy;
  r.fault = o.status.fault();
  return r;
}
kernel::JointSensors<float, kMaifJoints> sensors(const float* q, const float* qdot) {
  kernel::JointSensors<float, kMaifJoints> s;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    s.q[i] = q[i];
    s.qdot[i] = qdot[i];
  }
  return s;
}
template <class Layers>
std::vector<MaifLayerParameters> layer_parameters() {
  std::vector<MaifLayerParameters> out;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (
        [&] {
          using L = std::tuple_element_t<I, Layers>;
          MaifLayerParameters p;
          p.desc = L::desc;
          if constexpr (L::desc.has_parameters()) {
            p.weight = L::weight;
            p.weight_count = std::size(L::weight);
            p.bias = L::bias;
            p.bias_count = std::size(L::bias);
          }
          out.push_back(p);
        }(),
        ...);
  }(std::make_index_sequence<std::tuple_size_v<Layers>>{});
  return out;
}
kernel::MaifGoal<float, kMaifJoints> goal(const float* q_goal, const float* goal_image) {
  kernel::MaifGoal<float, kMaifJoints> g;
  for (std::size_t i = 0; i < kMaifJoints; ++i) g.q[i] = q_goal[i];
  g.image = goal_image;
  return g;
}
}  // namespace

MaifRuntime::MaifRuntime(const MaifRuntimeParameters& in) {
  kernel::MaifParameters<float, Model> p = kernel::tuned_parameters<float, Model>(in.tuning, in.dt);
  p.visual_period = in.visual_period;
  if (const char* e = kernel::parameters_error(p)) throw std::invalid_argument(e);
  kernel::JointLimits<float, kMaifJoints> limits;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    limits.tau_max[i] = in.tau_max[i];
    limits.dtau_max[i] = in.dtau_max;
  }
  if (const char* e = kernel::limits_error(limits)) throw std::invalid_argument(e);
  impl_ = std::make_unique<Impl>(p, limits);
}

MaifModelInfo MaifRuntime::model() {
  MaifModelInfo m;
  m.available = true;
  m.name = Model::name;
  m.architecture = Model::architecture;
  m.weights_file = Model::weights_file;
  m.weights_sha256 = Model::weights_sha256;
  m.latent_size = Model::latent_size;
  m.image_size = Model::image_size;
  m.image_height = Model::image_height;
  m.image_width = Model::image_width;
  m.decoder_multiply_adds = Model::decoder_multiply_adds;
  return m;
}

MaifEncoders MaifRuntime::encoders() {
  MaifEncoders e;
  e.visual = layer_parameters<typename Model::visual_encoder>();
  e.proprio = layer_parameters<typename Model::proprio_encoder>();
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    e.q_mean[i] = Model::q_mean[i];
    e.q_std[i] = Model::q_std[i];
  }
  e.image_mean = Model::image_mean;
  e.image_std = Model::image_std;
  return e;
}

void MaifRuntime::reset(const float* z0, const float* q, const float* qdot) {
  impl_->kernel.reset(impl_->state, z0, sensors(q, qdot));
}

void MaifRuntime::warm_up(const float* q, const float* qdot, const float* image, int iterations) {
  impl_->kernel.warm_up(impl_->state, impl_->workspace, sensors(q, qdot), image, iterations);
}

MaifStepResult MaifRuntime::step(const float* q, const float* qdot, const float* image, const float* q_goal,
                                 const float* goal_image, bool new_frame) {
  return to_result(
      impl_->kernel.step(impl_->state, impl_->workspace, sensors(q, qdot), image, goal(q_goal, goal_image), new_frame));
}

MaifStepResult MaifRuntime::imagine(const float* q_goal, const float* goal_image) {
  return to_result(impl_->kernel.imagine(impl_->state, impl_->workspace, goal(q_goal, goal_image)));
}

const float* MaifRuntime::predicted_image() const { return impl_->workspace.visual.output(); }

#else

struct MaifRuntime::Impl {};
MaifRuntime::MaifRuntime(const MaifRuntimeParameters&) {
  throw std::runtime_error("controller 'maif' needs data/weights/mvae128.safetensors at build time");
}
MaifModelInfo MaifRuntime::model() { return {}; }
MaifEncoders MaifRuntime::encoders() { return {}; }
void MaifRuntime::reset(const float*, const float*, const float*) {}
void MaifRuntime::warm_up(const float*, const float*, const float*, int) {}
MaifStepResult MaifRuntime::step(const float*, const float*, const float*, const float*, const float*, bool) {
  return {};
}
MaifStepResult MaifRuntime::imagine(const float*, const float*) { return {}; }
const float* MaifRuntime::predicted_image() const { return nullptr; }

#endif

MaifRuntime::~MaifRuntime() = default;

}  // namespace maif::app
