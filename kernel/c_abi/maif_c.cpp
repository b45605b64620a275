// The C interface (maif/maif.h): errors, limits, PAIF and BPC. Built with -fno-exceptions -fno-rtti;
// no heap, no globals (the blocks are the caller's memory, built with placement new).
#include <new>

#include "c_abi_common.hpp"
#include "maif/kernel/bpc.hpp"
#include "maif/kernel/paif.hpp"

namespace {

using namespace maif::c_abi;
namespace k = maif::kernel;

// These instantiations are this library's own (internal linkage, paif.hpp): a program that also
// instantiates Paif<float, 7> with other flags (-march=native, FMA contraction) keeps both copies,
// instead of the linker keeping one of them for both.
struct PinnedBuild {};

struct PaifBlock {
  std::uint32_t magic;
  bool started = false;
  k::Paif<float, MAIF_JOINTS, PinnedBuild> controller;
  k::PaifState<float, MAIF_JOINTS> state{};
  PaifBlock(const k::PaifParameters<float, MAIF_JOINTS>& p, const k::JointLimits<float, MAIF_JOINTS>& l)
      : magic(paif_magic), controller(p, l) {}
};

struct BpcBlock {
  std::uint32_t magic;
  bool started = false;
  k::Bpc<float, MAIF_JOINTS, PinnedBuild> controller;
  k::BpcState<float, MAIF_JOINTS> state{};
  BpcBlock(const k::BpcParameters<float, MAIF_JOINTS>& p, const k::JointLimits<float, MAIF_JOINTS>& l)
      : magic(bpc_magic), controller(p, l) {}
};

k::PaifParameters<float, MAIF_JOINTS> to_parameters(const maif_paif_params& c) {
  k::PaifParameters<float, MAIF_JOINTS> p;
  p.var_q = to_vector(c.var_q);
  p.var_qdot = to_vector(c.var_qdot);
  p.var_mu = to_vector(c.var_mu);
  p.var_muprime = to_vector(c.var_muprime);
  p.k_mu = c.k_mu;
  p.k_a = c.k_a;
  p.dt = c.dt;
  p.hold_action_at_limits = c.hold_action_at_limits != 0;
  return p;
}

k::BpcParameters<float, MAIF_JOINTS> to_parameters(const maif_bpc_params& c) {
  return {to_vector(c.stiffness), to_vector(c.damping), c.dt, c.goal_time_constant};
}

template <class Block>
Block* block_of(void* handle, std::uint32_t magic) {
  Block* b = static_cast<Block*>(handle);
  return b && b->magic == magic ? b : nullptr;
}

// init, reset and step of PAIF and BPC differ only in the block, its magic and the parameters' check.
template <class Block, class Params, class Handle>
maif_error init_block(void* memory, size_t size, const Params* params, const maif_limits* limits, Handle** handle,
                      const char* (*params_check)(const Params*)) {
  const maif_error e = check_block(memory, size, sizeof(Block), alignof(Block), params, limits, handle);
  if (e != MAIF_OK) return e;
  if (params_check(params)) return MAIF_E_PARAMETERS;
  *handle = reinterpret_cast<Handle*>(new (memory) Block(to_parameters(*params), to_limits(*limits)));
  return MAIF_OK;
}

template <class Block>
maif_error reset_block(void* handle, const maif_sensors* initial, std::uint32_t magic) {
  Block* b = block_of<Block>(handle, magic);
  if (!handle || !initial) return MAIF_E_NULL;
  if (!b) return MAIF_E_NOT_INITIALISED;
  b->started = !b->controller.reset(b->state, to_sensors(*initial)).fault();
  return b->started ? MAIF_OK : MAIF_E_NON_FINITE;
}

template <class Block>
maif_error step_block(void* handle, const maif_sensors* sensors, const float* goal, maif_output* out,
                      std::uint32_t magic) {
  Block* b = block_of<Block>(handle, magic);
  if (!handle || !sensors || !goal || !out) return MAIF_E_NULL;
  if (!b) return MAIF_E_NOT_INITIALISED;
  *out = maif_output{};
  if (!b->started) return MAIF_E_NOT_RESET;
  const auto r = b->controller.step(b->state, to_sensors(*sensors), to_vector(goal));
  from_vector(r.torque, out->torque);
  out->fault = fault_word(r.status);
  if constexpr (requires { r.free_energy; }) out->free_energy = r.free_energy;  // BPC has none: 0
  return MAIF_OK;
}

}  // namespace

