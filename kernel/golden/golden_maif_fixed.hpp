#pragma once
// The fixed-point MAIF's golden traces (controller 6, MAIF-Q16): Maif<Q15_16, fixture32_q16> (the
// Q-format law of maif_fixed.hpp over the fixture's int16 decoders), in the golden format
// (golden_format.hpp) with every real as the raw integer of its Q format, as golden_fixed.hpp's PAIF
// and BPC traces. Header: the fixture32_q16 model's SHA-256, image_size 1024, the warm-up count.
// Parameter words, in this order (maif_parameters.hpp; Q15.16 unless marked):
//   k_q, k_v (Q4.27), z_rate, var_q[7], pixel_weighting (int), visual_mask_scale, var_v_min (Q4.27),
//   visual_period (int), visual_slices (int), k_a_v, var_qdot[7], var_mu[7], var_muprime[7], k_mu, k_a,
//   dt (Q4.27), hold_action_at_limits (int)
// then limits tau_max[7], dtau_max[7].
// Start: sensors q[7], qdot[7]; z0[latent_size] (the start-up latent, which the recorder computed on
// the host with the model's float encoders: the fixed-point MAIF has no integer encoders); a flag word
// (1) and the warm-up frame (image_size words). Steps as the float MAIF's (flags, frames), outputs:
// torque[7], fault word, F, mu[7], mu_prime[7], image_error, goal_image_error, visual_updated.
// The replay holds no floating-point operation (the Cortex-M3 image links it) and no heap: the
// controller, its workspace and the two frames are static, so it is not reentrant.
#include <cstddef>
#include <cstdint>

#include "golden_fixed.hpp"
#include "maif/kernel/maif_fixed.hpp"
#include "maif/model/fixture32_q16.hpp"

namespace maif::golden {

using MaifQ16Model = model::fixture32_q16;
using FixedMaif = kernel::Maif<Q, MaifQ16Model>;

inline constexpr std::size_t maif_q16_param_words = 3 + 7 + 1 + 2 + 2 + 1 + 3 * 7 + 3 + 1;

// Visits every parameter word in file order: f(Q value&) for each Q-format value, i(int32&) for ints.
template <class F, class I>
void visit_fixed_fields(kernel::MaifParameters<Q, MaifQ16Model>& p, F f, I i) {
  f(p.k_q);
  f(p.k_v);
  f(p.z_rate);
  for (Q& x : p.var_q) f(x);
  std::int32_t weighting = static_cast<std::int32_t>(p.pixel_weighting);
  i(weighting);
  p.pixel_weighting = static_cast<kernel::PixelWeighting>(weighting);
  f(p.visual_mask_scale);
  f(p.var_v_min);
  std::int32_t period = p.visual_period, slices = p.visual_slices;
  i(period);
  i(slices);
  p.visual_period = period;
  p.visual_slices = slices;
  f(p.k_a_v);
  for (auto* v : {&p.var_qdot, &p.var_mu, &p.var_muprime})
    for (Q& x : *v) f(x);
  f(p.k_mu);
  f(p.k_a);
  f(p.dt);
  std::int32_t hold = p.hold_action_at_limits ? 1 : 0;
  i(hold);
  p.hold_action_at_limits = hold != 0;
}

// Replays a MAIF-Q16 file (controller 6) and compares every output word bit for bit. `timer` as
// check_file's.
CheckResult check_maif_q16_file(const char* path, StepTimer* timer = nullptr);

}  // namespace maif::golden
