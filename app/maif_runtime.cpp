#include "maif_runtime.hpp"

#include <stdexcept>

#if defined(MAIF_MODEL_HEADER)
#include "maif/kernel/maif.hpp"
#include MAIF_MODEL_HEADER
#endif

namespace maif::app {

#if defined(MAIF_MODEL_HEADER)

using Model = MAIF_MODEL_TYPE;
using Kernel = kernel::Maif<float, Model>;
static_assert(Model::joint_count == kMaifJoints);

struct MaifRuntime::Impl {
  kernel::MaifParameters<float, Model> parameters;
  Kernel kernel;
  typename Kernel::State state{};
  typename Kernel::Workspace workspace{};
  Impl(const kernel::MaifParameters<float, Model>& p, const kernel::JointLimits<float, kMaifJoints>& l)
      : parameters(p), kernel(p, l) {}
};

namespace {
MaifStepResult to_result(const typename Kernel::Output& o) {
  MaifStepResult r;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    r.torque[i] = o.torque[i];
    r.mu[i] = o.mu[i];
  }
  r.predicted_image = o.predicted_image;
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
}  // namespace

MaifRuntime::MaifRuntime(const MaifRuntimeParameters& in) {
  kernel::MaifParameters<float, Model> p;
  p.dt = in.dt;
  if (in.k_q >= 0) p.k_q = in.k_q;
  if (in.k_v >= 0) p.k_v = in.k_v;
  if (in.z_rate >= 0) p.z_rate = in.z_rate;
  if (in.k_a >= 0) p.k_a = in.k_a;
  if (in.k_mu >= 0) p.k_mu = in.k_mu;
  if (in.k_a_v >= 0) p.k_a_v = in.k_a_v;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    if (in.var_q >= 0) p.var_q[i] = in.var_q;
    if (in.var_qdot >= 0) p.var_qdot[i] = in.var_qdot;
    if (in.var_mu >= 0) p.var_mu[i] = in.var_mu;
    if (in.var_muprime >= 0) p.var_muprime[i] = in.var_muprime;
  }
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

float MaifRuntime::k_q() const { return impl_->parameters.k_q; }
float MaifRuntime::k_v() const { return impl_->parameters.k_v; }
float MaifRuntime::z_rate() const { return impl_->parameters.z_rate; }
float MaifRuntime::k_a() const { return impl_->parameters.k_a; }

void MaifRuntime::reset(const float* z0, const float* q, const float* qdot) {
  impl_->kernel.reset(impl_->state, z0, sensors(q, qdot));
}

void MaifRuntime::warm_up(const float* q, const float* qdot, const float* image, int iterations) {
  impl_->kernel.warm_up(impl_->state, impl_->workspace, sensors(q, qdot), image, iterations);
}

MaifStepResult MaifRuntime::step(const float* q, const float* qdot, const float* image, const float* q_goal,
                                 const float* goal_image, bool new_frame) {
  kernel::MaifGoal<float, kMaifJoints> g;
  for (std::size_t i = 0; i < kMaifJoints; ++i) g.q[i] = q_goal[i];
  g.image = goal_image;
  return to_result(impl_->kernel.step(impl_->state, impl_->workspace, sensors(q, qdot), image, g, new_frame));
}

MaifStepResult MaifRuntime::imagine(const float* q_goal, const float* goal_image) {
  kernel::MaifGoal<float, kMaifJoints> g;
  for (std::size_t i = 0; i < kMaifJoints; ++i) g.q[i] = q_goal[i];
  g.image = goal_image;
  return to_result(impl_->kernel.imagine(impl_->state, impl_->workspace, g));
}

#else

struct MaifRuntime::Impl {};
MaifRuntime::MaifRuntime(const MaifRuntimeParameters&) {
  throw std::runtime_error("controller 'maif' needs data/weights/mvae128.safetensors at build time");
}
MaifModelInfo MaifRuntime::model() { return {}; }
float MaifRuntime::k_q() const { return 0; }
float MaifRuntime::k_v() const { return 0; }
float MaifRuntime::z_rate() const { return 0; }
float MaifRuntime::k_a() const { return 0; }
void MaifRuntime::reset(const float*, const float*, const float*) {}
void MaifRuntime::warm_up(const float*, const float*, const float*, int) {}
MaifStepResult MaifRuntime::step(const float*, const float*, const float*, const float*, const float*, bool) {
  return {};
}
MaifStepResult MaifRuntime::imagine(const float*, const float*) { return {}; }

#endif

MaifRuntime::~MaifRuntime() = default;

}  // namespace maif::app
