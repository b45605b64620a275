#pragma once
// The MAIF kernel's data (maif.hpp has the law and its whole story): the goal a step is given, the
// caller-owned state and workspace, a step's output, and the declaration of the controller class
// template Maif<T, Model, Path>, whose float/double definition is maif.hpp's and whose fixed-point
// specialisation is maif_fixed.hpp's. Apart so that the fixed-point kernel includes these types without
// the float law: editing the law does not recompile the fixed-point code.
#include <array>
#include <cstddef>
#include <cstdint>

#include "maif/kernel/control_output.hpp"
#include "maif/kernel/decoder.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/model.hpp"
#include "maif/kernel/scalar_formats.hpp"
#include "maif/kernel/sliced_decoder.hpp"
#include "maif/kernel/torque_safety.hpp"

namespace maif::kernel {

template <class T, std::size_t N>
struct MaifGoal {
  JointVector<T, N> q{};         // q_d, rad
  const T* image = nullptr;      // I_d: H x W [0,1] intensities (e.g. the goal pose rendered by the
                                 // camera); nullptr: no visual goal term
};

// A time-sliced visual step in flight (visual_slices > 1; header comment).
template <class T>
struct MaifVisualSequence {
  bool active = false;
  std::uint32_t slice = 0;             // slices run so far
  SlicedDecoderCursor cursor{};
  const T* image = nullptr;            // the starting step's images (caller contract: unchanged until
  const T* goal_image = nullptr;       // the sequence's last step)
  T sensed_sq = T(0), goal_sq = T(0), weighted_sq = T(0);  // the pixel stage's sums
  bool pixels_checked = false;         // the sums were found finite
};

template <class T, MaifModel Model>
struct MaifState {
  static constexpr std::size_t N = Model::joint_count;
  // The integrators are IntegratorScalar<T> (T itself for float and double; finer than T in fixed
  // point, q_formats.hpp, so that small per-step increments do not round to zero).
  std::array<IntegratorScalar<T>, Model::latent_size> z{};  // the latent belief
  JointVector<IntegratorScalar<T>, N> mu_prime{};           // rad/s
  JointVector<IntegratorScalar<T>, N> mu_double_prime{};    // rad/s^2
  JointVector<IntegratorScalar<T>, N> action{};             // integrated action u, N m
  JointVector<T, N> visual_error{};       // d_v of the last camera frame, rad (0 unless k_a_v > 0)
  T free_energy = T(0);                   // F of the last committed step
  std::uint32_t step_count = 0;           // committed step() / imagine() calls since reset (wraps
                                          // after 2^32 steps, 49.7 days at 1 kHz; nothing depends on it)
  std::uint32_t visual_phase = 0;         // steps since the last visual step, 0 .. visual_period - 1
  MaifVisualSequence<T> visual_sequence{};  // visual_slices > 1 only
  SafetyState<T, N> safety{};
};

template <class T, MaifModel Model>
struct MaifWorkspace {
  DecoderWorkspace<T, typename Model::visual_decoder> visual;
  DecoderWorkspace<T, typename Model::proprio_decoder> proprio;
  std::array<T, Model::latent_size> dz_visual{}, dz_proprio{}, dz_joint{};
  std::array<T, Model::latent_size> z_snapshot{};  // visual_slices > 1: the z of the sequence in flight
};

template <class T, MaifModel Model>
struct MaifOutput : ControlOutput<T, Model::joint_count> {
  static constexpr std::size_t N = Model::joint_count;
  JointVector<T, N> mu{};        // g_q(z) at this step's z (before the update), rad: the predicted joints
  JointVector<T, N> mu_prime{};  // mu' after the update, rad/s
  const T* predicted_image = nullptr;  // g_v(z) (H x W, in the workspace; valid until the next call);
                                       // from the last visual step when visual_updated is false
  bool visual_updated = false;   // the visual decoder ran this step
  T image_error = T(0);          // mean_p (I_p - g_v,p)^2 this step (0 without an image this step)
  T goal_image_error = T(0);     // mean_p (I_d,p - g_v,p)^2 this step (0 without a goal image)
  T free_energy = T(0);          // F (header comment); on a fault step the last good step's F
  std::uint32_t visual_work = 0; // visual_slices > 1: the sliced visual work run this step
                                 // (multiply-adds, Maif::sliced_visual_work_total()); 0 otherwise
};

// The controller: maif.hpp (float, double and other floating-point-like scalars), maif_fixed.hpp
// (Fixed<S, F> with a quantised model).
template <class T, MaifModel Model, DecoderPath Path = DecoderPath::fast>
class Maif;

}  // namespace maif::kernel
