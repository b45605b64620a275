#pragma once
// PAIF: the proprioceptive active-inference torque controller of Pezzato, Ferrari and Hernandez Corbato
// (RA-L 2020), the first baseline of the MAIF paper. Equations as in that controller's code
// (shared/reference/maif-code-facts.md), per joint i, with precisions P = 1 / variance:
//
//   sensory errors     e_q   = q - mu             e_qd  = qdot - mu'
//   dynamics errors    e_mu  = mu' + mu - mu_d    e_mup = mu'' + mu'      (mu_d: the joint goal)
//   free energy        F     = sum_i P_q e_q^2 + P_qd e_qd^2 + P_mu e_mu^2 + P_mu' e_mup^2
//   belief dynamics    mu_dot   = mu'  - k_mu ( -P_q e_q + P_mu e_mu )
//                      mu'_dot  = mu'' - k_mu ( -P_qd e_qd + P_mu e_mu + P_mu' e_mup )
//                      mu''_dot =      - k_mu P_mu' e_mup
//   forward Euler      mu += dt mu_dot,  mu' += dt mu'_dot,  mu'' += dt mu''_dot
//   action             u  -= dt k_a ( P_qd (qdot - mu') + P_q (q - mu) )   with the updated beliefs
//
// F is reported as the sum of the four precision-weighted squared errors, as that code prints it, and
// evaluated with this step's sensors and goal on the beliefs *before* the update (it is twice the
// Laplace-form quadratic whose gradient gives the belief dynamics above; no log-determinant constants).
// reset() sets mu = q0, mu' = qdot0, mu'' = 0, u = 0. The integrating action absorbs gravity and other
// constant loads, so PAIF runs without gravity compensation.
//
// The torque sent is u through the shared safety stage (torque_safety.hpp). One deliberate addition to
// the original: with hold_action_at_limits (default on) the integrator u is reset to the torque actually
// sent whenever the safety stage changed it, i.e. integrator clamping against wind-up. Inside the limits
// the two are identical; the original ran without limits in Gazebo.
//
// Use:
//   Paif<double, 7> paif(PaifParameters<double, 7>{}, panda_joint_limits<double>());
//   PaifState<double, 7> state;            // caller-owned, fixed size, no heap
//   paif.reset(state, first_sensors);
//   every dt: auto out = paif.step(state, sensors, goal);  apply out.torque, log out.free_energy
#include <cstddef>

#include "maif/kernel/control_output.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/torque_safety.hpp"

namespace maif::kernel {

// Defaults: the published Gazebo gains of Pezzato's controller at 1 kHz. Variances are per joint, so a
// per-joint precision scaling (as on the real robot against jitter on joints 5-7) is a matter of
// setting entries.
template <class T, std::size_t N>
struct PaifParameters {
  JointVector<T, N> var_q = filled<T, N>(T(1));         // Sigma_q, joint-angle sensor variance
  JointVector<T, N> var_qdot = filled<T, N>(T(1));      // Sigma_qdot, joint-velocity sensor variance
  JointVector<T, N> var_mu = filled<T, N>(T(5));        // Sigma_mu, belief dynamics (goal attractor)
  JointVector<T, N> var_muprime = filled<T, N>(T(10));  // Sigma_mu', belief dynamics of mu'
  T k_mu = T(11.67);  // perception gain: gradient-descent rate of the beliefs on F
  T k_a = T(700);     // action gain: gradient-descent rate of u on F
  T dt = T(0.001);    // Euler step h = control period, s
  bool hold_action_at_limits = true;  // integrator clamping, see the header comment
};

// nullptr when usable (all values finite, variances, gains and dt > 0), else a one-line reason.
template <class T, std::size_t N>
const char* parameters_error(const PaifParameters<T, N>& p) {
  const JointVector<T, N>* variances[] = {&p.var_q, &p.var_qdot, &p.var_mu, &p.var_muprime};
  for (const JointVector<T, N>* v : variances) {
    if (!all_finite(*v)) return "PAIF variances must be finite";
    for (const T& x : *v) {
      if (!(x > T(0))) return "PAIF variances must be > 0";
    }
  }
  const JointVector<T, 3> scalars = {p.k_mu, p.k_a, p.dt};
  if (!all_finite(scalars)) return "PAIF k_mu, k_a and dt must be finite";
  if (!(p.k_mu > T(0)) || !(p.k_a > T(0))) return "PAIF gains k_mu and k_a must be > 0";
  if (!(p.dt > T(0))) return "PAIF dt must be > 0";
  return nullptr;
}

template <class T, std::size_t N>
struct PaifState {
  JointVector<T, N> mu{};               // belief about the joint angles, rad
  JointVector<T, N> mu_prime{};         // belief about the joint velocities, rad/s
  JointVector<T, N> mu_double_prime{};  // belief about the joint accelerations, rad/s^2
  JointVector<T, N> action{};           // integrated action u, N m
  T free_energy = T(0);                 // F of the last step whose law ran
  SafetyState<T, N> safety{};
};

template <class T, std::size_t N>
struct PaifOutput : ControlOutput<T, N> {
  T free_energy = T(0);  // F of this step (on a fault step: the last good step's F)
};

// Linkage: any type; only its identity matters. A translation unit that must keep its own copy of the
// step's machine code (the C interface, built with other floating-point flags than the program that
// links it) passes a type from an anonymous namespace, which gives the instantiation internal linkage,
// so that the linker never merges it with another build's Paif<T, N>.
template <class T, std::size_t N, class Linkage = void>
class Paif {
 public:
  using Parameters = PaifParameters<T, N>;
  using State = PaifState<T, N>;
  using Output = PaifOutput<T, N>;
  using Sensors = JointSensors<T, N>;
  using Vector = JointVector<T, N>;

