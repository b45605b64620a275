#pragma once
// The start-up estimate of the latent belief from the first sensation, with the model's own encoders
// (a MaifStartupModel, model.hpp): no trainer, no weights file.
//
//   z0 = enc_q(q_n) + mu_v(enc_v(I_n))       q_n = (q - q_mean) / q_std per joint,
//                                            I_n = (I - image_mean) / image_std per pixel
// mu_v is the first latent_size values of the visual encoder's output (the rest is its log-variance,
// unused: no sampling). Without an image (nullptr) z0 = enc_q(q_n), as the trainer's encode() does
// when a modality is missing. This is the same arithmetic as maif::nets::encode (the trainer), summed
// in another order, so the two agree to rounding (tests/maif).
//
// A model with the precision fusion (nets/architecture.hpp; recognised here by its joint encoder's
// shapes: joint_count + 1 inputs, 2 x latent_size outputs) reads the joint sensors' noise std [rad] as
// the joint encoder's last input and gives [mu_q; logvar_q]; then, per latent value,
//   z0 = w mu_q + (1 - w) mu_v,   w = 1 / (1 + exp(logvar_q - logvar_v)),
// and without an image z0 = mu_q. With the noise-aware precision fusion (3 x latent_size joint encoder
// outputs [mu_q; logvar_q; logscale_q]) the joint expert's log-variance is instead
//   log(exp(logvar_q) + sd^2 exp(logscale_q))     (logvar_q itself at sd = 0).
// With the sensor-only fusion (the model declares joint_logvar_floor; 2 x latent_size outputs
// [mu_q; logscale_q]) it is log(sd^2 exp(logscale_q) + exp(joint_logvar_floor)): at sd = 0 the
// floor, so that a clean reading takes all the weight.
//
// Plain reference loops (one output value at a time): this runs once before the loop starts, never in
// the real-time step. Scalar-generic, no heap, no exceptions; the workspace is caller-owned and large
// (two buffers of the encoders' largest activation), keep it static or on the heap.
#include <array>
#include <cstddef>
#include <tuple>
#include <utility>

#include "maif/kernel/decoder_layers.hpp"
#include "maif/kernel/layer_desc.hpp"
#include "maif/kernel/model.hpp"

namespace maif::kernel {

namespace encoder_detail {

// One layer of any kind of the vocabulary, x -> y (reference arithmetic).
template <class T, class L>
void layer_forward(const T* x, T* y) {
  constexpr LayerDesc d = L::desc;
  if constexpr (d.kind == LayerKind::fully_connected || d.kind == LayerKind::conv_transpose2d) {
    layer_forward_reference<T, L>(x, y);
  } else if constexpr (d.kind == LayerKind::conv2d) {
    // y[co][oy][ox] = b[co] + sum_{ci,ky,kx} W[co][ci][ky][kx] x[ci][oy*s - p + ky][ox*s - p + kx]
    for (int co = 0; co < d.out.c; ++co)
      for (int oy = 0; oy < d.out.h; ++oy)
        for (int ox = 0; ox < d.out.w; ++ox) {
          T acc = T(L::bias[co]);
          for (int ci = 0; ci < d.in.c; ++ci)
            for (int ky = 0; ky < d.kernel; ++ky) {
              const int iy = oy * d.stride - d.padding + ky;
              if (iy < 0 || iy >= d.in.h) continue;
              for (int kx = 0; kx < d.kernel; ++kx) {
                const int ix = ox * d.stride - d.padding + kx;
                if (ix < 0 || ix >= d.in.w) continue;
                acc += T(L::weight[((static_cast<std::size_t>(co) * d.in.c + ci) * d.kernel + ky) * d.kernel + kx]) *
                       x[(static_cast<std::size_t>(ci) * d.in.h + iy) * d.in.w + ix];
              }
            }
          y[(static_cast<std::size_t>(co) * d.out.h + oy) * d.out.w + ox] = decoder_detail::activate<d.activation>(acc);
        }
  } else {
    static_assert(d.kind == LayerKind::max_pool2 || d.kind == LayerKind::avg_pool2, "unsupported layer kind");
    for (int c = 0; c < d.out.c; ++c)
      for (int oy = 0; oy < d.out.h; ++oy)
        for (int ox = 0; ox < d.out.w; ++ox) {
          const T* p = x + (static_cast<std::size_t>(c) * d.in.h + 2 * oy) * d.in.w + 2 * ox;
          const T a = p[0], b = p[1], e = p[d.in.w], f = p[d.in.w + 1];
          T v;
          if constexpr (d.kind == LayerKind::max_pool2) {
            const T ab = a < b ? b : a, ef = e < f ? f : e;  // std::max's order, as the trainer
            v = ab < ef ? ef : ab;
          } else {
            v = T(0.25) * (a + b + e + f);
          }
          y[(static_cast<std::size_t>(c) * d.out.h + oy) * d.out.w + ox] = decoder_detail::activate<d.activation>(v);
        }
  }
}

template <class Layers>
constexpr std::size_t largest_activation() {
  std::size_t m = std::tuple_element_t<0, Layers>::desc.in.size();
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((m = std::tuple_element_t<I, Layers>::desc.out.size() > m ? std::tuple_element_t<I, Layers>::desc.out.size() : m),
     ...);
  }(std::make_index_sequence<std::tuple_size_v<Layers>>{});
  return m;
}

template <class Layers>
constexpr std::size_t output_size() {
  return std::tuple_element_t<std::tuple_size_v<Layers> - 1, Layers>::desc.out.size();
}

// Runs the network on the input already in a; returns where the output is (a or b).
template <class T, class Layers, std::size_t I = 0>
T* run_network(T* a, T* b) {
  if constexpr (I == std::tuple_size_v<Layers>) {
    (void)b;
    return a;
  } else {
    layer_forward<T, std::tuple_element_t<I, Layers>>(a, b);
    return run_network<T, Layers, I + 1>(b, a);
  }
}

}  // namespace encoder_detail

