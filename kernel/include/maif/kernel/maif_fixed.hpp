#pragma once
// MAIF in fixed point: Maif<Fixed<S, F>, Model> for a model quantised by `maif-codegen --quantize`
// (QuantizedMaifModel), the step of maif.hpp entirely in integers: the decoders run in
// quantized_decoder.hpp's integer passes, the law in the Q formats of q_formats.hpp. The same law as
// maif.hpp (read its header for the equations); what differs is where each number lives:
//   latent z                      IntegratorScalar<T> (Q7.24), the decoders' input
//   decoder activations, outputs  T (Q15.16): the predicted image and the normalised joints
//   decoder cotangents            DecoderCotangent<T> (Q7.24); the VJP is linear, so the gains are
//                                 applied after it, to dz, not to the cotangent (a cotangent
//                                 k_q q_std P_q e ~ 3e-4 rad is 20 LSB of Q15.16 and loses its
//                                 precision in the first layer):
//                                   joints  c_q = q_std P_q e                     then k_q
//                                   image   c_v = w^ e, w^ = w_p c <= 1           then k_v / c
//                                 with c = visual_mask_scale (std mask: w^ = sqrt(Sigma_v,p)) or
//                                 var_v_min (inverse variance: w^ = var_v_min / max(Sigma_v,p, var_v_min)),
//                                 w^ in Q1.30, widened by a shift from the model's 16-bit table of
//                                 sqrt(Sigma_v,p) (sigma_v_sqrt_u16; squared for the inverse variance)
//   z step gains                  dt z_rate k_q and dt z_rate k_v / c, StepConstant<T> (Q4.27),
//                                 formed once at construction
//   beliefs mu', mu'', action u   IntegratorScalar<T>, as PAIF's (paif.hpp); dt k_a, dt k_mu P_mu'
//                                 StepConstant<T>
//   errors in F, F itself         T
// The time-sliced visual pathway (visual_slices = S > 1) is maif.hpp's (read its header for the
// sequence, the caller contract and the faults) over the integer units of quantized_sliced_decoder.hpp:
// integer sums are exact, so a completed sequence's dz equals the unsliced visual step's at the snapshot
// z bit for bit, on either decoder path. A decoder overflow in a slice abandons the sequence and faults
// that step (as an unsliced visual step that overflows faults).
// Not in fixed point: the visual action (k_a_v > 0 is refused by fixed_parameters_error) and the
// start-up encoders (the caller computes z0 on the host or in float and passes it as T).
// Output::predicted_image is nullptr: the integer workspace writes the image cotangent over g_v(z)
// (quantized_decoder.hpp, which keeps two buffers instead of every layer's output); decode_image()
// forms g_v(z) of the current belief on demand and predicted_pixel() reads it.
// An overflow anywhere (a decoder sum, a Q-format operation) is the overflow marker, which the
// safety stage reads as non-finite: the step is not committed and the last safe torque is held.
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "maif/kernel/fixed_point.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/maif_parameters.hpp"
#include "maif/kernel/maif_state.hpp"
#include "maif/kernel/q_formats.hpp"
#include "maif/kernel/quantized_decoder.hpp"
#include "maif/kernel/quantized_sliced_decoder.hpp"