extern "C" {

const char* maif_error_string(maif_error error) {
  switch (error) {
    case MAIF_OK: return "ok";
    case MAIF_E_NULL: return "a required pointer argument is NULL";
    case MAIF_E_ALIGNMENT: return "memory is not aligned to the controller's alignment";
    case MAIF_E_SIZE: return "memory is smaller than the controller's size";
    case MAIF_E_PARAMETERS: return "parameters rejected";
    case MAIF_E_LIMITS: return "limits rejected";
    case MAIF_E_NOT_INITIALISED: return "handle is not an initialised controller of this kind";
    case MAIF_E_NOT_RESET: return "step before a successful reset";
    case MAIF_E_NON_FINITE: return "reset with a non-finite sensor value or image";
    case MAIF_E_VERSION: return "the model was built for another MAIF_ABI_VERSION";
  }
  return "unknown maif_error";
}

void maif_limits_panda(maif_limits* limits) {
  if (!limits) return;
  const auto l = k::panda_joint_limits<float>();
  from_vector(l.tau_max, limits->tau_max);
  from_vector(l.dtau_max, limits->dtau_max);
}

const char* maif_limits_check(const maif_limits* limits) {
  if (!limits) return "limits pointer is NULL";
  return k::limits_error(to_limits(*limits));
}

// ---- PAIF ----

void maif_paif_default_params(maif_paif_params* params) {
  if (!params) return;
  const k::PaifParameters<float, MAIF_JOINTS> p;
  from_vector(p.var_q, params->var_q);
  from_vector(p.var_qdot, params->var_qdot);
  from_vector(p.var_mu, params->var_mu);
  from_vector(p.var_muprime, params->var_muprime);
  params->k_mu = p.k_mu;
  params->k_a = p.k_a;
  params->dt = p.dt;
  params->hold_action_at_limits = p.hold_action_at_limits ? 1 : 0;
}

const char* maif_paif_params_check(const maif_paif_params* params) {
  if (!params) return "parameters pointer is NULL";
  return k::parameters_error(to_parameters(*params));
}

size_t maif_paif_size(void) { return sizeof(PaifBlock); }
size_t maif_paif_align(void) { return alignof(PaifBlock); }

maif_error maif_paif_init(void* memory, size_t size, const maif_paif_params* params, const maif_limits* limits,
                          maif_paif** handle) {
  return init_block<PaifBlock>(memory, size, params, limits, handle, maif_paif_params_check);
}

maif_error maif_paif_reset(maif_paif* handle, const maif_sensors* initial) {
  return reset_block<PaifBlock>(handle, initial, paif_magic);
}

maif_error maif_paif_step(maif_paif* handle, const maif_sensors* sensors, const float goal[MAIF_JOINTS],
                          maif_output* out) {
  return step_block<PaifBlock>(handle, sensors, goal, out, paif_magic);
}

// ---- BPC ----

void maif_bpc_default_params(maif_bpc_params* params) {
  if (!params) return;
  const auto p = k::libfranka_joint_impedance<float>();
  from_vector(p.stiffness, params->stiffness);
  from_vector(p.damping, params->damping);
  params->dt = p.dt;
  params->goal_time_constant = p.goal_time_constant;
}

const char* maif_bpc_params_check(const maif_bpc_params* params) {
  if (!params) return "parameters pointer is NULL";
  return k::parameters_error(to_parameters(*params));
}

size_t maif_bpc_size(void) { return sizeof(BpcBlock); }
size_t maif_bpc_align(void) { return alignof(BpcBlock); }

maif_error maif_bpc_init(void* memory, size_t size, const maif_bpc_params* params, const maif_limits* limits,
                          maif_bpc** handle) {
  return init_block<BpcBlock>(memory, size, params, limits, handle, maif_bpc_params_check);
}

maif_error maif_bpc_reset(maif_bpc* handle, const maif_sensors* initial) {
  return reset_block<BpcBlock>(handle, initial, bpc_magic);
}

maif_error maif_bpc_step(maif_bpc* handle, const maif_sensors* sensors, const float goal[MAIF_JOINTS],
                          maif_output* out) {
  return step_block<BpcBlock>(handle, sensors, goal, out, bpc_magic);
}

}  // extern "C"

