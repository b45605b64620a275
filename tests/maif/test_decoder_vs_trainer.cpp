// The kernel's decoders with the generated (baked-in) weights against the nets trainer's own layers
// on the same model file: the emitted floats are the file's bit for bit, the forward passes and the
// input-VJPs agree in float to 1e-5 relative (both paths), and the whole decoders' VJP matches central
// finite differences in double along random directions (the adjoint test <J v, w> = <v, J^T w> with
// J v by finite differences), for both architectures compiled side by side.
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "maif/kernel/decoder.hpp"
#include "maif/kernel/encoder.hpp"
#include "maif/kernel/model.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/nets/network.hpp"
#include "maif/model/fixture32p_random.hpp"
#include "maif/model/fixture32pn_random.hpp"
#include "maif/model/fixture32ps_random.hpp"
#include "model_fixtures.hpp"

namespace {

using maif::kernel::DecoderPath;
using maif::kernel::DecoderShape;
using maif::kernel::DecoderWorkspace;
using maif::nets::Matrix;

// The emitted layers are the file's: the same description as nets/architecture.hpp's (so weights and
// architecture cannot drift apart), the weights bit for bit, and a transposed convolution's packed
// copy exactly the PyTorch-layout weights repacked (maif/kernel/layer_desc.hpp).
template <class L>
void check_parameters_bit_exact(const maif::nets::LayerParameters<float>& p) {
  REQUIRE(static_cast<std::size_t>(p.weight.size()) == std::size(L::weight));
  REQUIRE(static_cast<std::size_t>(p.bias.size()) == std::size(L::bias));
  std::size_t mismatches = 0;
  for (std::size_t k = 0; k < std::size(L::weight); ++k)
    mismatches += std::bit_cast<std::uint32_t>(L::weight[k]) != std::bit_cast<std::uint32_t>(p.weight.data()[k]);
  for (std::size_t k = 0; k < std::size(L::bias); ++k)
    mismatches += std::bit_cast<std::uint32_t>(L::bias[k]) != std::bit_cast<std::uint32_t>(p.bias.data()[k]);
  CHECK(mismatches == 0);
  if constexpr (requires { L::forward_weights[0]; }) {
    std::vector<float> forward(maif::kernel::conv_t_packed_size(L::desc));
    maif::kernel::pack_conv_t_weights(L::desc, L::weight, forward);
    REQUIRE(std::size(L::forward_weights) == forward.size());
    std::size_t packed_mismatches = 0;
    for (std::size_t k = 0; k < forward.size(); ++k)
      packed_mismatches += std::bit_cast<std::uint32_t>(L::forward_weights[k]) != std::bit_cast<std::uint32_t>(forward[k]);
    CHECK(packed_mismatches == 0);
  }
}

// The emitted layers are the file's: the same description as nets/architecture.hpp's (so weights and
// architecture cannot drift apart), the weights bit for bit, and a transposed convolution's packed
// copy exactly the PyTorch-layout weights repacked (maif/kernel/layer_desc.hpp).
template <class Layers>
void check_weights_bit_exact(const maif::nets::Network<float>& net) {
  REQUIRE(net.desc.count == std::tuple_size_v<Layers>);
  maif::test::for_each_layer<Layers>([&]<std::size_t I, class L>() {
    CHECK(L::desc == net.desc[I]);
    if constexpr (L::desc.has_parameters()) check_parameters_bit_exact<L>(net.layers[I]);
  });
}

Matrix<float> seeded_column(std::size_t n, double scale, double phase) {
  Matrix<float> m(static_cast<Eigen::Index>(n), 1);
  for (std::size_t i = 0; i < n; ++i) m(static_cast<Eigen::Index>(i), 0) = static_cast<float>(scale * std::sin(0.37 * i + phase));
  return m;
}

double max_abs(const float* v, std::size_t n) {
  double m = 0;
  for (std::size_t i = 0; i < n; ++i) m = std::fmax(m, std::fabs(static_cast<double>(v[i])));
  return m;
}

// The kernel's n values agree with the trainer's column within 1e-5 of the trainer's largest magnitude
// (which must not be zero: a zero reference would make the comparison vacuous).
void check_close_relative(const float* kernel, const Matrix<float>& trainer, std::size_t n) {
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i)
    worst = std::fmax(worst, std::fabs(static_cast<double>(kernel[i]) - trainer(static_cast<Eigen::Index>(i), 0)));
  const double scale = max_abs(trainer.data(), n);
  CHECK(scale > 0);
  CHECK(worst <= 1e-5 * scale);
}

