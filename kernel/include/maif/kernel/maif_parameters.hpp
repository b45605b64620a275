#pragma once
// The MAIF kernel's parameters (maif.hpp): the paper's defaults (MaifParameters), their check
// (parameters_error) and the one tuned set (MaifTuning, tuned_parameters) that `maif sim` runs with.
#include <cstddef>

#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/model.hpp"
#include "maif/kernel/scalar_formats.hpp"

namespace maif::kernel {

// How the per-pixel image precision w_p is derived from the dataset variance Sigma_v,p.
enum class PixelWeighting {
  // The paper's code: w_p = sqrt(Sigma_v,p) / visual_mask_scale (the training loss's precision mask
  // over a constant). Informative pixels (those that vary in the data) weigh most; static
  // background pixels weigh 0.
  std_mask,
  // The paper's text: w_p = 1 / max(Sigma_v,p, var_v_min), the inverse variance. Static background
  // pixels (variance 0) get the largest weight 1 / var_v_min.
  inverse_variance,
};

namespace maif_detail {

// The dataset's per-joint variance, with 1 for a joint that never moved in the data (variance 0,
// e.g. the paper's babbling holds q7 fixed): such a joint carries no information for z, and an
// infinite precision would make the step non-finite.
template <class T, class Model>
constexpr JointVector<T, Model::joint_count> dataset_var_q() {
  JointVector<T, Model::joint_count> v{};
  for (std::size_t j = 0; j < Model::joint_count; ++j)
    v[j] = Model::sigma_q[j] > 0 ? T(Model::sigma_q[j]) : T(1);
  return v;
}

}  // namespace maif_detail

// Defaults: the paper's values (Sec. IV-B) where it gives them, its code's otherwise; maif_tuned()
// below is the set tuned for our network, loop rate and plant. Variances are per joint.
// dt, k_v and var_v_min are StepConstant<T> (scalar_formats.hpp): small numbers that a fixed-point T
// would round coarsely (the tuned k_v = 1e-4 is 6.55 LSB of Q15.16); for float and double that is T.
template <class T, MaifModel Model>
struct MaifParameters {
  static constexpr std::size_t N = Model::joint_count;
  // z update (eq. up_z)
  T k_q = T(0.6);       // weight of the joint terms (paper k_q)
  StepConstant<T> k_v = StepConstant<T>(0.1);  // weight of the image terms (paper k_v); 0 = proprioception only
  T z_rate = T(100);    // 1/s: z += dt z_rate zdot. 100/s = the paper code's unit step per iteration
                        // at its ~100 Hz loop
  JointVector<T, N> var_q = maif_detail::dataset_var_q<T, Model>();  // Sigma_q [rad^2]: the
                        // dataset's joint variances (Model::sigma_q; 0 replaced by 1), z update and action
  PixelWeighting pixel_weighting = PixelWeighting::std_mask;
  T visual_mask_scale = T(0.0135);  // std_mask: w_p = sqrt(Sigma_v,p) / this (the paper code's 0.0135)
  StepConstant<T> var_v_min = StepConstant<T>(0.001);  // inverse_variance: floor of Sigma_v,p ([0,1] intensity^2)
  int visual_period = 1;            // image terms on every visual_period-th step (maif.hpp)
  int visual_slices = 1;            // a visual step's work spread over this many steps (maif.hpp,
                                    // "Time-sliced visual pathway"); 1 = all of it in the visual step
  T k_a_v = T(0);                   // visual action weight (maif.hpp); 0 = the paper's action law
  // beliefs mu', mu'' (eq. update:dotmu, update:ddotmu)
  JointVector<T, N> var_qdot = filled<T, N>(T(1.05));   // Sigma_qdot [rad^2/s^2] (paper code)
  JointVector<T, N> var_mu = filled<T, N>(T(2.5));      // Sigma_mu (paper)
  JointVector<T, N> var_muprime = filled<T, N>(T(1));   // Sigma_mu' (paper)
  T k_mu = T(11.67);  // belief gain (paper)
  // action
  T k_a = T(900);     // action gain (paper)
  StepConstant<T> dt = StepConstant<T>(0.001);  // control period, s
  bool hold_action_at_limits = true;  // integrator clamping, as PAIF
};

// nullptr when usable, else a one-line reason.
template <class T, MaifModel Model>
const char* parameters_error(const MaifParameters<T, Model>& p) {
  constexpr std::size_t N = Model::joint_count;
  const JointVector<T, N>* variances[] = {&p.var_q, &p.var_qdot, &p.var_mu, &p.var_muprime};
  for (const JointVector<T, N>* v : variances) {
    if (!all_finite(*v)) return "MAIF variances must be finite";
    for (const T& x : *v)
      if (!(x > T(0))) return "MAIF variances must be > 0";
  }
  using C = StepConstant<T>;
  const JointVector<T, 6> scalars = {p.k_q, p.z_rate, p.visual_mask_scale, p.k_mu, p.k_a, p.k_a_v};
  const JointVector<C, 3> small = {p.k_v, p.var_v_min, p.dt};
  if (!all_finite(scalars) || !all_finite(small)) return "MAIF gains, rates and dt must be finite";
  if (p.k_q < T(0) || p.k_v < C(0)) return "MAIF weights k_q and k_v must be >= 0";
  if (p.k_a_v < T(0)) return "MAIF visual action weight k_a_v must be >= 0";
  if (!(p.z_rate > T(0))) return "MAIF z_rate must be > 0";
  if (!(p.visual_mask_scale > T(0)) || !(p.var_v_min > C(0)))
    return "MAIF visual_mask_scale and var_v_min must be > 0";
  if (!(p.k_mu > T(0)) || !(p.k_a > T(0))) return "MAIF gains k_mu and k_a must be > 0";
  if (!(p.dt > C(0))) return "MAIF dt must be > 0";
  if (p.visual_period < 1) return "MAIF visual_period must be >= 1";
  if (p.visual_slices < 1) return "MAIF visual_slices must be >= 1";
  if (p.visual_period < p.visual_slices)
    return "MAIF visual_period must be >= visual_slices (a frame's sliced work must end before the next starts)";
  if (p.visual_slices > 1 && p.k_a_v > T(0)) return "MAIF visual action (k_a_v > 0) needs visual_slices = 1";
  return nullptr;
}

// The MAIF tuning, in one place: the values tuned on the shipped model in the paper's sequence task on
// this plant (README, "MAIF"), as one value for every joint. The action law then equals PAIF's
// (Sigma_q = Sigma_qdot = 1, k_a = 700: with the dataset's joint variances, ~0.1 rad^2, the position
// term is ten times the velocity term and the arm oscillates); z_rate 8000/s lets the belief g_q(z)
// settle within ~50 ms. k_v = 1e-4 (the paper: 0.1), swept on the model retrained on 240k frames
// (1e-4 .. 3e-2, with and without occlusion, in the default and the AVX2 trainer build). From 5e-4 on the
// image term makes the explicit z update amplify rounding: the -march=native fast path and the pinned
// golden build, which agree to 5e-7 (relative) over 100 steps at 1e-4, are 2 % apart in F after 16 steps
// at 5e-4 (tests/golden/test_native_fast_path.cpp), and at 1e-3 whether a goal ends within 1 cm flips
// between the builds (4/5 against 5/5). 1e-4 reaches 5/5 in both builds (worst 2.1 mm); occluding the
// camera changes the final errors by up to 1.7 mm (README, "MAIF"). k_q and the beliefs' Sigma_mu,
// Sigma_mu', k_mu are the paper's (MaifParameters).
// `maif sim` starts from these and its --maif-* flags replace single values (its --help prints them).
// k_a_v = 0: the paper's proprioceptive action law (the visual action of maif.hpp is off).
template <class T>
struct MaifTuning {
  T k_q = T(0.6), k_v = T(1e-4), z_rate = T(8000), k_a = T(700), k_a_v = T(0);
  T var_q = T(1), var_qdot = T(1), var_mu = T(2.5), var_muprime = T(1), k_mu = T(11.67);
};

// MaifParameters with a tuning applied (every joint the same value), at control period dt.
template <class T, MaifModel Model>
constexpr MaifParameters<T, Model> tuned_parameters(const MaifTuning<T>& tuning, T dt) {
  MaifParameters<T, Model> p;
  p.dt = dt;
  p.k_q = tuning.k_q;
  p.k_v = tuning.k_v;
  p.z_rate = tuning.z_rate;
  p.k_a = tuning.k_a;
  p.k_a_v = tuning.k_a_v;
  p.k_mu = tuning.k_mu;
  p.var_q = filled<T, Model::joint_count>(tuning.var_q);
  p.var_qdot = filled<T, Model::joint_count>(tuning.var_qdot);
  p.var_mu = filled<T, Model::joint_count>(tuning.var_mu);
  p.var_muprime = filled<T, Model::joint_count>(tuning.var_muprime);
  return p;
}

}  // namespace maif::kernel
