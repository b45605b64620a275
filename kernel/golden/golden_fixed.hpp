#pragma once
// Fixed-point golden traces: the golden format (golden_format.hpp) for the Q15.16 PAIF and BPC
// (controllers 4 and 5). Every real in the file is the raw 32-bit integer of its Q format
// (q_formats.hpp) instead of IEEE bits: Q15.16 for angles, velocities, goals, gains, variances,
// torques and F; Q4.27 for dt. Parameter words, in this order:
//   PAIF-Q16: var_q[7], var_qdot[7], var_mu[7], var_muprime[7], k_mu, k_a, dt (Q4.27), hold (int)
//   BPC-Q16:  stiffness[7], damping[7], dt (Q4.27), goal_time_constant
// then limits tau_max[7], dtau_max[7]. A step's outputs: torque[7], fault word (maif.h's bits), F
// (0 for BPC). The replay calls the C++ kernels directly, not the C interface: integer arithmetic
// gives the same bits under any compiler flags, so no pinned build is needed; the replay itself holds
// no floating-point operation, so it links on a core without an FPU with no float helper.
#include <cstddef>
#include <cstdint>

#include "golden_check.hpp"
#include "golden_format.hpp"
#include "maif/kernel/bpc.hpp"
#include "maif/kernel/paif.hpp"
#include "maif/kernel/q_formats.hpp"

namespace maif::golden {

using Q = kernel::Q15_16;
using FixedPaif = kernel::Paif<Q, 7>;
using FixedBpc = kernel::Bpc<Q, 7>;

inline constexpr std::size_t paif_q16_param_words = 4 * 7 + 4;
inline constexpr std::size_t bpc_q16_param_words = 2 * 7 + 2;

inline std::uint32_t fixed_fault_word(const kernel::SafetyStatus& s) {
  return (s.non_finite_input ? MAIF_FAULT_NON_FINITE_INPUT : 0u) |
         (s.non_finite_command ? MAIF_FAULT_NON_FINITE_COMMAND : 0u) | (s.saturated ? MAIF_LIMIT_SATURATED : 0u) |
         (s.rate_limited ? MAIF_LIMIT_RATE : 0u);
}

// Visits every parameter word in file order: f(raw int32&) for each Q value, i(int32&) for ints.
template <class F, class I>
void visit_fixed_fields(kernel::PaifParameters<Q, 7>& p, F f, I i) {
  for (auto* v : {&p.var_q, &p.var_qdot, &p.var_mu, &p.var_muprime})
    for (Q& x : *v) f(x);
  f(p.k_mu);
  f(p.k_a);
  f(p.dt);
  std::int32_t hold = p.hold_action_at_limits ? 1 : 0;
  i(hold);
  p.hold_action_at_limits = hold != 0;
}

template <class F, class I>
void visit_fixed_fields(kernel::BpcParameters<Q, 7>& p, F f, I) {
  for (Q& x : p.stiffness) f(x);
  for (Q& x : p.damping) f(x);
  f(p.dt);
  f(p.goal_time_constant);
}

template <class F>
void visit_fixed_fields(kernel::JointLimits<Q, 7>& l, F f) {
  for (Q& x : l.tau_max) f(x);
  for (Q& x : l.dtau_max) f(x);
}

// The readers the fixed-point replays share (golden_fixed_check.cpp, golden_maif_fixed_check.cpp).
// One raw Q word into any Q format.
template <class QValue>
bool read_q(WordReader& in, QValue& v) {
  std::uint32_t w = 0;
  if (!in.read(w)) return false;
  v = QValue::from_raw(static_cast<typename QValue::storage_type>(w));
  return true;
}

// n Q15.16 words into v[0..n).
inline bool read_qs(WordReader& in, Q* v, std::size_t n) {
  bool ok = true;
  for (std::size_t i = 0; i < n && ok; ++i) ok = read_q(in, v[i]);
  return ok;
}

template <std::size_t N>
bool read_vector(WordReader& in, kernel::JointVector<Q, N>& v) {
  return read_qs(in, v.data(), N);
}

// A parameter set in its visitor's order (visit_fixed_fields).
template <class P>
bool read_fixed_params(WordReader& in, P& p) {
  bool ok = true;
  visit_fixed_fields(p, [&](auto& q) { ok = ok && read_q(in, q); },
                     [&](std::int32_t& v) {
                       std::uint32_t w = 0;
                       ok = ok && in.read(w);
                       v = static_cast<std::int32_t>(w);
                     });
  return ok;
}

// The first four words: the magic, the version and the controller (into `kind`). False, with r's
// message said, when the file ends there, has no magic or is another version.
bool read_preamble(WordReader& in, const char* path, CheckResult& r, std::uint32_t& kind);

// Replays a PAIF-Q16 or BPC-Q16 file and compares every output word bit for bit. Streams the file;
// no heap, no floating point. `timer` as check_file's.
CheckResult check_fixed_file(const char* path, StepTimer* timer = nullptr);

}  // namespace maif::golden