template <DecoderPath P, class Layers>
void check_against_trainer(const maif::nets::Network<float>& net) {
  using Shape = DecoderShape<Layers>;
  auto ws = std::make_unique<DecoderWorkspace<float, Layers>>();
  const Matrix<float> z = seeded_column(Shape::input_size, 0.8, 0.3);
  const Matrix<float> w = seeded_column(Shape::output_size, 1.0, 1.1);
  maif::nets::NetworkTape<float> tape;
  maif::nets::forward(net, z, tape);
  Matrix<float> dz_trainer;
  maif::nets::backward(net, tape, w, nullptr, &dz_trainer);

  maif::kernel::decoder_forward<P>(z.data(), *ws);
  check_close_relative(ws->output(), tape.output(), Shape::output_size);

  for (std::size_t i = 0; i < Shape::output_size; ++i) ws->output_cotangent()[i] = w(static_cast<Eigen::Index>(i), 0);
  std::vector<float> dz(Shape::input_size);
  maif::kernel::decoder_vjp<P>(*ws, dz.data());
  check_close_relative(dz.data(), dz_trainer, Shape::input_size);
}

// <w, (g(z + h v) - g(z - h v)) / 2h> against <v, J^T w>, in double, three random directions.
template <DecoderPath P, class Layers>
void check_decoder_adjoint_by_finite_differences() {
  using Shape = DecoderShape<Layers>;
  auto ws = std::make_unique<DecoderWorkspace<double, Layers>>();
  std::vector<double> z(Shape::input_size), w(Shape::output_size), dz(Shape::input_size);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = 0.8 * std::sin(0.37 * i + 0.3);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = std::cos(0.11 * i + 0.5);
  maif::kernel::decoder_forward<P>(z.data(), *ws);
  for (std::size_t i = 0; i < w.size(); ++i) ws->output_cotangent()[i] = w[i];
  maif::kernel::decoder_vjp<P>(*ws, dz.data());
  auto f = [&](const std::vector<double>& at) {
    maif::kernel::decoder_forward<P>(at.data(), *ws);
    double s = 0;
    for (std::size_t i = 0; i < w.size(); ++i) s += w[i] * ws->output()[i];
    return s;
  };
  for (int d = 0; d < 3; ++d) {
    std::vector<double> v(z.size()), zp = z, zm = z;
    const double h = 1e-6;
    for (std::size_t i = 0; i < v.size(); ++i) {
      v[i] = std::sin(1.7 * i + d);
      zp[i] += h * v[i];
      zm[i] -= h * v[i];
    }
    const double jv_w = (f(zp) - f(zm)) / (2 * h);
    double v_jtw = 0;
    for (std::size_t i = 0; i < v.size(); ++i) v_jtw += v[i] * dz[i];
    CHECK(jv_w == doctest::Approx(v_jtw).epsilon(1e-6));
  }
}

