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
// Image intensities, the latent z and pixel precisions (MAIF) have no fixed-point format yet.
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
};

}  // namespace maif::kernel
