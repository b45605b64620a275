#pragma once
// MAIF: the multimodal VAE active-inference torque controller of Meo and Lanillos (the paper's
// Sec. III and Algorithm 1), with the trained decoders baked in by maif-codegen. The latent state z
// (the MVAE's 1x16x16 map) is the belief; the joint belief is its decoding mu = g_q(z); mu' and mu''
// follow PAIF's equations with mu = g_q(z) (paif.hpp).
//
// Model: a MaifModel (model.hpp), as maif-codegen emits them (`maif::model::<name>`, header
// "maif/model/<name>.hpp"): decoders Model::visual_decoder / proprio_decoder, normalisation
// Model::q_mean / q_std, sensory variances Model::sigma_q (per joint, rad^2) and Model::sigma_v (per
// pixel). Parameters: maif_parameters.hpp (the paper's defaults and the one tuned set). The goal,
// state, workspace and output types: maif_state.hpp (shared with the fixed-point Maif). Conversions:
//   joints   dec_q predicts normalised joints: mu = q_mean + q_std * g_q_n(z) [rad]. A joint error e
//            in rad enters the VJP at the normalised output as q_std * e (chain rule).
//   images   dec_v predicts [0,1] intensities; camera and goal images are [0,1], H x W row-major.
//
// One step at fixed dt (all rates from the current state, then forward Euler, as Algorithm 1):
//   forward      g_v(z) (visual steps only), g_q(z); mu = q_mean + q_std g_q_n(z)
//   precisions   P_q = 1/var_q, P_qdot = 1/var_qdot, P_mu = 1/var_mu, P_mu' = 1/var_muprime;
//                per pixel w_p (see PixelWeighting)
//   z rate       zdot = k_q J_q^T [q_std P_q ((q - mu) + (q_d - mu))]            joint terms
//                     + k_v J_v^T [w ((I - g_v) + (I_d - g_v))]                   image terms
//                ONE input-VJP per decoder carries the sensory and the goal error together (the
//                VJP is linear in its cotangent). z += dt z_rate zdot.
//   beliefs      mu'_dot  = mu'' + k_mu ( P_qdot (qdot - mu') - P_mu (mu' + mu - q_d) - P_mu' (mu'' + mu') )
//                mu''_dot = -k_mu P_mu' (mu'' + mu')
//   action       u -= dt k_a ( P_q (q - mu) + P_qdot (qdot - mu') + k_a_v d_v ), then TorqueSafety
//                (k_a_v = 0, the default, is the paper's law: the action sees proprioceptive errors only)
//   free energy  F = sum_j P_q e_q^2 + P_qdot e_qdot^2 + P_mu e_mu^2 + P_mu' e_mu'^2  (as PAIF's)
//                  + sum_p w_p (I_p - g_v,p)^2 on visual steps with an image
//                evaluated at this step's state before the update.
//
// Visual action (an extension, off by default): the paper's general action law (its eq. 9) sums the
// sensory prediction errors of every modality the action changes, and its MAIF keeps only the
// proprioceptive ones. With k_a_v > 0 the image error acts on the torque too: on a step with a camera
// frame, d_v = q_std . J_qn(z) J_v(z)^T [k_v w (I - g_v)] is the joint-space direction [rad] in which
// the sensed image pulls the belief (the seen arm minus the believed arm, mapped through both
// decoders' Jacobians; one input-VJP of the joint decoder per joint, ~7 x 41k multiply-adds); it is held
// until the next frame. Its sign follows the proprioceptive term's (the action moves the arm so that the
// camera sees it where the belief is), as Pezzato et al.'s sign-only d q / d a. d_v is computed on the
// steps the caller marks as carrying a new camera frame (step()'s `new_frame`; a caller that passes the
// latest frame on every step holds it between frames). Why: with the action
// driven by proprioception alone, a biased encoder moves the true arm off the goal by the bias whatever
// the camera shows (at rest the action nulls q - mu, so the image can only shift the belief, and the
// measured angle follows it); with this term the image can pull the true arm back. With k_a_v > 0 a
// step with a new frame runs the sensed image term alone (no goal image term on that one step, e.g. one
// step in 100 with a 10 Hz camera at 1 kHz), so one visual VJP per step still serves the z update and d_v.
//
// Visual term every N steps: with visual_period = N the image terms (sensory and goal) and hence the
// visual decoder's forward and VJP run only on every N-th committed step (visual_phase == 0), and on those only if
// the caller passes an image (a camera that has no new frame passes nullptr: no sensory image term
// that step; the goal image term still runs if a goal image is given). Other steps run only the
// joint decoder (~100x cheaper). The image terms are not rescaled by N: k_v acts per visual step.
// Occluded or noisy frames are just the image the caller passes.
//
// Time-sliced visual pathway (visual_slices = S > 1; 1, the default, is the pathway above, unchanged):
// one visual step's work (the visual decoder's forward pass, the pixel errors and the input-VJP) does
// not fit one control period on a microcontroller (mvae128: 12.7 M multiply-adds), so it is spread
// over S consecutive committed steps (sliced_decoder.hpp), while the joint pathway (joint decoder
// forward + VJP, mu', mu'', action) runs every step as usual:
//   start    a step with visual_phase == 0, k_v > 0 and an image or a goal image, and no sequence in
//            flight: the kernel copies z into the workspace (the snapshot z_s) and keeps the two
//            image POINTERS (not copies: 2 x 64 KB for mvae128) in MaifState::visual_sequence
//   slices   that step and the next S - 1 committed steps each run a share of the work: slice k runs
//            units until the sequence's cumulative work reaches sliced_decoder_target(total, k, S), so
//            a step does at most ceil(total / S) plus one unit (Output::visual_work says how much)
//   apply    on the S-th step (Output::visual_updated) the image terms' dz, computed at z_s, enters
//            that step's z update once: z += dt z_rate (dz_joint(z) + dz_image(z_s)), the same k_v and
//            z_rate as an unsliced visual step; its weighted image error enters that step's F and
//            image_error / goal_image_error report it
// Caller contract: the image and goal image passed on the starting step must stay valid and unchanged
// until the step that reports visual_updated (they are read in the pixel stage, in the sequence's
// middle steps): a double-buffered camera whose frames come at most every visual_period steps
// satisfies it. Images passed on the other steps are not read. A non-finite pixel sum abandons the
// sequence (that step holds the torque and reports a fault, as an unsliced bad image does). A step
// that faults for another reason after its slice ran (a non-finite update, a torque fault) commits
// nothing else but keeps the sequence's progress: the slice's work depends only on z_s and the
// images, and the sequence cannot run a slice twice (its stages overwrite the buffers that the
// stages before read, sliced_decoder.hpp); if it was the last slice, that frame's image dz is
// dropped. A step refused for bad sensors or goal runs no slice.
// visual_period >= visual_slices (one frame's work ends before the next frame's starts); k_a_v must be
// 0 (the visual action needs the joint decoder's Jacobian at z_s: not sliced). warm_up() runs unsliced
// (start-up, not real time) and abandons a sequence in flight, as reset() does. While a sequence's
// output-layer stage runs, Output::predicted_image is partly the next frame's prediction. Both decoder
// paths run the same sliced arithmetic, the reference path's order of sums (sliced_decoder.hpp): with
// DecoderPath::reference the sliced dz equals the unsliced one bit for bit, with DecoderPath::fast to
// rounding. The fixed-point MAIF (maif_fixed.hpp) runs the same sequence in integers.
//
// Modes:
//   step()      normal: sensory + goal terms, action.
//   imagine()   mental simulation (the paper's "imagined" run): goal terms only, no sensors, no
//               action (the torque reported is the last one sent, unchanged).
//   warm_up()   start-up: sensory terms only, no goal, no action, repeated (the paper: 300 times).
// Start-up: reset() takes z0, which the caller computes with the model's encoders from the first
// (q, I) (encode_latent, encoder.hpp; encoders never run in the real-time step), then warm_up().
//
// Safety: as every kernel, the torque leaves through TorqueSafety; non-finite sensors, goal or images
// (detected through the errors they produce) or an overflow in the law hold the last safe torque,
// flag a fault and commit nothing. With hold_action_at_limits the integrator u is reset to the torque
// actually sent (integrator clamping), as PAIF.
//
// Use:
//   using M = maif::model::mvae128;
//   static const Maif<float, M> maif(MaifParameters<float, M>{}, panda_joint_limits<float>());
//   static MaifState<float, M> state;  static MaifWorkspace<float, M> ws;   // caller-owned, no heap
//   maif.reset(state, z0, first_sensors);  maif.warm_up(state, ws, first_sensors, first_image, 300);
//   every dt: auto out = maif.step(state, ws, sensors, image_or_null, MaifGoal<float, 7>{q_d, I_d});
// The controller object is small (gains and limits); the workspace holds the decoders' ping-pong
// buffers, outputs and ReLU bits (decoder.hpp) and is large (mvae128: 0.4 MB), so keep it static or
// inside a heap-allocated owner, not on a small stack. The C interface (maif/maif.h) places all three in one caller-provided block.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "maif/kernel/control_output.hpp"
#include "maif/kernel/decoder.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/maif_parameters.hpp"
#include "maif/kernel/maif_state.hpp"
#include "maif/kernel/model.hpp"
#include "maif/kernel/scalar_formats.hpp"
#include "maif/kernel/sliced_decoder.hpp"
#include "maif/kernel/torque_safety.hpp"

