#include "maif_runtime.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

#if defined(MAIF_MODEL_HEADER)
#include "maif/kernel/maif.hpp"
#include "maif/kernel/maif_fixed.hpp"
#include MAIF_MODEL_HEADER
#endif

namespace maif::app {

#if defined(MAIF_MODEL_HEADER)

using Model = MAIF_MODEL_TYPE;
using Kernel = kernel::Maif<float, Model>;
static_assert(kernel::MaifStartupModel<Model>);
static_assert(Model::joint_count == kMaifJoints);

using Q = kernel::Q15_16;
// Whether the compiled-in model carries its int16 decoders (maif-codegen --quantize int16).
inline constexpr bool kModelQuantized = kernel::QuantizedMaifModel<Model>;
// Its int8 form (maif-codegen --quantize int16,int8: struct <model>_q8, the same header), if built.
#if defined(MAIF_MODEL_Q8_TYPE)
using Model8 = MAIF_MODEL_Q8_TYPE;
inline constexpr bool kModel8 = kernel::QuantizedMaifModel<Model8>;
static_assert(!kModel8 || Model8::quantized_weight_bits == 8);
#else
using Model8 = Model;  // a placeholder type, never constructed
inline constexpr bool kModel8 = false;
#endif

namespace {

struct FloatBundle {
  Kernel kernel;
  typename Kernel::State state{};
  typename Kernel::Workspace workspace{};
  // visual_slices > 1: the kernel reads the images of the step that starts a sequence during the
  // sequence's later steps (maif.hpp's caller contract), while the loop rewrites its frame and goal
  // image buffers in place; these copies, taken on a starting step, stay unchanged meanwhile.
  std::vector<float> sequence_image, sequence_goal_image;
  FloatBundle(const kernel::MaifParameters<float, Model>& p, const kernel::JointLimits<float, kMaifJoints>& l)
      : kernel(p, l) {
    if (p.visual_slices > 1) {
      sequence_image.resize(Model::image_size);
      sequence_goal_image.resize(Model::image_size);
    }
  }
  // The images to pass this step: the caller's when unsliced, else the copies (refreshed on a step
  // that may start a sequence; images of other steps are not read).
  void sequence_images(const float*& image, const float*& goal_image) {
    if (sequence_image.empty()) return;
    if (state.visual_phase == 0 && !state.visual_sequence.active) {
      if (image) std::copy(image, image + Model::image_size, sequence_image.begin());
      if (goal_image) std::copy(goal_image, goal_image + Model::image_size, sequence_goal_image.begin());
    }
    image = image ? sequence_image.data() : nullptr;
    goal_image = goal_image ? sequence_goal_image.data() : nullptr;
  }
};

const Q* fixed_image(const float* image, std::vector<Q>& out);  // below: a Q15.16 copy, or nullptr

// The fixed-point kernel and the Q15.16 copies of the images it reads (converted per call).
template <class M, bool = kernel::QuantizedMaifModel<M>>
struct FixedBundle {};
template <class M>
struct FixedBundle<M, true> {
  using K = kernel::Maif<Q, M>;
  K kernel;
  typename K::State state{};
  typename K::Workspace workspace{};
  std::vector<Q> image = std::vector<Q>(M::image_size), goal_image = std::vector<Q>(M::image_size);
  std::vector<float> predicted = std::vector<float>(M::image_size);
  FixedBundle(const kernel::MaifParameters<Q, M>& p, const kernel::JointLimits<Q, kMaifJoints>& l) : kernel(p, l) {}
  // The Q15.16 copy of an image to pass this step. visual_slices > 1: while a sequence is in flight the
  // kernel reads the copies made on its starting step (maif.hpp's caller contract) and no other images,
  // so they are left as they are; otherwise converted now.
  const Q* image_for_step(const float* in, std::vector<Q>& out) const {
    if (!in) return nullptr;
    if (kernel.parameters().visual_slices > 1 && state.visual_sequence.active) return out.data();
    return fixed_image(in, out);
  }
};

}  // namespace

struct MaifRuntime::Impl {
  std::unique_ptr<FloatBundle> f;
  std::unique_ptr<FixedBundle<Model>> q;    // q16: int16 decoders
  std::unique_ptr<FixedBundle<Model8>> q8;  // q8: int8 decoders, the same Q15.16 law
};

namespace {
// Calls fn(bundle) with the fixed-point bundle that exists (q16 or q8); nothing when float runs.
template <class Fn>
void visit_fixed(MaifRuntime::Impl& impl, Fn&& fn) {
  if constexpr (kModelQuantized) {
    if (impl.q) {
      fn(*impl.q);
      return;
    }
  }
  if constexpr (kModel8) {
    if (impl.q8) fn(*impl.q8);
  }
}
}  // namespace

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

// Host-side conversions for the fixed-point kernel.
template <class Out>
MaifStepResult fixed_result(const Out& o) {
  MaifStepResult r;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    r.torque[i] = static_cast<float>(double(o.torque[i]));
    r.mu[i] = static_cast<float>(double(o.mu[i]));
  }
  r.image_error = static_cast<float>(double(o.image_error));
  r.goal_image_error = static_cast<float>(double(o.goal_image_error));
  r.free_energy = static_cast<float>(double(o.free_energy));
  r.fault = o.status.fault();
  return r;
}
kernel::JointSensors<Q, kMaifJoints> fixed_sensors(const float* q, const float* qdot) {
  kernel::JointSensors<Q, kMaifJoints> s;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    s.q[i] = Q(q[i]);
    s.qdot[i] = Q(qdot[i]);
  }
  return s;
}
const Q* fixed_image(const float* image, std::vector<Q>& out) {
  if (!image) return nullptr;
  for (std::size_t p = 0; p < out.size(); ++p) out[p] = Q(image[p]);
  return out.data();
}
kernel::MaifGoal<Q, kMaifJoints> fixed_goal(const float* q_goal, const Q* goal_image) {
  kernel::MaifGoal<Q, kMaifJoints> g;
  for (std::size_t i = 0; i < kMaifJoints; ++i) g.q[i] = Q(q_goal[i]);
  g.image = goal_image;
  return g;
}
}  // namespace