// ---- MAIF: the checks, then the model's own operations ----
namespace {
maif::c_abi::MaifBlockHeader* maif_header(maif_maif* handle) {
  auto* h = reinterpret_cast<maif::c_abi::MaifBlockHeader*>(handle);
  return h && h->magic == maif::c_abi::maif_magic && h->model ? h : nullptr;
}
// Only a descriptor of this MAIF_ABI_VERSION has the operations where this library reads them (its first
// member, the version, is where every version keeps it).
bool usable(const maif_model* model) { return model && model->abi_version == MAIF_ABI_VERSION; }
}  // namespace

extern "C" {

void maif_maif_model_info_get(const maif_model* model, maif_model_info* info) {
  if (usable(model) && info) model->info(info);
}
void maif_maif_default_params(const maif_model* model, maif_maif_params* params) {
  if (usable(model) && params) model->default_params(params);
}
void maif_maif_tuned_params(const maif_model* model, maif_maif_params* params, float dt) {
  if (usable(model) && params) model->tuned_params(params, dt);
}
const char* maif_maif_params_check(const maif_model* model, const maif_maif_params* params) {
  if (!model) return "model pointer is NULL";
  if (!usable(model)) return "the model was built for another MAIF_ABI_VERSION";
  if (!params) return "parameters pointer is NULL";
  return model->params_check(params);
}
size_t maif_maif_size(const maif_model* model) { return usable(model) ? model->size : 0; }
size_t maif_maif_align(const maif_model* model) { return usable(model) ? model->align : 0; }

maif_error maif_maif_init(const maif_model* model, void* memory, size_t size, const maif_maif_params* params,
                          const maif_limits* limits, maif_maif** handle) {
  if (!model) return MAIF_E_NULL;
  if (!usable(model)) return MAIF_E_VERSION;
  const maif_error e = check_block(memory, size, model->size, model->align, params, limits, handle);
  if (e != MAIF_OK) return e;
  if (model->params_check(params)) return MAIF_E_PARAMETERS;
  return model->init(model, memory, params, limits, handle);
}

maif_error maif_maif_reset_with_noise(maif_maif* handle, const maif_sensors* initial, const float* image,
                                      uint32_t warm_up_iterations, float joint_noise_sd) {
  if (!handle || !initial) return MAIF_E_NULL;
  maif::c_abi::MaifBlockHeader* h = maif_header(handle);
  if (!h) return MAIF_E_NOT_INITIALISED;
  return h->model->reset(handle, initial, image, warm_up_iterations, joint_noise_sd);
}

maif_error maif_maif_reset(maif_maif* handle, const maif_sensors* initial, const float* image,
                           uint32_t warm_up_iterations) {
  return maif_maif_reset_with_noise(handle, initial, image, warm_up_iterations, 0.0f);
}

maif_error maif_maif_step(maif_maif* handle, const maif_sensors* sensors, const float* image,
                          const float goal_q[MAIF_JOINTS], const float* goal_image, int new_frame,
                          maif_maif_output* out) {
  if (!handle || !sensors || !goal_q || !out) return MAIF_E_NULL;
  maif::c_abi::MaifBlockHeader* h = maif_header(handle);
  if (!h) return MAIF_E_NOT_INITIALISED;
  *out = maif_maif_output{};
  return h->model->step(handle, sensors, image, goal_q, goal_image, new_frame, out);
}

}  // extern "C"