namespace maif::kernel {

template <class T, MaifModel Model, DecoderPath Path>
class Maif {
 public:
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

  static_assert(DecoderShape<typename Model::proprio_decoder>::output_size == N, "joint decoder output");
  static_assert(DecoderShape<typename Model::visual_decoder>::output_size == image_size, "image decoder output");
  static_assert(DecoderShape<typename Model::visual_decoder>::input_size == latent_size, "latent size");
  static_assert(DecoderShape<typename Model::proprio_decoder>::input_size == latent_size, "latent size");

  // `parameters` must pass parameters_error() and `limits` limits_error().
  constexpr Maif(const Parameters& parameters, const JointLimits<T, N>& limits)
      : parameters_(parameters), safety_(limits, parameters.dt) {
    for (std::size_t i = 0; i < N; ++i) {
      p_q_[i] = T(1) / parameters.var_q[i];
      p_qdot_[i] = T(1) / parameters.var_qdot[i];
      p_mu_[i] = T(1) / parameters.var_mu[i];
      p_muprime_[i] = T(1) / parameters.var_muprime[i];
    }
  }

  // z = z0 (latent_size values, from the encoders), mu' = qdot0, mu'' = 0, u = 0. Returns a fault
  // status (and zeroes the state) if z0 or `initial` is not finite.
  SafetyStatus reset(State& state, const T* z0, const Sensors& initial) const {
    using std::isfinite;
    bool finite = all_finite(initial);
    for (std::size_t i = 0; i < latent_size; ++i) finite = finite && isfinite(z0[i]);
    for (std::size_t i = 0; i < latent_size; ++i) state.z[i] = finite ? z0[i] : T(0);
    state.mu_prime = finite ? initial.qdot : filled<T, N>(T(0));
    state.mu_double_prime = filled<T, N>(T(0));
    state.action = filled<T, N>(T(0));
    state.visual_error = filled<T, N>(T(0));
    state.free_energy = T(0);
    state.step_count = 0;
    state.visual_phase = 0;
    state.visual_sequence = MaifVisualSequence<T>{};
    safety_.reset(state.safety);
    SafetyStatus status{};
    status.non_finite_input = !finite;
    return status;
  }