  // `parameters` must pass parameters_error() and `limits` limits_error().
  constexpr Paif(const Parameters& parameters, const JointLimits<T, N>& limits)
      : parameters_(parameters), safety_(limits, parameters.dt) {
    for (std::size_t i = 0; i < N; ++i) {
      p_q_[i] = T(1) / parameters.var_q[i];
      p_qdot_[i] = T(1) / parameters.var_qdot[i];
      p_mu_[i] = T(1) / parameters.var_mu[i];
      p_muprime_[i] = T(1) / parameters.var_muprime[i];
    }
  }

  // Beliefs start at the measured state. Returns a fault status (and zeroes the beliefs) if `initial`
  // is not finite; the caller should then not start the loop.
  SafetyStatus reset(State& state, const Sensors& initial) const {
    SafetyStatus status{};
    const bool finite = all_finite(initial);
    state.mu = finite ? initial.q : filled<T, N>(T(0));
    state.mu_prime = finite ? initial.qdot : filled<T, N>(T(0));
    state.mu_double_prime = filled<T, N>(T(0));
    state.action = filled<T, N>(T(0));
    state.free_energy = T(0);
    safety_.reset(state.safety);
    status.non_finite_input = !finite;
    return status;
  }

  // One control step of length dt. The state is only committed when the inputs and the results are
  // finite; otherwise the last safe torque is held and a fault is flagged (see torque_safety.hpp).
  Output step(State& state, const Sensors& sensors, const Vector& goal) const {
    Output out{};
    if (!all_finite(sensors) || !all_finite(goal)) {
      out.status = safety_.hold_after_bad_input(state.safety, out.torque);
      out.free_energy = state.free_energy;
      return out;
    }
    const T dt = parameters_.dt;
    const T k_mu = parameters_.k_mu;
    const T k_a = parameters_.k_a;
    Vector mu{};
    Vector mu_prime{};
    Vector mu_double_prime{};
    Vector action{};
    T free_energy = T(0);
    for (std::size_t i = 0; i < N; ++i) {
      const T e_q = sensors.q[i] - state.mu[i];
      const T e_qdot = sensors.qdot[i] - state.mu_prime[i];
      const T e_mu = state.mu_prime[i] + state.mu[i] - goal[i];
      const T e_muprime = state.mu_double_prime[i] + state.mu_prime[i];
      free_energy += p_q_[i] * e_q * e_q + p_qdot_[i] * e_qdot * e_qdot + p_mu_[i] * e_mu * e_mu +
                     p_muprime_[i] * e_muprime * e_muprime;

      const T mu_dot = state.mu_prime[i] - k_mu * (-p_q_[i] * e_q + p_mu_[i] * e_mu);
      const T mu_prime_dot =
          state.mu_double_prime[i] - k_mu * (-p_qdot_[i] * e_qdot + p_mu_[i] * e_mu + p_muprime_[i] * e_muprime);
      const T mu_double_prime_dot = -k_mu * p_muprime_[i] * e_muprime;
      mu[i] = state.mu[i] + dt * mu_dot;
      mu_prime[i] = state.mu_prime[i] + dt * mu_prime_dot;
      mu_double_prime[i] = state.mu_double_prime[i] + dt * mu_double_prime_dot;

      action[i] = state.action[i] -
                  dt * k_a * (p_qdot_[i] * (sensors.qdot[i] - mu_prime[i]) + p_q_[i] * (sensors.q[i] - mu[i]));
    }
    const JointVector<T, 1> energy = {free_energy};
    if (!all_finite(mu) || !all_finite(mu_prime) || !all_finite(mu_double_prime) || !all_finite(energy)) {
      // Overflow somewhere in the law: do not commit; hold the last safe torque.
      out.status = safety_.hold_after_bad_command(state.safety, out.torque);
      out.free_energy = state.free_energy;
      return out;
    }
    out.status = safety_.limit(state.safety, action, out.torque);
    if (out.status.fault()) {
      out.free_energy = state.free_energy;
      return out;
    }
    state.mu = mu;
    state.mu_prime = mu_prime;
    state.mu_double_prime = mu_double_prime;
    state.action = parameters_.hold_action_at_limits ? out.torque : action;
    state.free_energy = free_energy;
    out.free_energy = free_energy;
    return out;
  }

  constexpr const Parameters& parameters() const { return parameters_; }

 private:
  Parameters parameters_;
  Vector p_q_{};
  Vector p_qdot_{};
  Vector p_mu_{};
  Vector p_muprime_{};
  TorqueSafety<T, N> safety_;
};

}  // namespace maif::kernel