// The model's own encoders (maif/kernel/encoder.hpp) give the trainer's z0 = enc_q(q_n) + mu_v(I_n) (or
// its precision fusion, told a joint noise std), with and without an image, to float rounding.
template <class Model>
void check_encoders_against_trainer(const maif::nets::TrainedModel& trained, float joint_noise_sd = 0.0f) {
  const maif::nets::Normalisation& s = trained.normalisation;
  const Matrix<float> q = seeded_column(Model::joint_count, 1.0, 0.2);
  const Matrix<float> image = seeded_column(Model::image_size, 0.4, 0.9).array() + 0.5f;
  Matrix<float> q_n(7, 1), image_n(static_cast<Eigen::Index>(Model::image_size), 1);
  for (Eigen::Index k = 0; k < 7; ++k) q_n(k, 0) = (q(k, 0) - s.q_mean[k]) / s.q_std[k];
  for (Eigen::Index p = 0; p < image_n.rows(); ++p) image_n(p, 0) = (image(p, 0) - s.image_mean) / s.image_std;
  auto ws = std::make_unique<maif::kernel::EncoderWorkspace<float, Model>>();
  std::vector<float> z0(Model::latent_size);
  maif::kernel::encode_latent<float, Model>(q.data(), image.data(), *ws, z0.data(), joint_noise_sd);
  check_close_relative(z0.data(), maif::nets::encode(trained.model, &image_n, &q_n, joint_noise_sd), Model::latent_size);
  maif::kernel::encode_latent<float, Model>(q.data(), nullptr, *ws, z0.data(), joint_noise_sd);
  check_close_relative(z0.data(), maif::nets::encode(trained.model, static_cast<const Matrix<float>*>(nullptr), &q_n, joint_noise_sd),
                       Model::latent_size);
}

template <class Model>
void check_model() {
  const maif::nets::TrainedModel trained = maif::nets::load_model(maif::test::weights_path<Model>());
  CHECK(trained.model.arch.name == Model::architecture);
  SUBCASE("the emitted weights are the file's, bit for bit") {
    check_weights_bit_exact<typename Model::visual_decoder>(trained.model.dec_v);
    check_weights_bit_exact<typename Model::proprio_decoder>(trained.model.dec_q);
    check_weights_bit_exact<typename Model::visual_encoder>(trained.model.enc_v);
    check_weights_bit_exact<typename Model::proprio_encoder>(trained.model.enc_q);
  }
  SUBCASE("the start-up encoding equals the trainer's (float, 1e-5 relative)") {
    check_encoders_against_trainer<Model>(trained);
  }
  SUBCASE("the emitted normalisation and variances are the file's, bit for bit") {
    const maif::nets::Normalisation& s = trained.normalisation;
    for (std::size_t j = 0; j < 7; ++j) {
      CHECK(std::bit_cast<std::uint32_t>(Model::q_mean[j]) == std::bit_cast<std::uint32_t>(s.q_mean[j]));
      CHECK(std::bit_cast<std::uint32_t>(Model::q_std[j]) == std::bit_cast<std::uint32_t>(s.q_std[j]));
      CHECK(std::bit_cast<std::uint32_t>(Model::sigma_q[j]) == std::bit_cast<std::uint32_t>(s.sigma_q[j]));
    }
    REQUIRE(s.sigma_v.size() == Model::image_size);
    std::size_t mismatches = 0;
    for (std::size_t p = 0; p < Model::image_size; ++p)
      mismatches += std::bit_cast<std::uint32_t>(Model::sigma_v[p]) != std::bit_cast<std::uint32_t>(s.sigma_v[p]);
    CHECK(mismatches == 0);
    CHECK(Model::image_mean == s.image_mean);
    CHECK(Model::image_std == s.image_std);
  }
  SUBCASE("forward and input-VJP equal the trainer's (float, 1e-5 relative), reference path") {
    check_against_trainer<DecoderPath::reference, typename Model::visual_decoder>(trained.model.dec_v);
    check_against_trainer<DecoderPath::reference, typename Model::proprio_decoder>(trained.model.dec_q);
  }
  SUBCASE("forward and input-VJP equal the trainer's (float, 1e-5 relative), fast path") {
    check_against_trainer<DecoderPath::fast, typename Model::visual_decoder>(trained.model.dec_v);
    check_against_trainer<DecoderPath::fast, typename Model::proprio_decoder>(trained.model.dec_q);
  }
  SUBCASE("whole decoders: <J v, w> = <v, J^T w> with J v by finite differences (double)") {
    check_decoder_adjoint_by_finite_differences<DecoderPath::fast, typename Model::visual_decoder>();
    check_decoder_adjoint_by_finite_differences<DecoderPath::fast, typename Model::proprio_decoder>();
    check_decoder_adjoint_by_finite_differences<DecoderPath::reference, typename Model::proprio_decoder>();
  }
}