  // Start-up refinement: `iterations` belief updates with the sensory terms only (joints, velocity,
  // image if not null; visual_period ignored: every iteration sees the image), no goal, no action.
  // Stops at the first non-finite iteration and returns its fault status.
  SafetyStatus warm_up(State& state, Workspace& ws, const Sensors& sensors, const T* image, int iterations) const {
    state.visual_sequence = MaifVisualSequence<T>{};  // its workspace values are about to be overwritten
    for (int i = 0; i < iterations; ++i) {
      const Output out = update(state, ws, &sensors, image, nullptr, true, false, false, false);
      if (out.status.fault()) return out.status;
    }
    return SafetyStatus{};
  }

  // One control step (normal mode). `image`: the latest camera frame or nullptr (none); `new_frame`:
  // the frame arrived since the last step (only the visual action, k_a_v > 0, distinguishes).
  Output step(State& state, Workspace& ws, const Sensors& sensors, const T* image, const Goal& goal,
              bool new_frame = true) const {
    Output out = update(state, ws, &sensors, image, &goal, state.visual_phase == 0, true, new_frame, true);
    if (!out.status.fault()) advance(state);
    return out;
  }

  // One step of mental simulation: the goal terms only, no sensors, no action.
  Output imagine(State& state, Workspace& ws, const Goal& goal) const {
    Output out = update(state, ws, nullptr, nullptr, &goal, state.visual_phase == 0, false, false, true);
    if (!out.status.fault()) advance(state);
    return out;
  }