namespace maif::kernel {

template <class M>
concept QuantizedMaifModel = MaifModel<M> && QuantizedDecoderLayers<typename M::visual_decoder> &&
                             QuantizedDecoderLayers<typename M::proprio_decoder> && requires {
  requires std::same_as<std::remove_cvref_t<decltype(M::sigma_v_sqrt_u16[0])>, std::uint16_t>;
  requires M::pixel_fraction_bits == 30;
  requires M::sigma_v_sqrt_fraction_bits >= 0 && M::sigma_v_sqrt_fraction_bits <= M::pixel_fraction_bits;
  requires model_detail::extent_of(M::sigma_v_sqrt_u16) == M::image_size;
};

namespace maif_fixed_detail {
template <class T, std::size_t N>
constexpr std::array<T, N> from_floats(const float (&v)[N]) {
  std::array<T, N> out{};
  for (std::size_t j = 0; j < N; ++j) out[j] = T(v[j]);
  return out;
}
}  // namespace maif_fixed_detail

template <class S, int F, QuantizedMaifModel Model>
struct MaifWorkspace<Fixed<S, F>, Model> {
  QuantizedDecoderWorkspace<typename Model::visual_decoder> visual;
  QuantizedDecoderWorkspace<typename Model::proprio_decoder> proprio;
  std::array<std::int32_t, Model::latent_size> dz_visual{}, dz_proprio{};  // raw DecoderCotangent words
  std::array<std::int32_t, Model::latent_size> z_snapshot{};  // visual_slices > 1: the z of the sequence in flight (raw)
};

// nullptr when the parameters suit the fixed-point MAIF, else a one-line reason (parameters_error()
// and what only the fixed-point step needs).
template <class S, int F, QuantizedMaifModel Model>
const char* fixed_parameters_error(const MaifParameters<Fixed<S, F>, Model>& p) {
  if (const char* e = parameters_error(p)) return e;
  if (p.k_a_v > Fixed<S, F>(0)) return "the fixed-point MAIF has no visual action (k_a_v must be 0)";
  return nullptr;
}

// A float parameter set in the fixed-point formats (host side: float conversions, each rounded to
// nearest once; never called by the fixed-point step; constexpr, so that a firmware can bake its
// parameters into read-only data, with no float code linked for them).
template <class Q, MaifModel Model>
  requires is_fixed_v<Q>
constexpr MaifParameters<Q, Model> fixed_parameters(const MaifParameters<float, Model>& f) {
  MaifParameters<Q, Model> p;
  using C = StepConstant<Q>;
  p.k_q = Q(f.k_q);
  p.k_v = C(f.k_v);
  p.z_rate = Q(f.z_rate);
  for (std::size_t j = 0; j < Model::joint_count; ++j) {
    p.var_q[j] = Q(f.var_q[j]);
    p.var_qdot[j] = Q(f.var_qdot[j]);
    p.var_mu[j] = Q(f.var_mu[j]);
    p.var_muprime[j] = Q(f.var_muprime[j]);
  }
  p.pixel_weighting = f.pixel_weighting;
  p.visual_mask_scale = Q(f.visual_mask_scale);
  p.var_v_min = C(f.var_v_min);
  p.visual_period = f.visual_period;
  p.visual_slices = f.visual_slices;
  p.k_a_v = Q(f.k_a_v);
  p.k_mu = Q(f.k_mu);
  p.k_a = Q(f.k_a);
  p.dt = C(f.dt);
  p.hold_action_at_limits = f.hold_action_at_limits;
  return p;
}

template <class S, int F, QuantizedMaifModel Model, DecoderPath Path>
class Maif<Fixed<S, F>, Model, Path> {
 public:
  using T = Fixed<S, F>;
  static constexpr std::size_t N = Model::joint_count;
  static constexpr std::size_t latent_size = Model::latent_size;
  static constexpr std::size_t image_size = Model::image_size;
  using Parameters = MaifParameters<T, Model>;
  using State = MaifState<T, Model>;
  using Workspace = MaifWorkspace<T, Model>;
  using Output = MaifOutput<T, Model>;
  using Goal = MaifGoal<T, N>;
  using Sensors = JointSensors<T, N>;
  using Vector = JointVector<T, N>;
  using Belief = IntegratorScalar<T>;   // z, mu', mu'', u
  using Step = StepConstant<T>;         // dt and the gains formed from it
  using Cotangent = DecoderCotangent<T>;
  using PixelWeight = Fixed<std::int32_t, Model::pixel_fraction_bits>;
  static constexpr int z_bits = Belief::fraction_bits, activation_bits = T::fraction_bits;

