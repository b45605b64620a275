#pragma once
// What the C interface's translation units share: conversions between maif.h's plain structs and the
// kernel's types, and the block check every entry point does first. Internal (not installed).
#include <cstddef>
#include <cstdint>

#include "maif/kernel/control_output.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/maif.h"

namespace maif::c_abi {

using Vector = kernel::JointVector<float, MAIF_JOINTS>;
using Sensors = kernel::JointSensors<float, MAIF_JOINTS>;

inline Vector to_vector(const float* v) {
  Vector out{};
  for (std::size_t i = 0; i < MAIF_JOINTS; ++i) out[i] = v[i];
  return out;
}
inline void from_vector(const Vector& v, float* out) {
  for (std::size_t i = 0; i < MAIF_JOINTS; ++i) out[i] = v[i];
}
inline Sensors to_sensors(const maif_sensors& s) { return {to_vector(s.q), to_vector(s.qdot)}; }
inline kernel::JointLimits<float, MAIF_JOINTS> to_limits(const maif_limits& l) {
  return {to_vector(l.tau_max), to_vector(l.dtau_max)};
}
inline std::uint32_t fault_word(const kernel::SafetyStatus& s) {
  return (s.non_finite_input ? MAIF_FAULT_NON_FINITE_INPUT : 0u) |
         (s.non_finite_command ? MAIF_FAULT_NON_FINITE_COMMAND : 0u) | (s.saturated ? MAIF_LIMIT_SATURATED : 0u) |
         (s.rate_limited ? MAIF_LIMIT_RATE : 0u);
}

// Every block starts with a magic word that names its controller, so that a handle from another
// controller's init, or memory never initialised, is refused instead of being run.
inline constexpr std::uint32_t paif_magic = 0x4d504146u;  // "MPAF"
inline constexpr std::uint32_t bpc_magic = 0x4d425043u;   // "MBPC"
inline constexpr std::uint32_t maif_magic = 0x4d4d4146u;  // "MMAF"

// The checks of an init call: pointers, size, alignment, limits. MAIF_OK when the block may be built.
inline maif_error check_block(const void* memory, std::size_t size, std::size_t need, std::size_t align,
                              const void* params, const maif_limits* limits, const void* handle) {
  if (!memory || !params || !limits || !handle) return MAIF_E_NULL;
  if (reinterpret_cast<std::uintptr_t>(memory) % align != 0) return MAIF_E_ALIGNMENT;
  if (size < need) return MAIF_E_SIZE;
  if (kernel::limits_error(to_limits(*limits))) return MAIF_E_LIMITS;
  return MAIF_OK;
}

// The first members of every MAIF block, whatever its model: the dispatcher reads the model here.
struct MaifBlockHeader {
  std::uint32_t magic;
  const maif_model* model;
};

}  // namespace maif::c_abi

// What a model's descriptor holds (maif.h keeps it opaque): its operations, all over one block type.
struct maif_model {
  std::uint32_t abi_version;
  void (*info)(maif_model_info*);
  void (*default_params)(maif_maif_params*);
  void (*tuned_params)(maif_maif_params*, float);
  const char* (*params_check)(const maif_maif_params*);
  std::size_t size, align;
  maif_error (*init)(const maif_model*, void*, const maif_maif_params*, const maif_limits*, maif_maif**);
  maif_error (*reset)(maif_maif*, const maif_sensors*, const float*, std::uint32_t, float joint_noise_sd);
  maif_error (*step)(maif_maif*, const maif_sensors*, const float*, const float*, const float*, int,
                     maif_maif_output*);
};