  // g_q(z) in rad for any z (e.g. to log the belief after warm_up); runs the joint decoder.
  Vector decode_joints(const State& state, Workspace& ws) const {
    decoder_forward<Path>(state.z.data(), ws.proprio);
    Vector mu{};
    for (std::size_t j = 0; j < N; ++j) mu[j] = T(Model::q_mean[j]) + T(Model::q_std[j]) * ws.proprio.output()[j];
    return mu;
  }

  constexpr const Parameters& parameters() const { return parameters_; }

  // w_p of pixel p (PixelWeighting). Computed where it is used rather than kept in a table: the
  // controller then holds no image-sized array (no RAM table, nothing to initialise at start-up), and
  // the std mask's square roots come baked into the model's read-only data when maif-codegen provides
  // them (Model::sigma_v_sqrt, used for T = float, where it equals sqrt(T(sigma_v)) bit for bit,
  // IEEE square roots being correctly rounded). One division per pixel on a visual step.
  T pixel_precision(std::size_t p) const {
    if (parameters_.pixel_weighting == PixelWeighting::std_mask) return pixel_std(p) / parameters_.visual_mask_scale;
    const T var = T(Model::sigma_v[p]);
    return T(1) / (var > parameters_.var_v_min ? var : parameters_.var_v_min);
  }

  // The sliced visual pathway's work units (sliced_decoder.hpp): a pixel unit (precision, errors,
  // cotangent: a division and about four multiply-adds) counts as `sliced_pixel_work` multiply-adds.
  static constexpr std::uint32_t sliced_pixel_work = 4;
  using SlicedPlan = SlicedDecoderPlan<typename Model::visual_decoder, sliced_pixel_work>;
  // Work of one sliced sequence, and the largest unit (a slice's possible overrun of its share).
  static constexpr std::uint32_t sliced_visual_work_total() { return SlicedPlan::total_work; }
  static constexpr std::uint32_t sliced_visual_work_max_unit() { return SlicedPlan::max_unit_work; }

  // Multiply-adds of one step: both decoders forward + VJP on a visual step, the joint decoder's only
  // otherwise (element-wise work not counted).
  static constexpr std::uint64_t multiply_adds(bool visual_step) {
    return 2 * (DecoderShape<typename Model::proprio_decoder>::multiply_adds +
                (visual_step ? DecoderShape<typename Model::visual_decoder>::multiply_adds : 0));
  }

 private:
  // The step counters after a committed step: visual_phase counts 0 .. visual_period - 1 (a 32-bit
  // compare instead of a 64-bit modulo, which a 32-bit MCU does in a library call every step).
  static void advance(State& state, std::uint32_t period) {
    ++state.step_count;
    state.visual_phase = state.visual_phase + 1 >= period ? 0 : state.visual_phase + 1;
  }
  void advance(State& state) const { advance(state, static_cast<std::uint32_t>(parameters_.visual_period)); }