// True for a model with the precision fusion (see the top of this file).
template <MaifStartupModel Model>
inline constexpr bool uses_precision_fusion =
    std::tuple_element_t<0, typename Model::proprio_encoder>::desc.in.size() == Model::joint_count + 1;

// True for a precision-fusion model whose joint variance is the sensor's alone (the top of this file).
template <MaifStartupModel Model>
inline constexpr bool uses_sensor_only_fusion = requires { Model::joint_logvar_floor; };

template <class T, MaifStartupModel Model>
struct EncoderWorkspace {
  static constexpr std::size_t size = [] {
    const std::size_t v = encoder_detail::largest_activation<typename Model::visual_encoder>();
    const std::size_t q = encoder_detail::largest_activation<typename Model::proprio_encoder>();
    return v > q ? v : q;
  }();
  std::array<T, size> a{}, b{};
  // The joint encoder's log-variances while the visual encoder runs (precision fusion only).
  std::array<T, uses_precision_fusion<Model> ? Model::latent_size : 0> logvar_q{};
};

// z0 (latent_size values) from q (joint_count values, rad) and the image (image_size values in [0,1],
// or nullptr). joint_noise_sd [rad]: the joint sensors' noise std, read by a precision-fusion model's
// joint encoder (0: clean sensors); a sum-fusion model has no such input and ignores it.
template <class T, MaifStartupModel Model>
void encode_latent(const T* q, const T* image, EncoderWorkspace<T, Model>& ws, T* z0, T joint_noise_sd = T(0)) {
  using Visual = typename Model::visual_encoder;
  using Proprio = typename Model::proprio_encoder;
  constexpr bool precision = uses_precision_fusion<Model>;
  constexpr std::size_t L = Model::latent_size;
  static_assert(std::tuple_element_t<0, Proprio>::desc.in.size() == Model::joint_count + (precision ? 1 : 0),
                "joint encoder input: the joints (and the noise std)");
  constexpr std::size_t joint_outputs = encoder_detail::output_size<Proprio>();
  constexpr bool noise_aware = precision && joint_outputs == 3 * L;
  static_assert(precision ? joint_outputs == 2 * L || noise_aware : joint_outputs == L, "joint encoder output");
  static_assert(std::tuple_element_t<0, Visual>::desc.in.size() == Model::image_size, "image encoder input");
  static_assert(encoder_detail::output_size<Visual>() == 2 * L, "image encoder output: mu, logvar");
  for (std::size_t j = 0; j < Model::joint_count; ++j) ws.a[j] = (q[j] - T(Model::q_mean[j])) / T(Model::q_std[j]);
  if constexpr (precision) ws.a[Model::joint_count] = joint_noise_sd;
  const T* zq = encoder_detail::run_network<T, Proprio>(ws.a.data(), ws.b.data());
  for (std::size_t i = 0; i < L; ++i) z0[i] = zq[i];  // mu_q
  if (!image) return;
  // The visual encoder reuses both buffers: logvar_q waits in its own array.
  constexpr bool sensor_only = uses_sensor_only_fusion<Model>;
  static_assert(!sensor_only || (precision && !noise_aware), "sensor-only fusion: [mu_q; logscale_q]");
  // The own-variance term (a) and the noise's log-scale (at b_offset), then log(exp(a) + sd^2 exp(b)).
  constexpr std::size_t b_offset = sensor_only ? L : 2 * L;
  if constexpr (precision) {
    for (std::size_t i = 0; i < L; ++i) {
      if constexpr (sensor_only) {
        ws.logvar_q[i] = T(Model::joint_logvar_floor);
      } else {
        ws.logvar_q[i] = zq[L + i];
      }
    }
  }
  if constexpr (noise_aware || sensor_only) {
    if (joint_noise_sd > T(0)) {
      using std::exp;
      using std::log;
      const T log_sd2 = T(2) * log(joint_noise_sd);
      for (std::size_t i = 0; i < L; ++i) {  // log(exp(a) + exp(b)) without overflow
        const T a = ws.logvar_q[i], b = zq[b_offset + i] + log_sd2;
        const T hi = a > b ? a : b, lo = a > b ? b : a;
        ws.logvar_q[i] = hi + log(T(1) + exp(lo - hi));
      }
    }
  }
  for (std::size_t p = 0; p < Model::image_size; ++p)
    ws.a[p] = (image[p] - T(Model::image_mean)) / T(Model::image_std);
  const T* zv = encoder_detail::run_network<T, Visual>(ws.a.data(), ws.b.data());
  if constexpr (!precision) {
    for (std::size_t i = 0; i < L; ++i) z0[i] += zv[i];
  } else {
    using std::exp;
    for (std::size_t i = 0; i < L; ++i) {
      const T w = T(1) / (T(1) + exp(ws.logvar_q[i] - zv[L + i]));
      z0[i] = w * z0[i] + (T(1) - w) * zv[i];
    }
  }
}

}  // namespace maif::kernel
