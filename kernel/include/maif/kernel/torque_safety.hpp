#pragma once
// The safety stage every controller kernel sends its command through, written once.
//
// Contract, per joint i and control step k (dt = control period):
//   1. saturate:   c_i = clamp(command_i, -tau_max_i, +tau_max_i)
//   2. rate limit: tau_i[k] = tau_i[k-1] + clamp(c_i - tau_i[k-1], -dtau_max_i dt, +dtau_max_i dt)
//      (libfranka's franka::limitRate, applied against the last torque actually sent)
//   3. a last clamp to +-tau_max_i, so that rounding in step 2 can never push the output past the bound.
// Because tau[k-1] is itself within the bounds, the output always satisfies both limits.
//
// "Non-finite" is isfinite() of the scalar: NaN/Inf in floating point, the sticky overflow marker in
// fixed point (fixed_point.hpp), so an overflow anywhere in a fixed-point law is a fault like NaN.
// Non-finite values never reach the output: a NaN/Inf command, or a step whose inputs were non-finite
// (the controller then skips its law), gives the previous step's torque again ("hold last safe torque",
// zero right after reset) with a fault flag. Holding rather than zeroing keeps the arm where it is
// through a single corrupted sample, because zero torque on a gravity-loaded arm lets it fall; holding
// also respects the rate limit trivially. A controller must not commit its own state on a fault step,
// so the next finite sample continues from where the last good one left off.
#include <cstddef>

#include "maif/kernel/control_output.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/scalar_formats.hpp"

namespace maif::kernel {

template <class T, std::size_t N>
struct SafetyState {
  JointVector<T, N> last_torque{};  // the torque sent at the previous step, N m
};

template <class T, std::size_t N>
class TorqueSafety {
 public:
  using Vector = JointVector<T, N>;

  // `limits` must pass limits_error(); dt > 0 is the control period in s. The per-step bound
  // dtau_max dt is formed from dt in its own format and rounded once into T (scalar_formats.hpp).
  constexpr TorqueSafety(const JointLimits<T, N>& limits, StepConstant<T> dt) : tau_max_(limits.tau_max) {
    for (std::size_t i = 0; i < N; ++i) max_step_[i] = multiply_as<T>(limits.dtau_max[i], dt);
  }

  // The next step's rate limit is measured from zero torque.
  constexpr void reset(SafetyState<T, N>& state) const { state.last_torque = filled<T, N>(T(0)); }

  // Steps 1-3 above on a command from the control law; a non-finite command is held instead.
  SafetyStatus limit(SafetyState<T, N>& state, const Vector& command, Vector& torque) const {
    SafetyStatus status{};
    if (!all_finite(command)) return hold_after_bad_command(state, torque);
    for (std::size_t i = 0; i < N; ++i) {
      const T bound = tau_max_[i];
      T c = command[i];
      if (c > bound) {
        c = bound;
        status.saturated = true;
      } else if (c < -bound) {
        c = -bound;
        status.saturated = true;
      }
      // A change inside the rate bound passes through exactly (no last + (c - last) rounding).
      const T last = state.last_torque[i];
      const T delta = c - last;
      T out = c;
      if (delta > max_step_[i]) {
        out = last + max_step_[i];
        status.rate_limited = true;
      } else if (delta < -max_step_[i]) {
        out = last - max_step_[i];
        status.rate_limited = true;
      }
      if (out > bound) out = bound;
      if (out < -bound) out = -bound;
      torque[i] = out;
    }
    state.last_torque = torque;
    return status;
  }

  // For a step whose inputs were non-finite: the law was skipped, the last safe torque is sent again.
  SafetyStatus hold_after_bad_input(const SafetyState<T, N>& state, Vector& torque) const {
    SafetyStatus status{};
    status.non_finite_input = true;
    torque = state.last_torque;
    return status;
  }

  // For a step whose inputs were finite but whose law overflowed before producing a command.
  SafetyStatus hold_after_bad_command(const SafetyState<T, N>& state, Vector& torque) const {
    SafetyStatus status{};
    status.non_finite_command = true;
    torque = state.last_torque;
    return status;
  }

 private:
  Vector tau_max_{};
  Vector max_step_{};  // dtau_max * dt, N m per step
};

}  // namespace maif::kernel