  // sqrt(Sigma_v,p): baked by the generator when the model carries it, else computed.
  static T pixel_std(std::size_t p) {
    if constexpr (std::is_same_v<T, float> && requires { Model::sigma_v_sqrt[0]; }) {
      return Model::sigma_v_sqrt[p];
    } else {
      using std::sqrt;
      return sqrt(T(Model::sigma_v[p]));
    }
  }

#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
  // update()'s pixel loop in the unpinned float builds (decoder_vector.hpp), float_lanes pixels at a time.
  // The scalar loop's three sums add 3 x 16k squares one after another (mvae128), a chain the compiler
  // may not reorder: about 5 % of a MAIF episode's CPU. Here each pixel's precision, errors and cotangent
  // come from the same operations as in the scalar loop (the same bits: the cotangent is what moves z),
  // and the three sums from float_lanes partial sums (pixel p into p % float_lanes, added in lane order
  // at the end), which round differently from the pinned builds' running sums; they feed only F, the
  // image errors and the finiteness check. Returns the pixels done (whole vectors; the rest is scalar).
  static constexpr bool vector_pixel_loop =
      std::is_same_v<T, float> && decoder_detail::unpinned_float_kernels && requires { Model::sigma_v_sqrt[0]; };
  std::size_t pixel_terms_vector(const T* g, const T* sensed_image, const T* goal_image, T* cv, T& sensed_sq,
                                 T& goal_sq, T& weighted_sq) const {
    using decoder_detail::broadcast, decoder_detail::float_vector, decoder_detail::load_vector,
        decoder_detail::store_vector;
    constexpr std::size_t lanes = decoder_detail::float_lanes, whole = image_size / lanes * lanes;
    const bool std_mask = parameters_.pixel_weighting == PixelWeighting::std_mask;
    const float_vector scale = broadcast(parameters_.visual_mask_scale), var_min = broadcast(parameters_.var_v_min),
                       one = broadcast(T(1)), k_v = broadcast(parameters_.k_v), zero = float_vector{};
    float_vector sensed = zero, goal = zero, weighted = zero;
    for (std::size_t p = 0; p < whole; p += lanes) {
      float_vector w;
      if (std_mask) {
        w = load_vector(Model::sigma_v_sqrt + p) / scale;
      } else {
        const float_vector var = load_vector(Model::sigma_v + p);
        w = one / (var > var_min ? var : var_min);
      }
      const float_vector predicted = load_vector(g + p);
      float_vector e = zero;
      if (sensed_image) {
        const float_vector e_v = load_vector(sensed_image + p) - predicted;
        e += e_v;
        sensed += e_v * e_v;
        weighted += w * e_v * e_v;
      }
      if (goal_image) {
        const float_vector e_d = load_vector(goal_image + p) - predicted;
        e += e_d;
        goal += e_d * e_d;
      }
      store_vector(cv + p, k_v * w * e);
    }
    for (std::size_t l = 0; l < lanes; ++l) {
      sensed_sq += sensed[l];
      goal_sq += goal[l];
      weighted_sq += weighted[l];
    }
    return whole;
  }
#endif