// A precision-fusion model's start-up z equals the trainer's at three sensor noise stds, after its
// file is checked to have the expected fusion and its joint encoder's weights to be the file's.
template <class Model>
void check_precision_startup(maif::nets::Fusion fusion) {
  static_assert(maif::kernel::uses_precision_fusion<Model>);
  const maif::nets::TrainedModel trained = maif::nets::load_model(maif::test::weights_path<Model>());
  REQUIRE(trained.model.arch.fusion == fusion);
  check_weights_bit_exact<typename Model::proprio_encoder>(trained.model.enc_q);
  for (const float sd : {0.0f, 0.05f, 0.7f}) {
    CAPTURE(sd);
    check_encoders_against_trainer<Model>(trained, sd);
  }
}

}  // namespace

TEST_CASE("generated model mvae128_random: decoders equal the trainer's on the same file") {
  static_assert(maif::model::mvae128_random::architecture == "mvae128");
  check_model<maif::model::mvae128_random>();
}

TEST_CASE("generated model paper_random: decoders equal the trainer's on the same file") {
  static_assert(maif::model::paper_random::architecture == "paper");
  check_model<maif::model::paper_random>();
}

TEST_CASE("generated model fixture32p_random: the precision fusion's start-up z equals the trainer's") {
  using M = maif::model::fixture32p_random;
  static_assert(!maif::kernel::uses_precision_fusion<maif::model::mvae128_random>);
  check_precision_startup<M>(maif::nets::Fusion::precision);
  // The noise std reaches the joint encoder: another std, another z0.
  auto ws = std::make_unique<maif::kernel::EncoderWorkspace<float, M>>();
  std::vector<float> q(7, 0.3f), clean(M::latent_size), noisy(M::latent_size);
  maif::kernel::encode_latent<float, M>(q.data(), nullptr, *ws, clean.data(), 0.0f);
  maif::kernel::encode_latent<float, M>(q.data(), nullptr, *ws, noisy.data(), 0.7f);
  CHECK(clean != noisy);
}

TEST_CASE("generated model fixture32pn_random: the noise-aware fusion's start-up z equals the trainer's") {
  check_precision_startup<maif::model::fixture32pn_random>(maif::nets::Fusion::precision_noise);
}

TEST_CASE("generated model fixture32ps_random: the sensor-only fusion's start-up z equals the trainer's") {
  using M = maif::model::fixture32ps_random;
  static_assert(maif::kernel::uses_sensor_only_fusion<M>);
  static_assert(!maif::kernel::uses_sensor_only_fusion<maif::model::fixture32p_random>);
  static_assert(M::joint_logvar_floor == static_cast<float>(maif::nets::sensor_fusion_logvar_floor));
  check_precision_startup<M>(maif::nets::Fusion::precision_sensor);
}

TEST_CASE("the generated header states its architecture's cost and shapes") {
  using M = maif::model::mvae128_random;
  static_assert(maif::kernel::MaifStartupModel<M>);
  static_assert(maif::kernel::MaifStartupModel<maif::model::paper_random>);
  CHECK(M::encoder_multiply_adds == maif::nets::mvae128().encoder_multiply_adds());
  CHECK(M::decoder_multiply_adds == maif::nets::mvae128().decoder_multiply_adds());
  CHECK(DecoderShape<M::visual_decoder>::multiply_adds + DecoderShape<M::proprio_decoder>::multiply_adds ==
        M::decoder_multiply_adds);
  CHECK(M::weights_sha256.size() == 64);
}
