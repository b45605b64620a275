// The MAIF part of the C interface (maif/maif.h) for one generated model, compiled once per model:
// MAIF_C_MODEL_HEADER names its header ("maif/model/<ident>.hpp") and MAIF_C_MODEL its struct
// (maif::model::<ident>); maif_add_c_model() (cmake/maif_model.cmake) sets both and generates
// "maif/model/<ident>.h", which declares the one symbol defined here, the constant descriptor
// maif_model_<ident>. The decoders run the fast path; built, like maif_c.cpp, with -ffp-contract=off
// and without -march, so that its float results are the same bits on x86-64 and on a Cortex-M7 (the
// golden traces, data/golden/).
#include <new>
#include <tuple>
#include <type_traits>

#include "c_abi_common.hpp"
#include "maif/kernel/encoder.hpp"
#include "maif/kernel/maif.hpp"
#include MAIF_C_MODEL_HEADER

namespace {

using namespace maif::c_abi;
namespace k = maif::kernel;

// The model as this library instantiates the kernel over it: every layer type wrapped in a type of
// this anonymous namespace, so that every kernel template instantiated here (Maif, the decoders'
// layer functions, the encoders) has internal linkage. Without it, a program that also runs the
// kernel over the same model with other flags (the app's -O3 -march=native path) would share one
// copy of, e.g., decoder_forward<fast, float, layers> between both, whichever the linker kept: an
// ODR violation that silently changes the C interface's bits (tests/golden links both to check).
template <class L>
struct Local : L {};
template <class Tuple>
struct LocalLayers;
template <class... L>
struct LocalLayers<std::tuple<L...>> {
  using type = std::tuple<Local<L>...>;
};
struct Model : maif::model::MAIF_C_MODEL {
  using Generated = maif::model::MAIF_C_MODEL;
  using visual_decoder = typename LocalLayers<Generated::visual_decoder>::type;
  using proprio_decoder = typename LocalLayers<Generated::proprio_decoder>::type;
  using visual_encoder = typename LocalLayers<Generated::visual_encoder>::type;
  using proprio_encoder = typename LocalLayers<Generated::proprio_encoder>::type;
};
using Controller = k::Maif<float, Model, k::DecoderPath::fast>;
using Parameters = k::MaifParameters<float, Model>;

using Encoder = k::EncoderWorkspace<float, Model>;

// The encoders' workspace and the controller's share one region of the block: the encoders run only in
// reset, to compute z0, before the controller's workspace is first used, so reset builds the one, then
// the other over it (both are arrays of floats: trivially destructible, nothing to end). For mvae128 this
// saves the encoders' 262 KB of the block's RAM.
struct MaifBlock {
  MaifBlockHeader header;
  bool started = false;
  Controller controller;
  Controller::State state{};
  alignas(Controller::Workspace) alignas(Encoder)
      unsigned char shared[sizeof(Controller::Workspace) > sizeof(Encoder) ? sizeof(Controller::Workspace) : sizeof(Encoder)];
  MaifBlock(const maif_model* model, const Parameters& p, const k::JointLimits<float, MAIF_JOINTS>& l)
      : header{maif_magic, model}, controller(p, l) {
    new (shared) Controller::Workspace{};
  }
  Controller::Workspace& workspace() { return *std::launder(reinterpret_cast<Controller::Workspace*>(shared)); }
  // Ends the workspace's lifetime: call workspace_again() before the controller runs.
  Encoder& encoder_over_workspace() { return *new (shared) Encoder{}; }
  void workspace_again() { new (shared) Controller::Workspace{}; }
};
static_assert(std::is_trivially_destructible_v<Controller::Workspace> && std::is_trivially_destructible_v<Encoder>,
              "the encoder and controller workspaces share storage without destructors");

Parameters to_parameters(const maif_maif_params& c) {
  Parameters p;
  p.k_q = c.k_q;
  p.k_v = c.k_v;
  p.z_rate = c.z_rate;
  p.var_q = to_vector(c.var_q);
  p.pixel_weighting = c.pixel_weighting == MAIF_PIXEL_INVERSE_VARIANCE ? k::PixelWeighting::inverse_variance
                                                                       : k::PixelWeighting::std_mask;
  p.visual_mask_scale = c.visual_mask_scale;
  p.var_v_min = c.var_v_min;
  p.visual_period = c.visual_period;
  p.visual_slices = c.visual_slices == 0 ? 1 : c.visual_slices;  // 0: a caller that zero-fills the struct
  p.k_a_v = c.k_a_v;
  p.var_qdot = to_vector(c.var_qdot);
  p.var_mu = to_vector(c.var_mu);
  p.var_muprime = to_vector(c.var_muprime);
  p.k_mu = c.k_mu;
  p.k_a = c.k_a;
  p.dt = c.dt;
  p.hold_action_at_limits = c.hold_action_at_limits != 0;
  return p;
}

void from_parameters(const Parameters& p, maif_maif_params* c) {
  c->k_q = p.k_q;
  c->k_v = p.k_v;
  c->z_rate = p.z_rate;
  from_vector(p.var_q, c->var_q);
  c->pixel_weighting =
      p.pixel_weighting == k::PixelWeighting::inverse_variance ? MAIF_PIXEL_INVERSE_VARIANCE : MAIF_PIXEL_STD_MASK;
  c->visual_mask_scale = p.visual_mask_scale;
  c->var_v_min = p.var_v_min;
  c->visual_period = p.visual_period;
  c->visual_slices = p.visual_slices;
  c->k_a_v = p.k_a_v;
  from_vector(p.var_qdot, c->var_qdot);
  from_vector(p.var_mu, c->var_mu);
  from_vector(p.var_muprime, c->var_muprime);
  c->k_mu = p.k_mu;
  c->k_a = p.k_a;
  c->dt = p.dt;
  c->hold_action_at_limits = p.hold_action_at_limits ? 1 : 0;
}

void info(maif_model_info* out) {
  // The generated model's names are string_views over literals: NUL-terminated.
  out->name = Model::name.data();
  out->architecture = Model::architecture.data();
  out->weights_sha256 = Model::weights_sha256.data();
  out->image_height = static_cast<std::uint32_t>(Model::image_height);
  out->image_width = static_cast<std::uint32_t>(Model::image_width);
  out->latent_size = static_cast<std::uint32_t>(Model::latent_size);
  out->joint_noise_input = k::uses_precision_fusion<Model> ? 1 : 0;
}

void default_params(maif_maif_params* params) { from_parameters(Parameters{}, params); }

void tuned_params(maif_maif_params* params, float dt) {
  from_parameters(k::tuned_parameters<float, Model>(k::MaifTuning<float>{}, dt), params);
}

const char* params_check(const maif_maif_params* params) { return k::parameters_error(to_parameters(*params)); }

// The dispatcher (maif_c.cpp) has checked the pointers, size, alignment, limits and parameters.
maif_error init(const maif_model* model, void* memory, const maif_maif_params* params, const maif_limits* limits,
                maif_maif** handle) {
  *handle = reinterpret_cast<maif_maif*>(new (memory) MaifBlock(model, to_parameters(*params), to_limits(*limits)));
  return MAIF_OK;
}

maif_error reset(maif_maif* handle, const maif_sensors* initial, const float* image, std::uint32_t warm_up,
                 float joint_noise_sd) {
  MaifBlock* b = reinterpret_cast<MaifBlock*>(handle);
  b->started = false;
  // NaN fails both comparisons, +Inf the second (0x1.fffffep127 is the largest finite float).
  if (!(joint_noise_sd >= 0.0f) || !(joint_noise_sd <= 0x1.fffffep127f)) return MAIF_E_PARAMETERS;
  const Sensors sensors = to_sensors(*initial);
  float z0[Model::latent_size];
  // A non-finite z0 faults reset.
  k::encode_latent<float, Model>(sensors.q.data(), image, b->encoder_over_workspace(), z0, joint_noise_sd);
  b->workspace_again();
  if (b->controller.reset(b->state, z0, sensors).fault()) return MAIF_E_NON_FINITE;
  if (b->controller.warm_up(b->state, b->workspace(), sensors, image, static_cast<int>(warm_up)).fault())
    return MAIF_E_NON_FINITE;
  b->started = true;
  return MAIF_OK;
}

maif_error step(maif_maif* handle, const maif_sensors* sensors, const float* image, const float* goal_q,
                const float* goal_image, int new_frame, maif_maif_output* out) {
  MaifBlock* b = reinterpret_cast<MaifBlock*>(handle);
  if (!b->started) return MAIF_E_NOT_RESET;
  const k::MaifGoal<float, MAIF_JOINTS> goal{to_vector(goal_q), goal_image};
  const auto r = b->controller.step(b->state, b->workspace(), to_sensors(*sensors), image, goal, new_frame != 0);
  from_vector(r.torque, out->torque);
  out->fault = fault_word(r.status);
  out->free_energy = r.free_energy;
  from_vector(r.mu, out->mu);
  from_vector(r.mu_prime, out->mu_prime);
  out->image_error = r.image_error;
  out->goal_image_error = r.goal_image_error;
  out->visual_updated = r.visual_updated ? 1 : 0;
  return MAIF_OK;
}

}  // namespace

#define MAIF_C_CONCAT2(a, b) a##b
#define MAIF_C_CONCAT(a, b) MAIF_C_CONCAT2(a, b)

// The descriptor's name: maif_model_<ident>, or MAIF_C_SYMBOL where a second build of the same model
// (e.g. tests/golden's -march=native one) must sit next to it in one binary.
#ifndef MAIF_C_SYMBOL
#define MAIF_C_SYMBOL MAIF_C_CONCAT(maif_model_, MAIF_C_MODEL)
#endif

// Constant-initialised (every member a constant expression): read-only data, no constructor.
extern "C" const maif_model MAIF_C_SYMBOL = {
    MAIF_ABI_VERSION, info, default_params, tuned_params, params_check, sizeof(MaifBlock), alignof(MaifBlock),
    init, reset, step};
