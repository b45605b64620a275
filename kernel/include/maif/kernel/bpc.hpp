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
// Number formats (scalar_formats.hpp): dt and the filter gain are StepConstant<T>, the filtered goal
// an IntegratorScalar<T>; all of them T in floating point, see q_formats.hpp for Q15.16.
//
// Use:
//   Bpc<double, 7> bpc(libfranka_joint_impedance<double>(), panda_joint_limits<double>());
//   BpcState<double, 7> state;  bpc.reset(state, first_sensors);
//   every dt: auto out = bpc.step(state, sensors, goal);
#include <cstddef>

#include "maif/kernel/control_output.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/scalar_formats.hpp"
#include "maif/kernel/torque_safety.hpp"

namespace maif::kernel {

template <class T, std::size_t N>
struct BpcParameters {
  JointVector<T, N> stiffness{};  // K, N m/rad
  JointVector<T, N> damping{};    // D, N m s/rad
  StepConstant<T> dt = StepConstant<T>(0.001);  // control period, s (sets the per-step rate limit)
  T goal_time_constant = T(0);    // s; > 0: q_d first-order filtered, starting from the reset pose
};

// libfranka examples/joint_impedance_control.cpp gains (shared/reference/panda_model.toml).
template <class T>
constexpr BpcParameters<T, 7> libfranka_joint_impedance() {
  return BpcParameters<T, 7>{{T(600), T(600), T(600), T(600), T(250), T(150), T(50)},
                             {T(50), T(50), T(50), T(50), T(30), T(25), T(15)},
                             StepConstant<T>(0.001),
                             T(0)};
}

// nullptr when usable (K, D finite and >= 0, dt finite and > 0), else a one-line reason.
template <class T, std::size_t N>
const char* parameters_error(const BpcParameters<T, N>& p) {
  if (!all_finite(p.stiffness) || !all_finite(p.damping)) return "BPC gains must be finite";
  for (std::size_t i = 0; i < N; ++i) {
    if (p.stiffness[i] < T(0) || p.damping[i] < T(0)) return "BPC gains must be >= 0";
  }
  const JointVector<StepConstant<T>, 1> dt = {p.dt};
  if (!all_finite(dt) || !(p.dt > StepConstant<T>(0))) return "BPC dt must be finite and > 0";
  const JointVector<T, 1> tau = {p.goal_time_constant};
  if (!all_finite(tau) || p.goal_time_constant < T(0)) return "BPC goal_time_constant must be finite and >= 0";
  const JointVector<StepConstant<T>, 1> tau_plus_dt = {StepConstant<T>(p.goal_time_constant) + p.dt};
  if (!all_finite(tau_plus_dt)) return "BPC goal_time_constant + dt is outside the step-constant format's range";
  return nullptr;
}

template <class T, std::size_t N>
struct BpcState {
  JointVector<IntegratorScalar<T>, N> filtered_goal{};  // the goal the law used last step (only with goal_time_constant > 0)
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
  using Integrator = IntegratorScalar<T>;

  // `parameters` must pass parameters_error() and `limits` limits_error().
  constexpr Bpc(const Parameters& parameters, const JointLimits<T, N>& limits)
      : parameters_(parameters),
        filter_gain_(parameters.dt / (StepConstant<T>(parameters.goal_time_constant) + parameters.dt)),
        safety_(limits, parameters.dt) {}

  // The first step's rate limit starts from zero torque, the goal filter from the measured pose.
  // Returns a fault status (filter at zero) if `initial` is not finite.
  SafetyStatus reset(State& state, const Sensors& initial) const {
    SafetyStatus status{};
    for (std::size_t i = 0; i < N; ++i) state.filtered_goal[i] = Integrator(initial.q[i]);
    // A value outside the integrator format's range counts as non-finite input too.
    status.non_finite_input = !all_finite(initial) || !all_finite(state.filtered_goal);
    if (status.non_finite_input) state.filtered_goal = filled<Integrator, N>(Integrator(0));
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
    // The filter integrates in its own format, and K multiplies the filtered goal's error in that
    // format (rounded once, into T), not an error rounded to T first (K = 600 would scale that rounding).
    JointVector<Integrator, N> filtered = state.filtered_goal;
    Vector command{};
    const bool filter = parameters_.goal_time_constant > T(0);
    for (std::size_t i = 0; i < N; ++i) {
      T position_term;
      if (filter) {
        filtered[i] = state.filtered_goal[i] +
                      multiply_as<Integrator>(filter_gain_, Integrator(goal[i]) - state.filtered_goal[i]);
        position_term = multiply_as<T>(parameters_.stiffness[i], filtered[i] - Integrator(sensors.q[i]));
      } else {
        filtered[i] = Integrator(goal[i]);  // unused without the filter
        position_term = parameters_.stiffness[i] * (goal[i] - sensors.q[i]);
      }
      command[i] = position_term - parameters_.damping[i] * sensors.qdot[i] + feedforward[i];
    }
    if (filter && !all_finite(filtered)) {
      out.status = safety_.hold_after_bad_command(state.safety, out.torque);
      return out;
    }
    out.status = safety_.limit(state.safety, command, out.torque);
    if (!out.status.fault()) state.filtered_goal = filtered;
    return out;
  }

  constexpr const Parameters& parameters() const { return parameters_; }

 private:
  Parameters parameters_;
  StepConstant<T> filter_gain_;  // dt / (goal_time_constant + dt)
  TorqueSafety<T, N> safety_;
};

}  // namespace maif::kernel
