// The MVAE loss: its gradient w.r.t. every network's parameters (through fusion, reparameterisation,
// KL and modality dropout) equals central finite differences in double; the loss is the paper's.
#include <doctest/doctest.h>

#include <cmath>

#include "maif/nets/adam.hpp"
#include "maif/nets/mvae.hpp"
#include "maif/nets/normalisation.hpp"
#include "maif/nets/toy_arm.hpp"
#include "maif/nets/trainer.hpp"
#include "central_difference.hpp"
#include "tiny_architecture.hpp"

using namespace maif::nets;
using maif::test::central_difference;

namespace {

MvaeBatch<double> toy_batch(std::size_t n, Normalisation& norm) {
  const Dataset d = make_toy_arm_dataset(n, 32, 32, 5);
  std::vector<std::size_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = i;
  norm = compute_normalisation(d, idx);
  const MvaeBatch<float> b = make_batch(d, norm, idx.data(), n);
  return {b.image_input.cast<double>(), b.image_target.cast<double>(), b.joints.cast<double>(), b.sample_ids};
}

Vector<double> weights_of(const Normalisation& n) {
  Vector<double> w(static_cast<Eigen::Index>(n.sigma_v.size()));
  for (Eigen::Index p = 0; p < w.size(); ++p) w[p] = std::pow(1 + std::sqrt(double(n.sigma_v[static_cast<std::size_t>(p)])), 2);
  return w;
}

}  // namespace

TEST_CASE("MVAE loss gradient equals finite differences for all four networks, sum and the precision fusions") {
 for (const Architecture& arch : {test::tiny_architecture(), test::tiny_precision_architecture(),
                                  test::tiny_precision_noise_architecture(), test::tiny_precision_sensor_architecture()}) {
  CAPTURE(arch.name);
  Mvae<double> m = make_mvae<double>(arch, 3);
  for (auto* net : m.networks())
    for (auto& l : net->layers)
      if (l.bias.size()) l.bias.setConstant(0.01);
  if (arch.precision_fused())  // log-variances apart, so that the fusion weights are not all 1/2
    m.enc_q.layers.back().bias.segment(16, 16).setConstant(-0.7);
  Normalisation norm;
  const MvaeBatch<double> batch = toy_batch(6, norm);
  const Vector<double> w = weights_of(norm);
  LossSettings noisy{0.3, true, 0.5};  // with drawn joint noise stds (the precision encoder is told them)
  noisy.joint_input_noise_rad = 0.02;
  noisy.joint_input_noise_rad_max = 0.5;
  noisy.joint_input_noise_fraction = 0.7;
  for (const LossSettings& s : {LossSettings{0.0, false, 0.0}, LossSettings{0.3, true, 0.5}, noisy}) {
    CAPTURE(s.kl_weight);
    CAPTURE(s.joint_input_noise_rad_max);
    const std::size_t B = 6;
    auto total = [&] { return loss_means(mvae_loss(m, w, batch, s, 11, B, nullptr), arch, s.kl_weight).total; };
    MvaeGradients<double> g = zero_gradients(m);
    mvae_loss(m, w, batch, s, 11, B, &g);
    auto nets = m.networks();
    for (std::size_t n = 0; n < 4; ++n) {
      CAPTURE(n);
      for (std::size_t l = 0; l < nets[n]->layers.size(); ++l) {
        auto& p = nets[n]->layers[l];
        if (!p.weight.size()) continue;
        // A spread of entries per tensor (all of them would be slow).
        for (Eigen::Index k = 0; k < p.weight.size(); k += std::max<Eigen::Index>(1, p.weight.size() / 7)) {
          const double fd = central_difference(p.weight.data()[k], total), an = g[n][l].weight.data()[k];
          CHECK(std::abs(fd - an) <= 1e-6 * (1e-3 + std::abs(fd)) + 1e-9);
        }
        const double fd = central_difference(p.bias.data()[0], total);
        CHECK(std::abs(fd - g[n][l].bias[0]) <= 1e-6 * (1e-3 + std::abs(g[n][l].bias[0])) + 1e-9);
      }
    }
  }
 }
}