  // The common law. sensors == nullptr: no sensory terms; goal == nullptr: no goal terms;
  // visual_step: the image terms may run; act: integrate and send the action; slicing: the visual
  // pathway runs time-sliced when visual_slices > 1 (not in warm-up).
  Output update(State& state, Workspace& ws, const Sensors* sensors, const T* image, const Goal* goal,
                bool visual_step, bool act, bool new_frame, bool slicing) const {
    using std::isfinite;
    Output out{};
    out.free_energy = state.free_energy;
    out.predicted_image = ws.visual.output();
    if ((sensors && !all_finite(*sensors)) || (goal && !all_finite(goal->q))) {
      out.status = safety_.hold_after_bad_input(state.safety, out.torque);
      return out;
    }
    const T* sensed_image = sensors ? image : nullptr;
    const bool visual_action = parameters_.k_a_v > T(0) && act && new_frame && sensed_image != nullptr;
    const T* goal_image = goal && !visual_action ? goal->image : nullptr;
    const bool sliced = slicing && parameters_.visual_slices > 1;
    const bool run_visual = !sliced && visual_step && parameters_.k_v > T(0) && (sensed_image || goal_image);

    // Forward passes and the joint belief.
    decoder_forward<Path>(state.z.data(), ws.proprio);
    if (run_visual) decoder_forward<Path>(state.z.data(), ws.visual);
    Vector mu{};
    for (std::size_t j = 0; j < N; ++j) mu[j] = T(Model::q_mean[j]) + T(Model::q_std[j]) * ws.proprio.output()[j];

    // Joint cotangent at the normalised output, and the joint part of F.
    T free_energy = T(0);
    T* cq = ws.proprio.output_cotangent();
    for (std::size_t j = 0; j < N; ++j) {
      T e = T(0);
      if (sensors) {
        const T e_q = sensors->q[j] - mu[j];
        e += e_q;
        free_energy += p_q_[j] * e_q * e_q;
      }
      if (goal) e += goal->q[j] - mu[j];
      cq[j] = parameters_.k_q * T(Model::q_std[j]) * p_q_[j] * e;
    }
    decoder_vjp<Path>(ws.proprio, ws.dz_proprio.data());

    // Image cotangent, errors and the image part of F.
    Vector visual_error = state.visual_error;
    if (run_visual) {
      const T* g = ws.visual.output();
      T* cv = ws.visual.output_cotangent();
      T sensed_sq = T(0), goal_sq = T(0), weighted_sq = T(0);
      std::size_t first_scalar_pixel = 0;
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
      if constexpr (vector_pixel_loop)
        first_scalar_pixel = pixel_terms_vector(g, sensed_image, goal_image, cv, sensed_sq, goal_sq, weighted_sq);
#endif
      for (std::size_t p = first_scalar_pixel; p < image_size; ++p) {
        const T w = pixel_precision(p);
        T e = T(0);
        if (sensed_image) {
          const T e_v = sensed_image[p] - g[p];
          e += e_v;
          sensed_sq += e_v * e_v;
          weighted_sq += w * e_v * e_v;
        }
        if (goal_image) {
          const T e_d = goal_image[p] - g[p];
          e += e_d;
          goal_sq += e_d * e_d;
        }
        cv[p] = parameters_.k_v * w * e;
      }
      const JointVector<T, 3> sums = {sensed_sq, goal_sq, weighted_sq};
      if (!all_finite(sums)) {  // the decoder output is finite, so an image was not
        out.status = safety_.hold_after_bad_input(state.safety, out.torque);
        return out;
      }
      decoder_vjp<Path>(ws.visual, ws.dz_visual.data());
      out.visual_updated = true;
      if (visual_action) {  // d_v_j = q_std_j grad_z(g_qn,j) . dz_visual, at this step's z
        for (std::size_t j = 0; j < N; ++j) {
          T* c = ws.proprio.output_cotangent();
          for (std::size_t k = 0; k < N; ++k) c[k] = k == j ? T(1) : T(0);
          decoder_vjp<Path>(ws.proprio, ws.dz_joint.data());
          T d = T(0);
          for (std::size_t i = 0; i < latent_size; ++i) d += ws.dz_joint[i] * ws.dz_visual[i];
          visual_error[j] = T(Model::q_std[j]) * d;
        }
      }
      out.image_error = sensed_sq / T(image_size);
      out.goal_image_error = goal_sq / T(image_size);
      free_energy += weighted_sq;
    }

    // The sliced visual pathway: this step's share of the sequence in flight.
    MaifVisualSequence<T> sequence = state.visual_sequence;
    bool sequence_done = false;
    if (sliced) {
      if (!sequence.active && visual_step && parameters_.k_v > T(0) && (sensed_image || goal_image)) {
        sequence = MaifVisualSequence<T>{};
        sequence.active = true;
        sequence.image = sensed_image;
        sequence.goal_image = goal_image;
        for (std::size_t i = 0; i < latent_size; ++i) ws.z_snapshot[i] = T(state.z[i]);
      }
      if (sequence.active) {
        if (!run_visual_slice(sequence, ws, out)) {  // a non-finite image: the sequence is abandoned
          state.visual_sequence = MaifVisualSequence<T>{};
          out.status = safety_.hold_after_bad_input(state.safety, out.torque);
          return out;
        }
        if (sequence.cursor.stage >= SlicedPlan::done_stage) {
          sequence_done = true;
          out.visual_updated = true;
          out.image_error = sequence.sensed_sq / T(image_size);
          out.goal_image_error = sequence.goal_sq / T(image_size);
          free_energy += sequence.weighted_sq;
          sequence = MaifVisualSequence<T>{};
        }
      }
    }

    // z update.
    const T z_step = parameters_.dt * parameters_.z_rate;
    std::array<T, latent_size> z{};
    bool finite = true;
    for (std::size_t i = 0; i < latent_size; ++i) {
      const T zdot = ws.dz_proprio[i] + (run_visual || sequence_done ? ws.dz_visual[i] : T(0));
      z[i] = state.z[i] + z_step * zdot;
      finite = finite && isfinite(z[i]);
    }

    // Beliefs mu', mu'' and the action, all from this step's state (forward Euler).
    const T dt = parameters_.dt, k_mu = parameters_.k_mu;
    Vector mu_prime{}, mu_double_prime{}, action = state.action;
    for (std::size_t j = 0; j < N; ++j) {
      const T e_muprime = state.mu_double_prime[j] + state.mu_prime[j];
      T drive = -p_muprime_[j] * e_muprime;
      free_energy += p_muprime_[j] * e_muprime * e_muprime;
      if (sensors) {
        const T e_qdot = sensors->qdot[j] - state.mu_prime[j];
        drive += p_qdot_[j] * e_qdot;
        free_energy += p_qdot_[j] * e_qdot * e_qdot;
      }
      if (goal) {
        const T e_mu = state.mu_prime[j] + mu[j] - goal->q[j];
        drive -= p_mu_[j] * e_mu;
        free_energy += p_mu_[j] * e_mu * e_mu;
      }
      mu_prime[j] = state.mu_prime[j] + dt * (state.mu_double_prime[j] + k_mu * drive);
      mu_double_prime[j] = state.mu_double_prime[j] - dt * k_mu * p_muprime_[j] * e_muprime;
      if (act && sensors)
        action[j] -= dt * parameters_.k_a *
                     (p_q_[j] * (sensors->q[j] - mu[j]) + p_qdot_[j] * (sensors->qdot[j] - state.mu_prime[j]) +
                      parameters_.k_a_v * visual_error[j]);
    }
    const JointVector<T, 1> energy = {free_energy};
    if (!finite || !all_finite(mu) || !all_finite(mu_prime) || !all_finite(mu_double_prime) ||
        !all_finite(action) || !all_finite(energy) || !all_finite(visual_error)) {
      out.status = safety_.hold_after_bad_command(state.safety, out.torque);
      state.visual_sequence = sequence;  // a fault step keeps the slice's progress (header comment)
      return out;
    }
    if (act) {
      out.status = safety_.limit(state.safety, action, out.torque);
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
    state.visual_error = visual_error;
    state.visual_sequence = sequence;
    if (act) state.action = parameters_.hold_action_at_limits ? out.torque : action;
    state.free_energy = free_energy;
    out.mu = mu;
    out.mu_prime = mu_prime;
    out.free_energy = free_energy;
    return out;
  }

  // One slice of the sequence in flight (slice k of S: work up to sliced_decoder_target(total, k, S),
  // all of the rest on the last). False when its pixel stage found a non-finite sum.
  bool run_visual_slice(MaifVisualSequence<T>& sequence, Workspace& ws, Output& out) const {
    const auto slices = static_cast<std::uint32_t>(parameters_.visual_slices);
    const bool last = sequence.slice + 1 >= slices;
    const std::uint32_t target = sliced_decoder_target(SlicedPlan::total_work, sequence.slice, slices);
    const std::uint32_t before = sequence.cursor.work_done;
    // The pixel stage: the unsliced loop's arithmetic, pixel by pixel (its sums in the same order).
    const auto pixel = [&](std::size_t p, T g) {
      const T w = pixel_precision(p);
      T e = T(0);
      if (sequence.image) {
        const T e_v = sequence.image[p] - g;
        e += e_v;
        sequence.sensed_sq += e_v * e_v;
        sequence.weighted_sq += w * e_v * e_v;
      }
      if (sequence.goal_image) {
        const T e_d = sequence.goal_image[p] - g;
        e += e_d;
        sequence.goal_sq += e_d * e_d;
      }
      return T(parameters_.k_v * w * e);
    };
    run_sliced_decoder<T, typename Model::visual_decoder, sliced_pixel_work>(
        sequence.cursor, target, last, ws.z_snapshot.data(), ws.visual, ws.dz_visual.data(), pixel);
    out.visual_work = sequence.cursor.work_done - before;
    ++sequence.slice;
    if (!sequence.pixels_checked && sequence.cursor.stage > SlicedPlan::pixel_stage) {
      const JointVector<T, 3> sums = {sequence.sensed_sq, sequence.goal_sq, sequence.weighted_sq};
      if (!all_finite(sums)) return false;  // the decoder output is finite, so an image was not
      sequence.pixels_checked = true;
    }
    return true;
  }

  Parameters parameters_;
  Vector p_q_{}, p_qdot_{}, p_mu_{}, p_muprime_{};
  TorqueSafety<T, N> safety_;
};

}  // namespace maif::kernel
