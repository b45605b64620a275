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

template <class T, MaifStartupModel Model>
struct EncoderWorkspace {
  static constexpr std::size_t size = [] {
    const std::size_t v = encoder_detail::largest_activation<typename Model::visual_encoder>();
    const std::size_t q = encoder_detail::largest_activation<typename Model::proprio_encoder>();
    return v > q ? v : q;
  }();
  std::array<T, size> a{}, b{};
};

// z0 (latent_size values) from q (joint_count values, rad) and the image (image_size values in [0,1],
// or nullptr).
template <class T, MaifStartupModel Model>
void encode_latent(const T* q, const T* image, EncoderWorkspace<T, Model>& ws, T* z0) {
  using Visual = typename Model::visual_encoder;
  using Proprio = typename Model::proprio_encoder;
  static_assert(std::tuple_element_t<0, Proprio>::desc.in.size() == Model::joint_count, "joint encoder input");
  static_assert(encoder_detail::output_size<Proprio>() == Model::latent_size, "joint encoder output");
  static_assert(std::tuple_element_t<0, Visual>::desc.in.size() == Model::image_size, "image encoder input");
  static_assert(encoder_detail::output_size<Visual>() == 2 * Model::latent_size, "image encoder output: mu, logvar");
  for (std::size_t j = 0; j < Model::joint_count; ++j) ws.a[j] = (q[j] - T(Model::q_mean[j])) / T(Model::q_std[j]);
  const T* zq = encoder_detail::run_network<T, Proprio>(ws.a.data(), ws.b.data());
  for (std::size_t i = 0; i < Model::latent_size; ++i) z0[i] = zq[i];
  if (!image) return;
  for (std::size_t p = 0; p < Model::image_size; ++p)
    ws.a[p] = (image[p] - T(Model::image_mean)) / T(Model::image_std);
  const T* zv = encoder_detail::run_network<T, Visual>(ws.a.data(), ws.b.data());
  for (std::size_t i = 0; i < Model::latent_size; ++i) z0[i] += zv[i];
}

}  // namespace maif::kernel