namespace {
// The kernel parameters over model M (the float one, or its int8 form) from the runtime's.
template <class M>
kernel::MaifParameters<float, M> runtime_parameters(const MaifRuntimeParameters& in) {
  kernel::MaifParameters<float, M> p = kernel::tuned_parameters<float, M>(in.tuning, in.dt);
  p.visual_period = in.visual_period;
  p.visual_slices = in.visual_slices;
  return p;
}

// The fixed-point kernel over model M (int16 or int8 decoders) from the float parameters, each
// converted to its Q format once; `label` prefixes the errors.
template <class M>
std::unique_ptr<FixedBundle<M>> make_fixed(const MaifRuntimeParameters& in,
                                           const kernel::JointLimits<float, kMaifJoints>& limits, const char* label) {
  const kernel::MaifParameters<Q, M> pq = kernel::fixed_parameters<Q>(runtime_parameters<M>(in));
  if (const char* e = kernel::fixed_parameters_error(pq)) throw std::invalid_argument(std::string(label) + ": " + e);
  kernel::JointLimits<Q, kMaifJoints> lq;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    lq.tau_max[i] = Q(limits.tau_max[i]);
    lq.dtau_max[i] = Q(limits.dtau_max[i]);
  }
  if (const char* e = kernel::limits_error(lq)) throw std::invalid_argument(std::string(label) + ": " + e);
  auto b = std::make_unique<FixedBundle<M>>(pq, lq);
  if (!b->kernel.constants_finite())
    throw std::invalid_argument(std::string(label) +
                                ": a step constant (dt z_rate k_q, dt z_rate k_v / c, dt k_a) is outside Q4.27");
  return b;
}
}  // namespace