TEST_CASE("fusion weight from the joints: log-variance rows get the joint term's derivative only") {
  // With the setting, the image term's gradient does not reach the fusion weight w (mvae.hpp). A bias
  // of an encoder's last layer moves one output only: a log-variance row moves w alone, so its
  // gradient must be exactly the joint term's derivative; a mean row leaves w as it is, so its gradient
  // is the whole loss's, as are the decoders'.
  const Architecture arch = test::tiny_precision_architecture();
  Mvae<double> m = make_mvae<double>(arch, 5);
  for (auto* net : m.networks())
    for (auto& l : net->layers)
      if (l.bias.size()) l.bias.setConstant(0.01);
  m.enc_q.layers.back().bias.tail(16).setConstant(-0.7);
  Normalisation norm;
  const MvaeBatch<double> batch = toy_batch(6, norm);
  const Vector<double> w = weights_of(norm);
  LossSettings s{0.0, false, 0.5};
  s.joint_input_noise_rad = 0.02;
  s.joint_input_noise_rad_max = 0.5;
  s.joint_input_noise_fraction = 0.7;
  s.fusion_weight_from_joints = true;
  const std::size_t B = 6;
  MvaeGradients<double> g = zero_gradients(m);
  mvae_loss(m, w, batch, s, 11, B, &g);
  const auto derivative = [&](double& v, auto part) {
    return central_difference(v, [&] { return part(loss_means(mvae_loss(m, w, batch, s, 11, B, nullptr), arch, 0.0)); });
  };
  const auto joints = [](const LossMeans& l) { return l.joint; };
  const auto total = [](const LossMeans& l) { return l.total; };
  for (std::size_t net : {0u, 1u}) {  // enc_v, enc_q
    CAPTURE(net);
    auto& last = m.networks()[net]->layers.back();
    const auto& grad = g[net].back().bias;
    for (Eigen::Index r = 0; r < last.bias.size(); ++r) {
      CAPTURE(r);
      const bool logvar_row = r >= 16;
      const double fd = logvar_row ? derivative(last.bias[r], joints) : derivative(last.bias[r], total);
      CHECK(std::abs(fd - grad[r]) <= 1e-6 * (1e-3 + std::abs(fd)) + 1e-9);
      if (logvar_row) {  // and the image term would have given another value
        const double whole = derivative(last.bias[r], total);
        CHECK(std::abs(whole - fd) > 1e-6 * std::abs(fd));
      }
    }
  }
  for (std::size_t net : {2u, 3u}) {
    auto& first = m.networks()[net]->layers.front();
    for (Eigen::Index r = 0; r < first.bias.size(); r += 5) {
      const double fd = derivative(first.bias[r], total);
      CHECK(std::abs(fd - g[net].front().bias[r]) <= 1e-6 * (1e-3 + std::abs(fd)) + 1e-9);
    }
  }
}

TEST_CASE("precision fusion: each modality alone gives its own mean; together the more precise one dominates") {
  const Architecture arch = test::tiny_precision_architecture();
  Mvae<double> m = make_mvae<double>(arch, 5);
  Normalisation norm;
  const MvaeBatch<double> batch = toy_batch(4, norm);
  const Matrix<double>* none = nullptr;
  const Matrix<double> z_q = encode(m, none, &batch.joints), z_v = encode(m, &batch.image_input, none);
  NetworkTape<double> tq, tv;
  Matrix<double> input(8, 4);
  input.topRows(7) = batch.joints;
  input.row(7).setConstant(0.0);
  forward(m.enc_q, input, tq);
  forward(m.enc_v, batch.image_input, tv);
  CHECK((z_q - tq.output().topRows(16)).cwiseAbs().maxCoeff() == 0.0);
  CHECK((z_v - tv.output().topRows(16)).cwiseAbs().maxCoeff() == 0.0);
  // Joint log-variance far below the image's: z is mu_q; far above: z is mu_v.
  for (const double logvar_q : {-30.0, 30.0}) {
    m.enc_q.layers.back().weight.rightCols(16).setZero();  // [in, out]: the log-variance outputs
    m.enc_q.layers.back().bias.tail(16).setConstant(logvar_q);
    m.enc_v.layers.back().weight.rightCols(16).setZero();
    m.enc_v.layers.back().bias.tail(16).setConstant(0.0);
    const Matrix<double> z = encode(m, &batch.image_input, &batch.joints);
    CHECK((z - (logvar_q < 0 ? z_q : z_v)).cwiseAbs().maxCoeff() < 1e-9);
  }
  // Equal log-variances: the mean of the two.
  m.enc_q.layers.back().bias.tail(16).setConstant(0.0);
  const Matrix<double> z = encode(m, &batch.image_input, &batch.joints);
  CHECK((z - 0.5 * (z_q + z_v)).cwiseAbs().maxCoeff() < 1e-12);
  // The noise std is an input of the joint encoder: a different std, a different z.
  CHECK((encode(m, none, &batch.joints, 0.3) - z_q).cwiseAbs().maxCoeff() > 0.0);
  CHECK_THROWS_AS(encode(m, none, &batch.joints, -1.0), std::invalid_argument);
}

