#include "maif/nets/mvae.hpp"

#include <cmath>
#include <stdexcept>

#include "maif/nets/random.hpp"

namespace maif::nets {
namespace {

constexpr std::uint64_t dropout_stream = 0xd509, noise_stream = 0x7015e, joint_noise_stream = 0x101e7;

enum class Kept { both, image_only, joints_only };

Kept draw_dropout(std::uint64_t seed, std::uint64_t id, double p) {
  if (p <= 0) return Kept::both;
  Rng rng(mix_key(seed, dropout_stream, id));
  if (rng.uniform() >= p) return Kept::both;
  return rng.uniform() < 0.5 ? Kept::image_only : Kept::joints_only;
}

}  // namespace

template <class T>
Mvae<T> make_mvae(const Architecture& arch, std::uint64_t seed) {
  if (!architecture_is_consistent(arch))
    throw std::invalid_argument("make_mvae: architecture '" + std::string(arch.name) + "' is inconsistent");
  Mvae<T> m{arch, make_zero_network<T>(arch.visual_encoder), make_zero_network<T>(arch.proprio_encoder),
            make_zero_network<T>(arch.visual_decoder), make_zero_network<T>(arch.proprio_decoder)};
  auto nets = m.networks();
  for (std::size_t i = 0; i < nets.size(); ++i) {
    initialise(*nets[i], mix_key(seed, 0x1417, i));
    // Each network's last layer starts 10x smaller than He: outputs (z, image, joints) start near
    // zero instead of O(10), so the first Adam steps do not push the hidden ReLUs into dead zones.
    for (std::size_t l = nets[i]->layers.size(); l-- > 0;)
      if (nets[i]->layers[l].weight.size()) {
        nets[i]->layers[l].weight *= T(0.1);
        break;
      }
  }
  return m;
}

template <class T>
MvaeGradients<T> zero_gradients(const Mvae<T>& m) {
  return {zero_gradients(m.enc_v), zero_gradients(m.enc_q), zero_gradients(m.dec_v), zero_gradients(m.dec_q)};
}

template <class T>
void add_gradients(MvaeGradients<T>& into, const MvaeGradients<T>& from) {
  for (std::size_t n = 0; n < 4; ++n)
    for (std::size_t l = 0; l < into[n].size(); ++l) {
      into[n][l].weight += from[n][l].weight;
      into[n][l].bias += from[n][l].bias;
    }
}

LossMeans loss_means(const LossSums& s, const Architecture& arch, double kl_weight) {
  LossMeans m;
  if (s.samples == 0) return m;
  const double n = static_cast<double>(s.samples);
  m.image = s.image / (n * static_cast<double>(arch.image_size()));
  m.joint = s.joint / (n * joint_count);
  m.kl = s.kl / (n * static_cast<double>(arch.latent_size()));
  m.total = m.image + m.joint + kl_weight * m.kl;
  return m;
}

namespace {

// The proprioceptive encoder's input: the normalised joints, and for precision fusion one more row
// holding each sample's sensor noise std [rad] (what the caller says its sensors have).
template <class T>
const Matrix<T>& proprio_input(const Architecture& arch, const Matrix<T>& joints, const std::vector<double>& noise_sd,
                               Matrix<T>& storage) {
  if (!arch.precision_fused()) return joints;
  storage.resize(joints.rows() + 1, joints.cols());
  storage.topRows(joints.rows()) = joints;
  for (Eigen::Index j = 0; j < joints.cols(); ++j) storage(joints.rows(), j) = static_cast<T>(noise_sd[static_cast<std::size_t>(j)]);
  return storage;
}

// Precision fusion of one latent value: z = w mu_q + (1 - w) mu_v, w = 1 / (1 + exp(lq - lv)), and the
// fused log-variance -log(exp(-lq) + exp(-lv)), written so that neither overflows.
template <class T>
struct Fused {
  T w, mu, logvar;
};
template <class T>
Fused<T> fuse(T mu_q, T lq, T mu_v, T lv) {
  using std::exp;
  using std::abs;
  using std::log1p;
  const T d = lq - lv;
  const T w = d > T(0) ? exp(-d) / (T(1) + exp(-d)) : T(1) / (T(1) + exp(d));
  return {w, w * mu_q + (T(1) - w) * mu_v, (lq < lv ? lq : lv) - log1p(exp(-abs(d)))};
}

// The joint expert's log-variance (architecture.hpp) for latent value k of sample j, from the joint
// encoder's output eq and the sample's sensor noise std sd: logvar_q itself (precision);
// log(exp(own) + sd^2 exp(logscale_q)) with own = logvar_q (precision_noise, blocks [mu; logvar;
// logscale]) or the floor (precision_sensor, blocks [mu; logscale]). share = d result / d own
// (1 - share = d result / d logscale_q).
template <class T>
struct JointLogvar {
  T logvar, share;
};
template <class T>
JointLogvar<T> joint_logvar(Fusion fusion, const Matrix<T>& eq, Eigen::Index L, Eigen::Index k, Eigen::Index j,
                            double sd) {
  using std::exp;
  using std::log1p;
  const bool sensor = fusion == Fusion::precision_sensor;
  const T own = sensor ? T(sensor_fusion_logvar_floor) : eq(L + k, j);
  if (fusion == Fusion::precision || sd == 0) return {own, T(1)};
  const T noise = eq((sensor ? L : 2 * L) + k, j) + T(2 * std::log(sd));  // log of the noise's share
  const T hi = own > noise ? own : noise, lo = own > noise ? noise : own;
  const T logvar = hi + log1p(exp(lo - hi));
  return {logvar, exp(own - logvar)};
}

}  // namespace

template <class T>
Matrix<T> encode(const Mvae<T>& m, const Matrix<T>* image_input, const Matrix<T>* joints, double joint_noise_sd) {
  const Eigen::Index L = static_cast<Eigen::Index>(m.arch.latent_size());
  if (!image_input && !joints) throw std::invalid_argument("encode: needs at least one modality");
  if (!(joint_noise_sd >= 0) || !std::isfinite(joint_noise_sd))
    throw std::invalid_argument("encode: the joint noise std must be a finite value >= 0");
  NetworkTape<T> tape_q, tape_v;
  if (joints) {
    Matrix<T> storage;
    const std::vector<double> sd(static_cast<std::size_t>(joints->cols()), joint_noise_sd);
    forward(m.enc_q, proprio_input(m.arch, *joints, sd, storage), tape_q);
  }
  if (image_input) forward(m.enc_v, *image_input, tape_v);
  if (!image_input) return tape_q.output().topRows(L);
  if (!joints) return tape_v.output().topRows(L);
  const Matrix<T>& eq = tape_q.output();
  const Matrix<T>& ev = tape_v.output();
  if (m.arch.fusion == Fusion::sum) return eq.topRows(L) + ev.topRows(L);
  Matrix<T> z(L, eq.cols());
  for (Eigen::Index j = 0; j < z.cols(); ++j)
    for (Eigen::Index k = 0; k < L; ++k) {
      const T lq = joint_logvar(m.arch.fusion, eq, L, k, j, joint_noise_sd).logvar;
      z(k, j) = fuse(eq(k, j), lq, ev(k, j), ev(L + k, j)).mu;
    }
  return z;
}

template <class T>
LossSums mvae_loss(const Mvae<T>& m, const Vector<T>& pixel_weight, const MvaeBatch<T>& b,
                   const LossSettings& s, std::uint64_t seed, std::size_t batch_size,
                   std::type_identity_t<MvaeGradients<T>>* grads) {
  using std::exp;
  const Eigen::Index n = b.joints.cols();
  const Eigen::Index L = static_cast<Eigen::Index>(m.arch.latent_size());
  const Eigen::Index P = static_cast<Eigen::Index>(m.arch.image_size());
  if (b.image_input.cols() != n || b.image_target.cols() != n || static_cast<Eigen::Index>(b.sample_ids.size()) != n ||
      b.image_input.rows() != P || b.image_target.rows() != P || b.joints.rows() != joint_count ||
      pixel_weight.size() != P)
    throw std::invalid_argument("mvae_loss: batch shapes do not match the architecture");

  struct Workspace {  // per thread, reused across calls (no allocation once the sizes settle)
    NetworkTape<T> tv, tq, tdv, tdq;
    Matrix<T> image_error, d_image, dz_v, noisy_joints, proprio_input, weight_q, lq_used, lq_share;
    std::vector<double> noise_sd;
  };
  thread_local Workspace ws;
  NetworkTape<T>&tv = ws.tv, &tq = ws.tq, &tdv = ws.tdv, &tdq = ws.tdq;
  forward(m.enc_v, b.image_input, tv);
  const Matrix<T>* joint_input = &b.joints;
  std::vector<double>& noise_sd = ws.noise_sd;
  noise_sd.assign(static_cast<std::size_t>(n), 0.0);
  if (s.joint_input_noise_rad > 0 && s.joint_input_noise_fraction > 0) {
    ws.noisy_joints = b.joints;
    const bool drawn_sd = s.joint_input_noise_rad_max > s.joint_input_noise_rad;
    for (Eigen::Index j = 0; j < n; ++j) {
      Rng rng(mix_key(seed, joint_noise_stream, b.sample_ids[static_cast<std::size_t>(j)]));
      if (rng.uniform() >= s.joint_input_noise_fraction) continue;
      double sd = s.joint_input_noise_rad;
      if (drawn_sd) sd *= std::pow(s.joint_input_noise_rad_max / s.joint_input_noise_rad, rng.uniform());
      noise_sd[static_cast<std::size_t>(j)] = sd;
      for (Eigen::Index k = 0; k < joint_count; ++k)
        ws.noisy_joints(k, j) += static_cast<T>(rng.normal() * sd * s.joint_input_noise_scale[static_cast<std::size_t>(k)]);
    }
    joint_input = &ws.noisy_joints;
  }
  forward(m.enc_q, proprio_input(m.arch, *joint_input, noise_sd, ws.proprio_input), tq);
  const Matrix<T>& ev = tv.output();  // [mu_v; logvar_v]
  // mu_q (sum fusion), [mu_q; logvar_q] (precision), [mu_q; logvar_q; logscale_q] (precision_noise),
  // [mu_q; logscale_q] (precision_sensor)
  const Matrix<T>& eq = tq.output();
  const bool precision = m.arch.precision_fused();
  const bool noise_aware = m.arch.fusion == Fusion::precision_noise;
  Matrix<T>& weight_q = ws.weight_q;  // precision fusion: each fused value's weight w on mu_q
  weight_q.resize(L, n);
  // The joint expert's log-variance per value, and its derivative's share on logvar_q.
  Matrix<T>& lq_used = ws.lq_used;
  Matrix<T>& lq_share = ws.lq_share;
  if (precision) {
    lq_used.resize(L, n);
    lq_share.resize(L, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index k = 0; k < L; ++k) {
        const JointLogvar<T> jl = joint_logvar(m.arch.fusion, eq, L, k, j, noise_sd[static_cast<std::size_t>(j)]);
        lq_used(k, j) = jl.logvar;
        lq_share(k, j) = jl.share;
      }
  }

  Matrix<T> z(L, n), mu(L, n), logvar(L, n), eps = Matrix<T>::Zero(L, n);
  std::vector<Kept> kept(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    const std::uint64_t id = b.sample_ids[static_cast<std::size_t>(j)];
    kept[j] = draw_dropout(seed, id, s.modality_dropout);
    const bool use_v = kept[j] != Kept::joints_only, use_q = kept[j] != Kept::image_only;
    if (!precision) {
      mu.col(j) = (use_q ? Vector<T>(eq.col(j)) : Vector<T>::Zero(L)) + (use_v ? Vector<T>(ev.col(j).head(L)) : Vector<T>::Zero(L));
      logvar.col(j) = use_v ? Vector<T>(ev.col(j).tail(L)) : Vector<T>::Zero(L);
    } else if (use_q && use_v) {
      for (Eigen::Index k = 0; k < L; ++k) {
        const Fused<T> f = fuse(eq(k, j), lq_used(k, j), ev(k, j), ev(L + k, j));
        weight_q(k, j) = f.w;
        mu(k, j) = f.mu;
        logvar(k, j) = f.logvar;
      }
    } else {  // one expert alone: its own mean and log-variance
      weight_q.col(j).setConstant(use_q ? T(1) : T(0));
      mu.col(j) = use_q ? Vector<T>(eq.col(j).head(L)) : Vector<T>(ev.col(j).head(L));
      logvar.col(j) = use_q ? Vector<T>(lq_used.col(j)) : Vector<T>(ev.col(j).tail(L));
    }
    z.col(j) = mu.col(j);
    if (s.reparameterise && (use_v || precision)) {
      Rng rng(mix_key(seed, noise_stream, id));
      for (Eigen::Index k = 0; k < L; ++k) {
        eps(k, j) = static_cast<T>(rng.normal());
        z(k, j) += exp(logvar(k, j) / T(2)) * eps(k, j);
      }
    }
  }
  forward(m.dec_v, z, tdv);
  forward(m.dec_q, z, tdq);

  Matrix<T>& image_error = ws.image_error;
  image_error = tdv.output() - b.image_target;
  const Matrix<T> joint_error = tdq.output() - b.joints;
  LossSums sums;
  sums.samples = static_cast<std::size_t>(n);
  sums.image = static_cast<double>((image_error.array().square().colwise() * pixel_weight.array()).sum());
  sums.joint = static_cast<double>(joint_error.squaredNorm());
  const Matrix<T> kl_terms = (T(-0.5) * (T(1) + logvar.array() - mu.array().square() - logvar.array().exp())).matrix();
  sums.kl = static_cast<double>(kl_terms.sum());
  if (!grads) return sums;

  const T B = static_cast<T>(batch_size);
  const T image_scale = T(2) / (B * static_cast<T>(P)), joint_scale = T(2) / (B * T(joint_count));
  const T kl_scale = static_cast<T>(s.kl_weight) / (B * static_cast<T>(L));
  Matrix<T>& d_image = ws.d_image;
  d_image = (image_error.array().colwise() * pixel_weight.array()).matrix() * image_scale;
  const Matrix<T> d_joint = joint_error * joint_scale;
  Matrix<T>& dz_v = ws.dz_v;
  Matrix<T> dz_q;
  backward(m.dec_v, tdv, d_image, &(*grads)[2], &dz_v);
  backward(m.dec_q, tdq, d_joint, &(*grads)[3], &dz_q);
  const Matrix<T> dz = dz_v + dz_q;
  // d kl / d mu = mu, d kl / d logvar = (exp(logvar) - 1) / 2; z = mu + exp(logvar/2) eps.
  const Matrix<T> d_mu = dz + kl_scale * mu;
  // What the fusion weight learns from (mvae.hpp): the whole reconstruction, or the joint term alone.
  const bool w_from_joints = precision && s.fusion_weight_from_joints;
  const Matrix<T> d_mu_for_weight = w_from_joints ? Matrix<T>(dz_q + kl_scale * mu) : Matrix<T>();
  Matrix<T> d_logvar = kl_scale * (T(0.5) * (logvar.array().exp() - T(1))).matrix();
  if (s.reparameterise)
    d_logvar.array() += dz.array() * eps.array() * (logvar.array() / T(2)).exp() / T(2);
  Matrix<T> d_ev(2 * L, n), d_eq(eq.rows(), n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const bool use_v = kept[j] != Kept::joints_only, use_q = kept[j] != Kept::image_only;
    if (!precision) {
      d_ev.col(j).head(L) = use_v ? Vector<T>(d_mu.col(j)) : Vector<T>::Zero(L);
      d_ev.col(j).tail(L) = use_v ? Vector<T>(d_logvar.col(j)) : Vector<T>::Zero(L);
      d_eq.col(j) = use_q ? Vector<T>(d_mu.col(j)) : Vector<T>::Zero(L);
      continue;
    }
    // mu = w mu_q + (1 - w) mu_v, logvar = -log(exp(-lq) + exp(-lv)), w = sigmoid(lv - lq):
    // d mu / d lq = -(mu_q - mu_v) w (1 - w) = -d mu / d lv, d logvar / d lq = w, d logvar / d lv = 1 - w
    // (one expert alone: w = 1 or 0, and the same formulas give its own mean and log-variance).
    for (Eigen::Index k = 0; k < L; ++k) {
      const T w = weight_q(k, j), dm = d_mu(k, j), dl = d_logvar(k, j);
      const T dm_w = w_from_joints ? d_mu_for_weight(k, j) : dm;
      const T d_lq_from_mu = use_q && use_v ? -(eq(k, j) - ev(k, j)) * w * (T(1) - w) * dm_w : T(0);
      const T d_lq = d_lq_from_mu + w * dl;  // d / d (the joint expert's log-variance)
      d_eq(k, j) = w * dm;
      if (m.arch.fusion == Fusion::precision_sensor) {
        d_eq(L + k, j) = (T(1) - lq_share(k, j)) * d_lq;  // the second block is logscale_q
      } else {
        d_eq(L + k, j) = lq_share(k, j) * d_lq;
        if (noise_aware) d_eq(2 * L + k, j) = (T(1) - lq_share(k, j)) * d_lq;
      }
      d_ev(k, j) = (T(1) - w) * dm;
      d_ev(L + k, j) = -d_lq_from_mu + (T(1) - w) * dl;
    }
  }
  backward(m.enc_v, tv, d_ev, &(*grads)[0], static_cast<Matrix<T>*>(nullptr));
  backward(m.enc_q, tq, d_eq, &(*grads)[1], static_cast<Matrix<T>*>(nullptr));
  return sums;
}

#define MAIF_NETS_INSTANTIATE(T)                                                                     \
  template Mvae<T> make_mvae<T>(const Architecture&, std::uint64_t);                                 \
  template MvaeGradients<T> zero_gradients<T>(const Mvae<T>&);                                       \
  template void add_gradients<T>(MvaeGradients<T>&, const MvaeGradients<T>&);                        \
  template Matrix<T> encode<T>(const Mvae<T>&, const Matrix<T>*, const Matrix<T>*, double);          \
  template LossSums mvae_loss<T>(const Mvae<T>&, const Vector<T>&, const MvaeBatch<T>&, const LossSettings&, \
                                 std::uint64_t, std::size_t, MvaeGradients<T>*);
MAIF_NETS_INSTANTIATE(float)
MAIF_NETS_INSTANTIATE(double)
#undef MAIF_NETS_INSTANTIATE

}  // namespace maif::nets