MaifRuntime::MaifRuntime(const MaifRuntimeParameters& in) {
  const kernel::MaifParameters<float, Model> p = runtime_parameters<Model>(in);
  if (const char* e = kernel::parameters_error(p)) throw std::invalid_argument(e);
  kernel::JointLimits<float, kMaifJoints> limits;
  for (std::size_t i = 0; i < kMaifJoints; ++i) {
    limits.tau_max[i] = in.tau_max[i];
    limits.dtau_max[i] = in.dtau_max;
  }
  if (const char* e = kernel::limits_error(limits)) throw std::invalid_argument(e);
  impl_ = std::make_unique<Impl>();
  if (in.precision == MaifPrecision::float32) {
    impl_->f = std::make_unique<FloatBundle>(p, limits);
    return;
  }
  if (in.precision == MaifPrecision::q16) {
    if constexpr (kModelQuantized) {
      impl_->q = make_fixed<Model>(in, limits, "q16");
    } else {
      throw std::invalid_argument("--precision q16 needs a model generated with maif-codegen --quantize int16");
    }
  } else {
    if constexpr (kModel8) {
      impl_->q8 = make_fixed<Model8>(in, limits, "q8");
    } else {
      throw std::invalid_argument("--precision q8 needs a model generated with maif-codegen --quantize int16,int8");
    }
  }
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
  m.camera_supersampling = Model::camera_supersampling;
  m.hand = Model::hand;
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
  if (impl_->f) {
    impl_->f->kernel.reset(impl_->f->state, z0, sensors(q, qdot));
    return;
  }
  visit_fixed(*impl_, [&](auto& b) {
    std::vector<Q> z(Model::latent_size);
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = Q(z0[i]);
    b.kernel.reset(b.state, z.data(), fixed_sensors(q, qdot));
  });
}

void MaifRuntime::warm_up(const float* q, const float* qdot, const float* image, int iterations) {
  if (impl_->f) {
    impl_->f->kernel.warm_up(impl_->f->state, impl_->f->workspace, sensors(q, qdot), image, iterations);
    return;
  }
  visit_fixed(*impl_, [&](auto& b) {
    b.kernel.warm_up(b.state, b.workspace, fixed_sensors(q, qdot), fixed_image(image, b.image), iterations);
  });
}

MaifStepResult MaifRuntime::step(const float* q, const float* qdot, const float* image, const float* q_goal,
                                 const float* goal_image, bool new_frame) {
  if (impl_->f) {
    impl_->f->sequence_images(image, goal_image);
    return to_result(impl_->f->kernel.step(impl_->f->state, impl_->f->workspace, sensors(q, qdot), image,
                                           goal(q_goal, goal_image), new_frame));
  }
  MaifStepResult r;
  visit_fixed(*impl_, [&](auto& b) {
    r = fixed_result(b.kernel.step(b.state, b.workspace, fixed_sensors(q, qdot), b.image_for_step(image, b.image),
                                   fixed_goal(q_goal, b.image_for_step(goal_image, b.goal_image)), new_frame));
  });
  return r;
}

MaifStepResult MaifRuntime::imagine(const float* q_goal, const float* goal_image) {
  if (impl_->f) {
    const float* no_image = nullptr;
    impl_->f->sequence_images(no_image, goal_image);
    return to_result(impl_->f->kernel.imagine(impl_->f->state, impl_->f->workspace, goal(q_goal, goal_image)));
  }
  MaifStepResult r;
  visit_fixed(*impl_, [&](auto& b) {
    r = fixed_result(b.kernel.imagine(b.state, b.workspace, fixed_goal(q_goal, b.image_for_step(goal_image, b.goal_image))));
  });
  return r;
}

const float* MaifRuntime::predicted_image() const {
  if (impl_->f) return impl_->f->workspace.visual.output();
  const float* predicted = nullptr;
  visit_fixed(*impl_, [&](auto& b) {
    // The integer workspace holds the last VJP's cotangent, not g_v(z): decode the current belief.
    if (!b.kernel.decode_image(b.state, b.workspace)) return;
    for (std::size_t p = 0; p < b.predicted.size(); ++p)
      b.predicted[p] = static_cast<float>(std::ldexp(static_cast<double>(b.workspace.visual.output()[p]), -Q::fraction_bits));
    predicted = b.predicted.data();
  });
  return predicted;
}

double MaifRuntime::latent_max_abs() const {
  double m = 0.0;
  if (impl_->f) {
    for (const auto& z : impl_->f->state.z) m = std::max(m, std::abs(static_cast<double>(z)));
    return m;
  }
  visit_fixed(*impl_, [&](auto& b) {
    for (const auto& z : b.state.z) m = std::max(m, std::abs(static_cast<double>(z)));
  });
  return m;
}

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
double MaifRuntime::latent_max_abs() const { return 0.0; }

#endif

MaifRuntime::~MaifRuntime() = default;

}  // namespace maif::app
