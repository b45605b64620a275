#pragma once
// The Q formats of the fixed-point controllers, one table for every quantity. QI.F is a signed 32-bit
// integer with F fraction bits: range +-2^I (minus one LSB), LSB 2^-F.
//
//   quantity                                    range needed            format  T-role           LSB
//   joint angles q, goals, torques tau          |q| < 2 pi, |tau| < 87  Q15.16  T (signal)       1.5e-5
//   joint velocities qdot, mu'                  |qdot| < 2.62 rad/s      Q15.16  T                1.5e-5
//   gains k_a = 700, k_mu = 11.67, K <= 600,     up to ~1e3              Q15.16  T                1.5e-5
//     D <= 50, tau_max, dtau_max = 1000
//   precisions 1/Sigma (0.1 .. 1)               0.01 .. 100             Q15.16  T                1.5e-5
//   PAIF errors, F (free energy)                F < 3e4 (|e| < ~40)     Q15.16  T                1.5e-5
//   PAIF beliefs mu, mu', mu''; BPC filtered    |x| < 128               Q7.24   IntegratorScalar 6.0e-8
//     goal (integrators of dt x rate)
//   dt, dt k_a, dtau_max dt, dt / (tau + dt)    |x| < 16                Q4.27   StepConstant     7.5e-9
//
// Why these: the products the laws form stay below 2^15 for every input inside the Panda's limits
// (K e < 600 x 2 pi, F with |e| < 40), so Q15.16 is the signal format, and its LSB (15 urad,
// 15 uN m) is far below the sensors' resolution and the torque noise. The integrators need a finer LSB:
// at 1 kHz a belief moving at 1 mrad/s changes by 1e-6 rad per step, below Q15.16's LSB; in Q7.24 the
// smallest rate that still moves it is 0.03 mrad/s. dt = 0.001 in Q4.27 is 134218 LSB (relative error
// 1.5e-6), and dt k_a = 0.7, dtau_max dt = 1.0 are formed from that exact dt in 64 bits and rounded
// once. A value outside its format's range is the sticky overflow marker (fixed_point.hpp), which the
// safety stage treats as IEEE treats NaN: the step is not committed and the last torque is held.
//
//
// MAIF (maif_fixed.hpp), with a model quantised by maif-codegen --quantize:
//   quantity                                    range needed            format  T-role           LSB
//   image intensities (camera, goal, g_v(z)),   [0, 1]; |g_q| < ~4      Q15.16  T                1.5e-5
//     decoder activations, normalised joints
//   latent z (the decoders' input)              |z| < ~10               Q7.24   IntegratorScalar 6.0e-8
//   decoder cotangents (VJP), gains factored    |c| < ~10 (joints),     Q7.24   DecoderCotangent 6.0e-8
//     out: q_std P_q e, w^ e                    <= 2 (pixels)
//   pixel weights w^ = sqrt(Sigma_v) or         [0, 1]                  Q1.30   PixelWeight      9.3e-10
//     var_v_min / max(Sigma_v, var_v_min)       (the model stores sqrt(Sigma_v) as 16-bit words with
//                                               as many fraction bits as its largest root allows:
//                                               mvae128 17, LSB 7.6e-6; widened by a shift)
//   k_v (1e-4 tuned), var_v_min, dt, z gains    |x| < 16                Q4.27   StepConstant     7.5e-9
//     dt z_rate k_q, dt z_rate k_v / c
// Why: z integrates dt z_rate zdot and must not freeze short of the belief's target (as the PAIF
// beliefs); the cotangent a joint error of 1e-4 rad gives (q_std P_q e ~ 5e-5) is 3 LSB of Q15.16 but
// 830 of Q7.24, and the VJP scales it further down layer by layer, so the gains (k_q = 0.6, k_v / c
// ~ 7e-3) are applied after it (the VJP is linear). The decoders' weights are int16 or int8 with a
// power-of-two scale per output channel (codegen/quantize.hpp), their sums 64-bit.
#include <cstdint>

#include "maif/kernel/fixed_point.hpp"
#include "maif/kernel/scalar_formats.hpp"

namespace maif::kernel {

using Q15_16 = Fixed<std::int32_t, 16>;
using Q7_24 = Fixed<std::int32_t, 24>;
using Q4_27 = Fixed<std::int32_t, 27>;

template <>
struct ScalarFormats<Q15_16> {
  using StepConstant = Q4_27;
  using Integrator = Q7_24;
  using DecoderCotangent = Q7_24;
};

}  // namespace maif::kernel
