#pragma once
// BPC: the Panda's "built-in" joint impedance controller, the second baseline of the MAIF paper, as
// libfranka's joint_impedance_control example runs it at 1 kHz:
//
//   tau = K (q_d - q) - D qdot (+ feedforward)      then franka::limitRate(1000 N m/s), saturated
//
// with the example's gains K = [600 600 600 600 250 150 50] N m/rad, D = [50 50 50 50 30 25 15]
// N m s/rad. The robot adds gravity compensation itself, after this command (libfranka's torque
// commands exclude gravity), so the kernel does not: the plant's gravity-compensation switch does it.
// libfranka also adds the model's Coriolis torque; the kernel has no robot model, so a caller that
// wants it passes it as `feedforward` (it then goes through the same rate limit and saturation).
// Under a constant unmodelled load L the law settles at q = q_d - L / K per joint: that steady-state
// error is the behaviour the paper shows under Jupiter gravity with Earth compensation.
//
// Step goals and the rate limit: libfranka's example feeds the law a smooth trajectory. Fed a goal
// step instead, the rate limit lags the D qdot term, and on a joint of 0.3-1 kg m^2 a step of 0.5 rad
// or more grows into a limit cycle of about 1 rad amplitude (tests/kernel/test_closed_loop.cpp measures
// it), while 0.2 rad steps settle. goal_time_constant > 0 passes the goal through a first-order filter
// (a motion generator's stand-in) so the law sees a smooth goal; 0, the default, uses the goal as given.
//
// Use:
//   Bpc<double, 7> bpc(libfranka_joint_impedance<double>(), panda_joint_limits<double>());
//   BpcState<double, 7> state;  bpc.reset(state, first_sensors);
//   every dt: auto out = bpc.step(state, sensors, goal);
#include <cstddef>

#include "maif/kernel/control_output.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/torque_safety.hpp"

namespace maif::kernel {

template <class T, std::size_t N>
struct BpcParameters {
  JointVector<T, N> stiffness{};  // K, N m/rad
  JointVector<T, N> damping{};    // D, N m s/rad
  T dt = T(0.001);                // control period, s (sets the per-step rate limit)
  T goal_time_constant = T(0);    // s; > 0: q_d first-order filtered, starting from the reset pose
};

// libfranka examples/joint_impedance_control.cpp gains (shared/reference/panda_model.toml).
template <class T>
constexpr BpcParameters<T, 7> libfranka_joint_impedance() {
  return BpcParameters<T, 7>{{T(600), T(600), T(600), T(600), T(250), T(150), T(50)},
                             {T(50), T(50), T(50), T(50), T(30), T(25), T(15)},
                             T(0.001),
                             T(0)};
}

// nullptr when usable (K, D finite and >= 0, dt finite and > 0), else a one-line reason.
template <class T, std::size_t N>
const char* parameters_error(const BpcParameters<T, N>& p) {
  if (!all_finite(p.stiffness) || !all_finite(p.damping)) return "BPC gains must be finite";
  for (std::size_t i = 0; i < N; ++i) {
    if (p.stiffness[i] < T(0) || p.damping[i] < T(0)) return "BPC gains must be >= 0";
  }
  const JointVector<T, 1> dt = {p.dt};
  if (!all_finite(dt) || !(p.dt > T(0))) return "BPC dt must be finite and > 0";
  const JointVector<T, 1> tau = {p.goal_time_constant};
  if (!all_finite(tau) || p.goal_time_constant < T(0)) return "BPC goal_time_constant must be finite and >= 0";
  return nullptr;
}

template <class T, std::size_t N>
struct BpcState {
  JointVector<T, N> filtered_goal{};  // the goal the law used last step (only with goal_time_constant > 0)
  SafetyState<T, N> safety{};         // the rate limit's memory
};

// Linkage: as Paif's (paif.hpp), for a translation unit that must keep its own copy of the step.
template <class T, std::size_t N, class Linkage = void>
class Bpc {
 public:
  using Parameters = BpcParameters<T, N>;
  using State = BpcState<T, N>;
  using Output = ControlOutput<T, N>;
  using Sensors = JointSensors<T, N>;
  using Vector = JointVector<T, N>;

  // `parameters` must pass parameters_error() and `limits` limits_error().
  constexpr Bpc(const Parameters& parameters, const JointLimits<T, N>& limits)
      : parameters_(parameters),
        filter_gain_(parameters.dt / (parameters.goal_time_constant + parameters.dt)),
        safety_(limits, parameters.dt) {}

  // The first step's rate limit starts from zero torque, the goal filter from the measured pose.
  // Returns a fault status (filter at zero) if `initial` is not finite.
  SafetyStatus reset(State& state, const Sensors& initial) const {
    SafetyStatus status{};
    status.non_finite_input = !all_finite(initial);
    state.filtered_goal = status.non_finite_input ? filled<T, N>(T(0)) : initial.q;
    safety_.reset(state.safety);
    return status;
  }

  Output step(State& state, const Sensors& sensors, const Vector& goal) const {
    return step(state, sensors, goal, filled<T, N>(T(0)));
  }

  // With an extra torque (e.g. the model's Coriolis term) added to the law before the safety stage.
  Output step(State& state, const Sensors& sensors, const Vector& goal, const Vector& feedforward) const {
    Output out{};
    if (!all_finite(sensors) || !all_finite(goal) || !all_finite(feedforward)) {
      out.status = safety_.hold_after_bad_input(state.safety, out.torque);
      return out;
    }
    // Backward-Euler first-order filter: stable for any time constant; the goal itself at 0.
    Vector law_goal = goal;
    if (parameters_.goal_time_constant > T(0)) {
      for (std::size_t i = 0; i < N; ++i) {
        law_goal[i] = state.filtered_goal[i] + filter_gain_ * (goal[i] - state.filtered_goal[i]);
      }
    }
    Vector command{};
    for (std::size_t i = 0; i < N; ++i) {
      command[i] = parameters_.stiffness[i] * (law_goal[i] - sensors.q[i]) -
                   parameters_.damping[i] * sensors.qdot[i] + feedforward[i];
    }
    out.status = safety_.limit(state.safety, command, out.torque);
    if (!out.status.fault()) state.filtered_goal = law_goal;
    return out;
  }

  constexpr const Parameters& parameters() const { return parameters_; }

 private:
  Parameters parameters_;
  T filter_gain_;  // dt / (goal_time_constant + dt)
  TorqueSafety<T, N> safety_;
};

}  // namespace maif::kernel
