#pragma once
// The multimodal VAE: z = enc_q(q_n) + mu_v(I_n) (+ exp(logvar_v / 2) * eps when reparameterising),
// image = dec_v(z) in [0,1] units, q_n = dec_q(z) (normalised joints). With the precision fusion
// (Architecture::fusion, architecture.hpp) z = w mu_q + (1 - w) mu_v per latent value instead, w from the
// two encoders' log-variances, and the joint encoder is told each sample's joint noise std.
//
// Loss over a batch of B samples (the paper's, plus an optional KL term):
//   image = mean_{b,p} ((1 + P_p) (dec_v(z_b)_p - I_bp))^2      P = sqrt(Sigma_v), the per-pixel std
//   joint = mean_{b,j} (dec_q(z_b)_j - q_n,bj)^2                in normalised joint units
//   kl    = mean_{b,k} -1/2 (1 + logvar - mu^2 - exp(logvar))   mu = mu_q + mu_v, logvar = logvar_v
//   total = image + joint + kl_weight * kl                       (kl_weight 0 = the paper's code)
// The paper writes the image term as MSE(x + P x, I + P I), which is the same thing.
//
// Joint-noise augmentation (LossSettings): the selected samples' encoder input is q_n + noise, the
// joint target stays q_n. Keyed by (seed, sample id) like the other draws.
//
// Modality dropout: with probability p a sample loses one modality (image or joints, equally likely):
// its encoder output is replaced by zero (and no noise/KL variance from a missing image; precision
// fusion: z is the other expert's mean), so either encoder alone learns to give a usable z. Every random draw is keyed by (seed, sample id), so the
// result does not depend on how a batch is split over threads.
//
// Fusion weight from the joints (precision fusion, LossSettings::fusion_weight_from_joints). Trained
// through the whole reconstruction, the fusion weight w is whatever mix decodes best overall, and the
// image term pulls it towards the visual mean even where the clean joints are the better estimate of
// the arm's state (mvae128p, README). With this setting only the joint term's gradient reaches w (that
// is, the two log-variances); the means still get the whole reconstruction's. w then minimises the
// joint error of the fused z, the state estimate the controller acts on.
#include <array>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "maif/nets/architecture.hpp"
#include "maif/nets/network.hpp"

namespace maif::nets {

template <class T>
struct Mvae {
  Architecture arch;
  Network<T> enc_v, enc_q, dec_v, dec_q;

  std::array<Network<T>*, 4> networks() { return {&enc_v, &enc_q, &dec_v, &dec_q}; }
  std::array<const Network<T>*, 4> networks() const { return {&enc_v, &enc_q, &dec_v, &dec_q}; }
};

// Gradients (or any per-parameter quantity) shaped like an Mvae's parameters, same network order.
template <class T>
using MvaeGradients = std::array<std::vector<LayerParameters<T>>, 4>;

template <class T>
Mvae<T> make_mvae(const Architecture& arch, std::uint64_t seed);  // He-initialised
template <class T>
MvaeGradients<T> zero_gradients(const Mvae<T>& m);
template <class T>
void add_gradients(MvaeGradients<T>& into, const MvaeGradients<T>& from);

struct LossSettings {
  double kl_weight = 0.0;         // 0 = the paper's code
  bool reparameterise = false;    // add exp(logvar/2) * eps to z (the paper's code does)
  double modality_dropout = 0.0;  // probability that a sample loses one modality
  // Joint-sensor noise augmentation: a share of the samples gets N(0, joint_input_noise_rad^2) added to
  // the joint encoder's input (never to the joint target), so that z from both modalities learns to lean
  // on the image where the joints disagree with it. joint_input_noise_scale converts rad to the
  // normalised joint units (1 / q_std per joint); the trainer fills it from the normalisation.
  double joint_input_noise_rad = 0.0;
  double joint_input_noise_fraction = 0.0;
  // If above joint_input_noise_rad, each noisy sample's std is drawn log-uniformly in
  // [joint_input_noise_rad, joint_input_noise_rad_max] (precision fusion tells the encoder which).
  double joint_input_noise_rad_max = 0.0;
  std::array<double, joint_count> joint_input_noise_scale{1, 1, 1, 1, 1, 1, 1};
  bool fusion_weight_from_joints = false;  // precision fusion: only the joint term trains w (above)
};

// One mini-batch (or a thread's share of it): columns are samples.
template <class T>
struct MvaeBatch {
  Matrix<T> image_input;   // normalised image (H*W x n)
  Matrix<T> image_target;  // [0,1] intensity (H*W x n)
  Matrix<T> joints;        // normalised joints (7 x n)
  std::vector<std::uint64_t> sample_ids;  // keys for noise and dropout draws
};

struct LossSums {  // sums over the samples of a batch share; divide by the counts for means
  double image = 0, joint = 0, kl = 0;
  std::size_t samples = 0;
  LossSums& operator+=(const LossSums& o) {
    image += o.image; joint += o.joint; kl += o.kl; samples += o.samples;
    return *this;
  }
};

struct LossMeans {
  double image = 0, joint = 0, kl = 0, total = 0;
};
LossMeans loss_means(const LossSums& sums, const Architecture& arch, double kl_weight);

// Loss of a batch share and, if grads is not null, adds d(total mean loss over a batch of
// `batch_size` samples)/d(parameters) into it. pixel_weight = (1 + P)^2 per pixel.
template <class T>
LossSums mvae_loss(const Mvae<T>& m, const Vector<T>& pixel_weight, const MvaeBatch<T>& batch,
                   const LossSettings& settings, std::uint64_t seed, std::size_t batch_size,
                   std::type_identity_t<MvaeGradients<T>>* grads);

// Deterministic z (no noise) from the chosen modalities. joint_noise_sd [rad]: what the joint sensors'
// noise std is, for the precision fusion's joint encoder (the sum fusion has no such input).
template <class T>
Matrix<T> encode(const Mvae<T>& m, const Matrix<T>* image_input, const Matrix<T>* joints, double joint_noise_sd = 0.0);


}  // namespace maif::nets