  static_assert(DecoderShape<typename Model::proprio_decoder>::output_size == N, "joint decoder output");
  static_assert(DecoderShape<typename Model::visual_decoder>::output_size == image_size, "image decoder output");
  static_assert(DecoderShape<typename Model::visual_decoder>::input_size == latent_size, "latent size");
  static_assert(DecoderShape<typename Model::proprio_decoder>::input_size == latent_size, "latent size");
  static_assert(image_size <= 32767, "image_size must be a T for the mean image error");

  // The sliced visual pathway's work units, as the float MAIF counts them (maif.hpp), except that a
  // pixel weighs 24 multiply-adds (4 in float): on the Cortex-M7 under QEMU the integer pixel stage
  // takes about 90 instructions a pixel against 3-4 a multiply-add of the sliced units, and weighed 4
  // it fell into one slice, the worst period by far (mvae128 sliced over 100: 2.84 M instructions
  // against 1.53 M weighed 24; 16 gave 2.00 M, 32 1.53 M).
  static constexpr std::uint32_t sliced_pixel_work = 24;
  using SlicedPlan = SlicedDecoderPlan<typename Model::visual_decoder, sliced_pixel_work>;
  static constexpr std::uint32_t sliced_visual_work_total() { return SlicedPlan::total_work; }
  static constexpr std::uint32_t sliced_visual_work_max_unit() { return SlicedPlan::max_unit_work; }

  // `parameters` must pass fixed_parameters_error() and `limits` limits_error().
  constexpr Maif(const Parameters& parameters, const JointLimits<T, N>& limits)
      : parameters_(parameters), safety_(limits, parameters.dt) {
    const bool std_mask = parameters.pixel_weighting == PixelWeighting::std_mask;
    const Step c = std_mask ? Step(parameters.visual_mask_scale) : parameters.var_v_min;
    const Step dt_z_rate = multiply_as<Step>(parameters.dt, parameters.z_rate);
    z_gain_q_ = multiply_as<Step>(dt_z_rate, parameters.k_q);
    z_gain_v_ = multiply_as<Step>(dt_z_rate, parameters.k_v) / c;
    pixel_energy_scale_ = T(1) / T(c);
    var_v_min_ = PixelWeight(parameters.var_v_min);
    dt_k_a_ = multiply_as<Step>(parameters.dt, parameters.k_a);
    const Step dt_k_mu = multiply_as<Step>(parameters.dt, parameters.k_mu);
    for (std::size_t i = 0; i < N; ++i) {
      p_q_[i] = T(1) / parameters.var_q[i];
      p_qdot_[i] = T(1) / parameters.var_qdot[i];
      p_mu_[i] = T(1) / parameters.var_mu[i];
      p_muprime_[i] = T(1) / parameters.var_muprime[i];
      q_std_p_q_[i] = q_std_[i] * p_q_[i];
      dt_k_mu_p_muprime_[i] = multiply_as<Step>(dt_k_mu, p_muprime_[i]);
    }
  }

  // Whether the constants formed at construction fit their formats (else every step would fault).
  bool constants_finite() const {
    const JointVector<Step, 4> step = {z_gain_q_, z_gain_v_, dt_k_a_, parameters_.dt};
    return all_finite(step) && all_finite(p_q_) && all_finite(q_std_p_q_) && all_finite(dt_k_mu_p_muprime_) &&
           isfinite(pixel_energy_scale_) && isfinite(var_v_min_);
  }

  SafetyStatus reset(State& state, const T* z0, const Sensors& initial) const {
    bool finite = all_finite(initial);
    for (std::size_t i = 0; i < latent_size; ++i) {
      state.z[i] = Belief(z0[i]);
      finite = finite && isfinite(state.z[i]);
    }
    for (std::size_t j = 0; j < N; ++j) {
      state.mu_prime[j] = Belief(initial.qdot[j]);
      finite = finite && isfinite(state.mu_prime[j]);
    }
    if (!finite) {
      state.z = {};
      state.mu_prime = {};
    }
    state.mu_double_prime = {};
    state.action = {};
    state.visual_error = {};
    state.visual_sequence = MaifVisualSequence<T>{};
    state.free_energy = T(0);
    state.step_count = 0;
    state.visual_phase = 0;
    safety_.reset(state.safety);
    SafetyStatus status{};
    status.non_finite_input = !finite;
    return status;
  }

