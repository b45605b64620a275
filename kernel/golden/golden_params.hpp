#pragma once
// The parameter and limit blocks of a golden file (golden_format.hpp), field by field in maif.h's
// order, so that the file does not depend on a compiler's struct layout.
#include <cstddef>
#include <cstdint>

#include "golden_format.hpp"
#include "maif/maif.h"

namespace maif::golden {

// visit_fields(p, f, i) visits every field of a parameter struct in file order: f(float&) for floats,
// i(int32_t&) for ints.

// The fields PAIF's and MAIF's C structs end with, in the same order: the belief and action law.
template <class P, class F, class I>
void visit_action_law_fields(P& p, F f, I i) {
  for (float& v : p.var_qdot) f(v);
  for (float& v : p.var_mu) f(v);
  for (float& v : p.var_muprime) f(v);
  f(p.k_mu);
  f(p.k_a);
  f(p.dt);
  i(p.hold_action_at_limits);
}

template <class F, class I>
void visit_fields(maif_paif_params& p, F f, I i) {
  for (float& v : p.var_q) f(v);
  visit_action_law_fields(p, f, i);
}

template <class F, class I>
void visit_fields(maif_bpc_params& p, F f, I) {
  for (float& v : p.stiffness) f(v);
  for (float& v : p.damping) f(v);
  f(p.dt);
  f(p.goal_time_constant);
}

template <class F, class I>
void visit_fields(maif_maif_params& p, F f, I i) {
  f(p.k_q);
  f(p.k_v);
  f(p.z_rate);
  for (float& v : p.var_q) f(v);
  i(p.pixel_weighting);
  f(p.visual_mask_scale);
  f(p.var_v_min);
  i(p.visual_period);
  f(p.k_a_v);
  visit_action_law_fields(p, f, i);
}

template <class F, class I>
void visit_fields(maif_limits& l, F f, I) {
  for (float& v : l.tau_max) f(v);
  for (float& v : l.dtau_max) f(v);
}

template <class P>
std::size_t field_count(P p) {
  std::size_t n = 0;
  visit_fields(p, [&](float&) { ++n; }, [&](std::int32_t&) { ++n; });
  return n;
}

template <class P>
void write_fields(WordWriter& w, P p) {
  visit_fields(p, [&](float& v) { w.write_float(v); }, [&](std::int32_t& v) { w.write(static_cast<std::uint32_t>(v)); });
}

template <class P>
bool read_fields(WordReader& r, P& p) {
  bool ok = true;
  visit_fields(
      p, [&](float& v) { ok = ok && r.read_float(v); },
      [&](std::int32_t& v) {
        std::uint32_t w = 0;
        ok = ok && r.read(w);
        v = static_cast<std::int32_t>(w);
      });
  return ok;
}

}  // namespace maif::golden