TEST_CASE("noise-aware precision fusion: the joint variance is the network's plus sd^2 exp(logscale)") {
  const Architecture arch = test::tiny_precision_noise_architecture();
  Mvae<double> m = make_mvae<double>(arch, 5);
  Normalisation norm;
  const MvaeBatch<double> batch = toy_batch(4, norm);
  const Matrix<double>* none = nullptr;
  auto& q_last = m.enc_q.layers.back();  // weight [in, out]: outputs mu_q, logvar_q, logscale_q
  q_last.weight.middleCols(16, 32).setZero();
  q_last.bias.segment(16, 16).setConstant(-30.0);  // the network's own variance: e^-30
  q_last.bias.segment(32, 16).setConstant(0.0);    // the noise's: sd^2
  m.enc_v.layers.back().weight.rightCols(16).setZero();
  m.enc_v.layers.back().bias.tail(16).setConstant(0.0);  // the image's: 1
  const Matrix<double> z_v = encode(m, &batch.image_input, none);
  for (const double sd : {0.0, 1.0, 1e6}) {
    CAPTURE(sd);
    const Matrix<double> z_q = encode(m, none, &batch.joints, sd);
    const Matrix<double> z = encode(m, &batch.image_input, &batch.joints, sd);
    // sd 0: var_q = e^-30, z = mu_q; sd 1: var_q = 1 + e^-30 = var_v, the mean; sd 1e6: z = mu_v
    // (w = 1e-12 times a mu_q that grows with its input sd).
    const Matrix<double> expected = sd == 0 ? z_q : sd == 1 ? Matrix<double>(0.5 * (z_q + z_v)) : z_v;
    CHECK((z - expected).cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("sensor-only precision fusion: a clean reading takes all the weight, a noisy one shares it") {
  const Architecture arch = test::tiny_precision_sensor_architecture();
  Mvae<double> m = make_mvae<double>(arch, 5);
  Normalisation norm;
  const MvaeBatch<double> batch = toy_batch(4, norm);
  const Matrix<double>* none = nullptr;
  const Matrix<double> z_v = encode(m, &batch.image_input, none);
  // sd 0: z from both is z from the joints (the image's weight is 1 / (1 + exp(lv + 30)) ~ 1e-13).
  CHECK((encode(m, &batch.image_input, &batch.joints, 0.0) - encode(m, none, &batch.joints, 0.0)).cwiseAbs().maxCoeff() < 1e-9);
  auto& q_last = m.enc_q.layers.back();  // weight [in, out]: mu_q, logscale_q
  q_last.weight.rightCols(16).setZero();
  q_last.bias.tail(16).setConstant(0.0);  // the noise's variance: sd^2
  m.enc_v.layers.back().weight.rightCols(16).setZero();
  m.enc_v.layers.back().bias.tail(16).setConstant(0.0);  // the image's: 1
  const Matrix<double> z_q1 = encode(m, none, &batch.joints, 1.0);
  CHECK((encode(m, &batch.image_input, &batch.joints, 1.0) - 0.5 * (z_q1 + z_v)).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("image loss is the paper's MSE(x + P x, I + P I)") {
  const Architecture arch = test::tiny_architecture();
  const Mvae<double> m = make_mvae<double>(arch, 4);
  Normalisation norm;
  const MvaeBatch<double> batch = toy_batch(3, norm);
  const Vector<double> w = weights_of(norm);
  const LossMeans got = loss_means(mvae_loss(m, w, batch, LossSettings{}, 0, 3, nullptr), arch, 0.0);
  // Recompute by the paper's formula.
  const Matrix<double> z = encode(m, &batch.image_input, &batch.joints);
  NetworkTape<double> t;
  forward(m.dec_v, z, t);
  double sum = 0;
  for (Eigen::Index j = 0; j < 3; ++j)
    for (Eigen::Index p = 0; p < t.output().rows(); ++p) {
      const double P = std::sqrt(double(norm.sigma_v[static_cast<std::size_t>(p)]));
      const double x = t.output()(p, j), I = batch.image_target(p, j);
      sum += std::pow((x + P * x) - (I + P * I), 2);
    }
  CHECK(got.image == doctest::Approx(sum / (3.0 * 32 * 32)).epsilon(1e-12));
  CHECK(got.kl > 0.0);  // computed (untrained encoders give mu != 0) but weighted 0 in the total
  CHECK(got.total == doctest::Approx(got.image + got.joint).epsilon(1e-12));
}

TEST_CASE("normalisation: a joint that never moves keeps std 1, others get their std") {
  const Dataset d = make_toy_arm_dataset(200, 16, 16, 9);
  std::vector<std::size_t> idx(200);
  for (std::size_t i = 0; i < 200; ++i) idx[i] = i;
  const Normalisation n = compute_normalisation(d, idx);
  CHECK(n.q_mean[6] == doctest::Approx(1.0));
  CHECK(n.q_std[6] == 1.0f);
  CHECK(n.sigma_q[6] == doctest::Approx(0.0).epsilon(1e-9));
  // q1 uniform on [-1.2, 1.2]: std = 2.4 / sqrt(12) ~ 0.69
  CHECK(n.q_std[0] == doctest::Approx(2.4 / std::sqrt(12.0)).epsilon(0.1));
  CHECK(n.image_std > 0.01f);
  CHECK(n.sigma_v.size() == 256);
}

TEST_CASE("Adam follows PyTorch's update with L2 weight decay, and StepLR steps the rate") {
  const Architecture arch = test::tiny_architecture();
  Mvae<double> m = make_mvae<double>(arch, 1);
  MvaeGradients<double> g = zero_gradients(m);
  AdamState<double> st = make_adam_state(m);
  const AdamSettings s{1e-2, 0.9, 0.999, 1e-8, 0.1, 20, 0.5};
  double w = m.dec_q.layers[1].weight(3, 2);
  double mm = 0, vv = 0;
  for (int step = 1; step <= 3; ++step) {
    const double grad = 0.5 * step - 1.0;  // changes sign
    g[3][1].weight(3, 2) = grad;
    adam_step(m, g, st, s, s.learning_rate);
    // torch.optim.Adam: g += wd * w; m, v moments; w -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
    const double gt = grad + s.weight_decay * w;
    mm = 0.9 * mm + 0.1 * gt;
    vv = 0.999 * vv + 0.001 * gt * gt;
    w -= s.learning_rate / (1 - std::pow(0.9, step)) * mm / (std::sqrt(vv) / std::sqrt(1 - std::pow(0.999, step)) + 1e-8);
    CHECK(m.dec_q.layers[1].weight(3, 2) == doctest::Approx(w).epsilon(1e-14));
  }
  CHECK(st.steps == 3);
  CHECK(scheduled_learning_rate(s, 19) == doctest::Approx(1e-2));
  CHECK(scheduled_learning_rate(s, 20) == doctest::Approx(5e-3));
  CHECK(scheduled_learning_rate(s, 45) == doctest::Approx(2.5e-3));
}
