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
// Number formats (scalar_formats.hpp): dt is a StepConstant<T> and dt k_a is formed from it once, at
// construction; the beliefs and the action are IntegratorScalar<T>, and so are the errors, rates and
// increments that feed them (a sample outside that format's range is an overflow of the law). For float and double both are T (and the
// arithmetic is the same as written above); for Q15.16 see q_formats.hpp.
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
#include "maif/kernel/scalar_formats.hpp"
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
  StepConstant<T> dt = StepConstant<T>(0.001);  // Euler step h = control period, s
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
  const JointVector<T, 2> gains = {p.k_mu, p.k_a};
  const JointVector<StepConstant<T>, 2> step = {p.dt, multiply_as<StepConstant<T>>(p.dt, p.k_a)};
  if (!all_finite(gains) || !all_finite(JointVector<StepConstant<T>, 1>{p.dt}))
    return "PAIF k_mu, k_a and dt must be finite";
  if (!(p.k_mu > T(0)) || !(p.k_a > T(0))) return "PAIF gains k_mu and k_a must be > 0";
  if (!(p.dt > StepConstant<T>(0))) return "PAIF dt must be > 0";
  if (!all_finite(step)) return "PAIF dt * k_a is outside the step-constant format's range";
  return nullptr;
}

template <class T, std::size_t N>
struct PaifState {
  using Belief = IntegratorScalar<T>;
  JointVector<Belief, N> mu{};               // belief about the joint angles, rad
  JointVector<Belief, N> mu_prime{};         // belief about the joint velocities, rad/s
  JointVector<Belief, N> mu_double_prime{};  // belief about the joint accelerations, rad/s^2
  JointVector<Belief, N> action{};           // integrated action u, N m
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
  using Belief = IntegratorScalar<T>;

  // `parameters` must pass parameters_error() and `limits` limits_error().
  constexpr Paif(const Parameters& parameters, const JointLimits<T, N>& limits)
      : parameters_(parameters),
        dt_k_a_(multiply_as<StepConstant<T>>(parameters.dt, parameters.k_a)),
        safety_(limits, parameters.dt) {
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
    state.mu_double_prime = filled<Belief, N>(Belief(0));
    for (std::size_t i = 0; i < N; ++i) {
      state.mu[i] = Belief(initial.q[i]);
      state.mu_prime[i] = Belief(initial.qdot[i]);
    }
    // A value outside the belief format's range counts as non-finite input too.
    const bool finite = all_finite(initial) && all_finite(state.mu) && all_finite(state.mu_prime);
    if (!finite) state.mu = state.mu_prime = filled<Belief, N>(Belief(0));
    state.action = filled<Belief, N>(Belief(0));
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
    const StepConstant<T> dt = parameters_.dt;
    const T k_mu = parameters_.k_mu;
    JointVector<Belief, N> mu{};
    JointVector<Belief, N> mu_prime{};
    JointVector<Belief, N> mu_double_prime{};
    JointVector<Belief, N> action{};
    T free_energy = T(0);
    for (std::size_t i = 0; i < N; ++i) {
      // The errors, rates and the action's increment are formed in the integrator format (a no-op in
      // floating point): an error rounded to T before the gains multiply it would bias every step the
      // same way, and the integrators would carry that bias; F is a report, formed in T.
      const Belief q = Belief(sensors.q[i]);
      const Belief qdot = Belief(sensors.qdot[i]);
      const Belief e_q = q - state.mu[i];
      const Belief e_qdot = qdot - state.mu_prime[i];
      const Belief e_mu = state.mu_prime[i] + state.mu[i] - Belief(goal[i]);
      const Belief e_muprime = state.mu_double_prime[i] + state.mu_prime[i];
      const T f_q = T(e_q), f_qdot = T(e_qdot), f_mu = T(e_mu), f_muprime = T(e_muprime);
      free_energy += p_q_[i] * f_q * f_q + p_qdot_[i] * f_qdot * f_qdot + p_mu_[i] * f_mu * f_mu +
                     p_muprime_[i] * f_muprime * f_muprime;

      const Belief mu_dot =
          state.mu_prime[i] - multiply_as<Belief>(k_mu, -multiply_as<Belief>(p_q_[i], e_q) +
                                                            multiply_as<Belief>(p_mu_[i], e_mu));
      const Belief mu_prime_dot =
          state.mu_double_prime[i] -
          multiply_as<Belief>(k_mu, -multiply_as<Belief>(p_qdot_[i], e_qdot) + multiply_as<Belief>(p_mu_[i], e_mu) +
                                        multiply_as<Belief>(p_muprime_[i], e_muprime));
      const Belief mu_double_prime_dot = multiply_as<Belief>(-k_mu * p_muprime_[i], e_muprime);
      mu[i] = state.mu[i] + multiply_as<Belief>(dt, mu_dot);
      mu_prime[i] = state.mu_prime[i] + multiply_as<Belief>(dt, mu_prime_dot);
      mu_double_prime[i] = state.mu_double_prime[i] + multiply_as<Belief>(dt, mu_double_prime_dot);

      action[i] = state.action[i] - multiply_as<Belief>(dt_k_a_, multiply_as<Belief>(p_qdot_[i], qdot - mu_prime[i]) +
                                                                    multiply_as<Belief>(p_q_[i], q - mu[i]));
    }
    const JointVector<T, 1> energy = {free_energy};
    if (!all_finite(mu) || !all_finite(mu_prime) || !all_finite(mu_double_prime) || !all_finite(action) ||
        !all_finite(energy)) {
      // Overflow somewhere in the law: do not commit; hold the last safe torque.
      out.status = safety_.hold_after_bad_command(state.safety, out.torque);
      out.free_energy = state.free_energy;
      return out;
    }
    Vector command{};
    for (std::size_t i = 0; i < N; ++i) command[i] = T(action[i]);
    out.status = safety_.limit(state.safety, command, out.torque);
    if (out.status.fault()) {
      out.free_energy = state.free_energy;
      return out;
    }
    state.mu = mu;
    state.mu_prime = mu_prime;
    state.mu_double_prime = mu_double_prime;
    if (parameters_.hold_action_at_limits) {
      for (std::size_t i = 0; i < N; ++i) state.action[i] = Belief(out.torque[i]);
    } else {
      state.action = action;
    }
    state.free_energy = free_energy;
    out.free_energy = free_energy;
    return out;
  }

  constexpr const Parameters& parameters() const { return parameters_; }

 private:
  Parameters parameters_;
  StepConstant<T> dt_k_a_;  // dt k_a, formed once from dt in its own format
  Vector p_q_{};
  Vector p_qdot_{};
  Vector p_mu_{};
  Vector p_muprime_{};
  TorqueSafety<T, N> safety_;
};

}  // namespace maif::kernel