  SafetyStatus warm_up(State& state, Workspace& ws, const Sensors& sensors, const T* image, int iterations) const {
    state.visual_sequence = MaifVisualSequence<T>{};  // unsliced: its workspace values are about to be overwritten
    for (int i = 0; i < iterations; ++i) {
      const Output out = update(state, ws, &sensors, image, nullptr, true, false, false);
      if (out.status.fault()) return out.status;
    }
    return SafetyStatus{};
  }

  Output step(State& state, Workspace& ws, const Sensors& sensors, const T* image, const Goal& goal,
              bool new_frame = true) const {
    (void)new_frame;  // only the visual action distinguishes (not in fixed point)
    Output out = update(state, ws, &sensors, image, &goal, state.visual_phase == 0, true, true);
    if (!out.status.fault()) advance(state);
    return out;
  }

  Output imagine(State& state, Workspace& ws, const Goal& goal) const {
    Output out = update(state, ws, nullptr, nullptr, &goal, state.visual_phase == 0, false, true);
    if (!out.status.fault()) advance(state);
    return out;
  }

  // g_q(z) in rad (the marker if the decoder overflowed).
  Vector decode_joints(const State& state, Workspace& ws) const {
    Vector mu{};
    if (!forward(state, ws.proprio)) return filled<T, N>(T::overflow());
    for (std::size_t j = 0; j < N; ++j) mu[j] = joint(ws, j);
    return mu;
  }

  // g_v(z) of the current belief into the workspace (one visual forward pass; false if it overflowed),
  // for callers that show or log the prediction: read it with predicted_pixel() before the next step.
  bool decode_image(const State& state, Workspace& ws) const { return forward(state, ws.visual); }
  // Pixel p of g_v(z) after decode_image() (a step's VJP writes its cotangent over it).
  static T predicted_pixel(const Workspace& ws, std::size_t p) { return T::from_raw(ws.visual.output()[p]); }

  constexpr const Parameters& parameters() const { return parameters_; }

  static constexpr std::uint64_t multiply_adds(bool visual_step) {
    return 2 * (DecoderShape<typename Model::proprio_decoder>::multiply_adds +
                (visual_step ? DecoderShape<typename Model::visual_decoder>::multiply_adds : 0));
  }

 private:
  // Formed at compile time from the model's constexpr statistics: no float conversion at run time.
  static constexpr std::array<T, N> q_mean_ = maif_fixed_detail::from_floats<T>(Model::q_mean);
  static constexpr std::array<T, N> q_std_ = maif_fixed_detail::from_floats<T>(Model::q_std);

  void advance(State& state) const {
    ++state.step_count;
    const auto period = static_cast<std::uint32_t>(parameters_.visual_period);
    state.visual_phase = state.visual_phase + 1 >= period ? 0 : state.visual_phase + 1;
  }

  template <class Decoder>
  static bool forward(const State& state, Decoder& ws) {
    std::array<std::int32_t, latent_size> z{};
    for (std::size_t i = 0; i < latent_size; ++i) z[i] = state.z[i].raw();
    return quantized_decoder_forward<z_bits, activation_bits, Path>(z.data(), ws);
  }

  T joint(const Workspace& ws, std::size_t j) const {
    return q_mean_[j] + q_std_[j] * T::from_raw(ws.proprio.output()[j]);
  }

  // sqrt(Sigma_v,p) in Q1.30: the model's 16-bit word shifted into place, exactly (a root <= 1 is at
  // most 2^30 + 2^14 raw, within int32).
  static PixelWeight pixel_root(std::size_t p) {
    constexpr int widen = Model::pixel_fraction_bits - Model::sigma_v_sqrt_fraction_bits;
    return PixelWeight::from_raw(static_cast<std::int32_t>(static_cast<std::int32_t>(Model::sigma_v_sqrt_u16[p]) << widen));
  }

  // w^_p = w_p c in Q1.30 (the header comment).
  PixelWeight pixel_weight(std::size_t p) const {
    if (parameters_.pixel_weighting == PixelWeighting::std_mask) return pixel_root(p);
    // Sigma_v,p as the square of its root (rounded once): the model keeps one table, not two.
    const PixelWeight root = pixel_root(p);
    const PixelWeight var = root * root;
    return var_v_min_ / (var > var_v_min_ ? var : var_v_min_);
  }

  // slicing: the visual pathway runs time-sliced when visual_slices > 1 (not in warm-up).
  Output update(State& state, Workspace& ws, const Sensors* sensors, const T* image, const Goal* goal,
                bool visual_step, bool act, bool slicing) const {
    Output out{};
    out.free_energy = state.free_energy;
    if ((sensors && !all_finite(*sensors)) || (goal && !all_finite(goal->q))) {
      out.status = safety_.hold_after_bad_input(state.safety, out.torque);
      return out;
    }
    const T* sensed_image = sensors ? image : nullptr;
    const T* goal_image = goal ? goal->image : nullptr;
    const bool sliced = slicing && parameters_.visual_slices > 1;
    const bool run_visual = !sliced && visual_step && parameters_.k_v > Step(0) && (sensed_image || goal_image);

    bool decoded = forward(state, ws.proprio);
    if (run_visual) decoded = forward(state, ws.visual) && decoded;
    Vector mu{};
    for (std::size_t j = 0; j < N; ++j) mu[j] = joint(ws, j);

    T free_energy = T(0);
    std::int32_t* cq = ws.proprio.output_cotangent();  // over g_q, which mu has already read
    for (std::size_t j = 0; j < N; ++j) {
      T e = T(0);
      if (sensors) {
        const T e_q = sensors->q[j] - mu[j];
        e += e_q;
        free_energy += p_q_[j] * e_q * e_q;
      }
      if (goal) e += goal->q[j] - mu[j];
      cq[j] = multiply_as<Cotangent>(q_std_p_q_[j], e).raw();
    }
    decoded = quantized_decoder_vjp<Path>(ws.proprio, ws.dz_proprio.data()) && decoded;

    if (run_visual) {
      const std::int32_t* g = ws.visual.output();
      std::int32_t* cv = ws.visual.output_cotangent();  // == g: pixel p's cotangent replaces g_p once read
      T sensed_sq = T(0), goal_sq = T(0), weighted_sq = T(0);
      for (std::size_t p = 0; p < image_size; ++p) {
        const PixelWeight w = pixel_weight(p);
        const T predicted = T::from_raw(g[p]);
        T e = T(0);
        if (sensed_image) {
          const T e_v = sensed_image[p] - predicted;
          const T e_v_sq = e_v * e_v;
          e += e_v;
          sensed_sq += e_v_sq;
          weighted_sq += multiply_as<T>(w, e_v_sq);
        }
        if (goal_image) {
          const T e_d = goal_image[p] - predicted;
          e += e_d;
          goal_sq += e_d * e_d;
        }
        cv[p] = multiply_as<Cotangent>(w, e).raw();
      }
      const JointVector<T, 3> sums = {sensed_sq, goal_sq, weighted_sq};
      if (!all_finite(sums)) {
        out.status = safety_.hold_after_bad_input(state.safety, out.torque);
        return out;
      }
      decoded = quantized_decoder_vjp<Path>(ws.visual, ws.dz_visual.data()) && decoded;
      out.visual_updated = true;
      out.image_error = sensed_sq / T(static_cast<int>(image_size));
      out.goal_image_error = goal_sq / T(static_cast<int>(image_size));
      free_energy += pixel_energy_scale_ * weighted_sq;
    }

    // The sliced visual pathway: this step's share of the sequence in flight.
    MaifVisualSequence<T> sequence = state.visual_sequence;
    bool sequence_done = false;
    if (sliced) {
      if (!sequence.active && visual_step && parameters_.k_v > Step(0) && (sensed_image || goal_image)) {
        sequence = MaifVisualSequence<T>{};
        sequence.active = true;
        sequence.image = sensed_image;
        sequence.goal_image = goal_image;
        for (std::size_t i = 0; i < latent_size; ++i) ws.z_snapshot[i] = state.z[i].raw();
      }
      if (sequence.active) {
        bool slice_ok = true;
        if (!run_visual_slice(sequence, ws, out, slice_ok)) {  // a non-finite pixel sum: the sequence is abandoned
          state.visual_sequence = MaifVisualSequence<T>{};
          out.status = safety_.hold_after_bad_input(state.safety, out.torque);
          return out;
        }
        if (!slice_ok) {  // a decoder value overflowed: abandon the sequence, fault this step (below)
          sequence = MaifVisualSequence<T>{};
          decoded = false;
        } else if (sequence.cursor.stage >= SlicedPlan::done_stage) {
          sequence_done = true;
          out.visual_updated = true;
          out.image_error = sequence.sensed_sq / T(static_cast<int>(image_size));
          out.goal_image_error = sequence.goal_sq / T(static_cast<int>(image_size));
          free_energy += pixel_energy_scale_ * sequence.weighted_sq;
          sequence = MaifVisualSequence<T>{};
        }
      }
    }

    // z update: z += dt z_rate (k_q dz_q + k_v / c dz_v), the gains applied to dz (header comment).
    std::array<Belief, latent_size> z{};
    bool finite = decoded;
    for (std::size_t i = 0; i < latent_size; ++i) {
      z[i] = state.z[i] + multiply_as<Belief>(z_gain_q_, Cotangent::from_raw(ws.dz_proprio[i]));
      if (run_visual || sequence_done) z[i] += multiply_as<Belief>(z_gain_v_, Cotangent::from_raw(ws.dz_visual[i]));
      finite = finite && isfinite(z[i]);
    }

    // Beliefs and action from this step's state (forward Euler), in the integrator format as PAIF's.
    const Step dt = parameters_.dt;
    const T k_mu = parameters_.k_mu;
    JointVector<Belief, N> mu_prime{}, mu_double_prime{}, action = state.action;
    for (std::size_t j = 0; j < N; ++j) {
      const Belief e_muprime = state.mu_double_prime[j] + state.mu_prime[j];
      const T f_muprime = T(e_muprime);
      Belief drive = -multiply_as<Belief>(p_muprime_[j], e_muprime);
      free_energy += p_muprime_[j] * f_muprime * f_muprime;
      if (sensors) {
        const Belief e_qdot = Belief(sensors->qdot[j]) - state.mu_prime[j];
        const T f_qdot = T(e_qdot);
        drive += multiply_as<Belief>(p_qdot_[j], e_qdot);
        free_energy += p_qdot_[j] * f_qdot * f_qdot;
      }
      if (goal) {
        const Belief e_mu = state.mu_prime[j] + Belief(mu[j]) - Belief(goal->q[j]);
        const T f_mu = T(e_mu);
        drive -= multiply_as<Belief>(p_mu_[j], e_mu);
        free_energy += p_mu_[j] * f_mu * f_mu;
      }
      mu_prime[j] = state.mu_prime[j] + multiply_as<Belief>(dt, state.mu_double_prime[j] + multiply_as<Belief>(k_mu, drive));
      mu_double_prime[j] = state.mu_double_prime[j] - multiply_as<Belief>(dt_k_mu_p_muprime_[j], e_muprime);
      if (act && sensors) {
        const Belief e_q = Belief(sensors->q[j]) - Belief(mu[j]);
        const Belief e_qdot = Belief(sensors->qdot[j]) - state.mu_prime[j];
        action[j] -= multiply_as<Belief>(dt_k_a_, multiply_as<Belief>(p_q_[j], e_q) + multiply_as<Belief>(p_qdot_[j], e_qdot));
      }
    }
    const JointVector<T, 1> energy = {free_energy};
    if (!finite || !all_finite(mu) || !all_finite(mu_prime) || !all_finite(mu_double_prime) || !all_finite(action) ||
        !all_finite(energy)) {
      out.status = safety_.hold_after_bad_command(state.safety, out.torque);
      state.visual_sequence = sequence;  // a fault step keeps the slice's progress (maif.hpp)
      return out;
    }
    if (act) {
      Vector command{};
      for (std::size_t j = 0; j < N; ++j) command[j] = T(action[j]);
      out.status = safety_.limit(state.safety, command, out.torque);
      if (out.status.fault()) {
        state.visual_sequence = sequence;
        return out;
      }
    } else {
      out.torque = state.safety.last_torque;
    }
    state.z = z;
    state.mu_prime = mu_prime;
    state.mu_double_prime = mu_double_prime;
    state.visual_sequence = sequence;
    if (act) {
      if (parameters_.hold_action_at_limits) {
        for (std::size_t j = 0; j < N; ++j) state.action[j] = Belief(out.torque[j]);
      } else {
        state.action = action;
      }
    }
    state.free_energy = free_energy;
    out.mu = mu;
    for (std::size_t j = 0; j < N; ++j) out.mu_prime[j] = T(mu_prime[j]);
    out.free_energy = free_energy;
    return out;
  }

  // One slice of the sequence in flight (maif.hpp's run_visual_slice, in integers). False when its
  // pixel stage found a non-finite sum; ok cleared when a decoder value overflowed.
  bool run_visual_slice(MaifVisualSequence<T>& sequence, Workspace& ws, Output& out, bool& ok) const {
    const auto slices = static_cast<std::uint32_t>(parameters_.visual_slices);
    const bool last = sequence.slice + 1 >= slices;
    const std::uint32_t target = sliced_decoder_target(SlicedPlan::total_work, sequence.slice, slices);
    const std::uint32_t before = sequence.cursor.work_done;
    // The pixel stage: the unsliced loop's arithmetic, pixel by pixel (its sums in the same order).
    const auto pixel = [&](std::size_t p, std::int32_t g) {
      const PixelWeight w = pixel_weight(p);
      const T predicted = T::from_raw(g);
      T e = T(0);
      if (sequence.image) {
        const T e_v = sequence.image[p] - predicted;
        const T e_v_sq = e_v * e_v;
        e += e_v;
        sequence.sensed_sq += e_v_sq;
        sequence.weighted_sq += multiply_as<T>(w, e_v_sq);
      }
      if (sequence.goal_image) {
        const T e_d = sequence.goal_image[p] - predicted;
        e += e_d;
        sequence.goal_sq += e_d * e_d;
      }
      return multiply_as<Cotangent>(w, e).raw();
    };
    run_quantized_sliced_decoder<z_bits, activation_bits, typename Model::visual_decoder, sliced_pixel_work>(
        sequence.cursor, target, last, ws.z_snapshot.data(), ws.visual, ws.dz_visual.data(), ok, pixel);
    out.visual_work = sequence.cursor.work_done - before;
    ++sequence.slice;
    if (!sequence.pixels_checked && sequence.cursor.stage > SlicedPlan::pixel_stage) {
      const JointVector<T, 3> sums = {sequence.sensed_sq, sequence.goal_sq, sequence.weighted_sq};
      if (!all_finite(sums)) return false;
      sequence.pixels_checked = true;
    }
    return true;
  }

  Parameters parameters_;
  Step z_gain_q_{}, z_gain_v_{}, dt_k_a_{};
  T pixel_energy_scale_{};
  PixelWeight var_v_min_{};
  Vector p_q_{}, p_qdot_{}, p_mu_{}, p_muprime_{}, q_std_p_q_{};
  JointVector<Step, N> dt_k_mu_p_muprime_{};
  TorqueSafety<T, N> safety_;
};

}  // namespace maif::kernel
