#pragma once
// The model contract: what a generated model type (maif-codegen's `maif::model::<name>`, header
// "maif/model/<name>.hpp") must provide for the MAIF kernel, written as C++20 concepts so that a
// model missing a member fails to compile with the concept's name instead of deep inside a template.
//
//   DecoderLayer<L>        one layer the decoders run: static constexpr LayerDesc desc (fully connected
//                          or transposed convolution), float weight[] and bias[] (PyTorch layout), and
//                          for a transposed convolution forward_weights[], packed per output phase
//                          (layer_desc.hpp); optionally, for a fully connected layer, int16 rows
//                          row_weights[] / row_scale[] that the fast path reads (int16_rows.hpp)
//   NetworkLayer<L>        one layer of any kind of the vocabulary (the encoders also use conv2d and
//                          pools), with weight[] and bias[] when it has parameters
//   MaifModel<M>           what Maif<T, M> reads every step: sizes, the joint normalisation q_mean /
//                          q_std, the sensory variances sigma_q (per joint) and sigma_v (per pixel), and
//                          the two decoders as std::tuple<layer...>
//                          (optional: sigma_v_sqrt, the per-pixel square roots maif-codegen bakes in,
//                          which Maif<float, M> reads instead of computing them)
//   MaifStartupModel<M>    a MaifModel that also carries its encoders and the image normalisation, for
//                          the start-up estimate of z (encoder.hpp)
// The arrays need not be constexpr: a generated model declares them in its header and defines them
// once, in its own object file.
#include <concepts>
#include <cstddef>
#include <tuple>

#include "maif/kernel/layer_desc.hpp"

namespace maif::kernel {

namespace model_detail {
template <class A>
constexpr std::size_t extent_of(const A& a) {
  return sizeof(a) / sizeof(a[0]);
}
}  // namespace model_detail

template <class L>
concept NetworkLayer = requires {
  { L::desc } -> std::convertible_to<LayerDesc>;
} && (!L::desc.has_parameters() || requires {
  { L::weight[0] } -> std::convertible_to<float>;
  { L::bias[0] } -> std::convertible_to<float>;
  requires model_detail::extent_of(L::weight) == L::desc.weight_count();
  requires model_detail::extent_of(L::bias) == L::desc.bias_count();
});

template <class L>
concept DecoderLayer =
    NetworkLayer<L> &&
    (L::desc.kind == LayerKind::fully_connected || L::desc.kind == LayerKind::conv_transpose2d) &&
    (L::desc.kind != LayerKind::conv_transpose2d || requires {
      { L::forward_weights[0] } -> std::convertible_to<float>;
      requires model_detail::extent_of(L::forward_weights) == conv_t_packed_size(L::desc);
    });

namespace model_detail {
template <class Tuple>
inline constexpr bool decoder_layers = false;
template <class... L>
inline constexpr bool decoder_layers<std::tuple<L...>> = sizeof...(L) > 0 && (DecoderLayer<L> && ...);
template <class Tuple>
inline constexpr bool network_layers = false;
template <class... L>
inline constexpr bool network_layers<std::tuple<L...>> = sizeof...(L) > 0 && (NetworkLayer<L> && ...);
}  // namespace model_detail

// A non-empty std::tuple of decoder layers, in order.
template <class Tuple>
concept DecoderLayers = model_detail::decoder_layers<Tuple>;
// A non-empty std::tuple of layers of any kind, in order.
template <class Tuple>
concept NetworkLayers = model_detail::network_layers<Tuple>;

template <class M>
concept MaifModel = requires {
  { M::joint_count } -> std::convertible_to<std::size_t>;
  { M::latent_size } -> std::convertible_to<std::size_t>;
  { M::image_height } -> std::convertible_to<std::size_t>;
  { M::image_width } -> std::convertible_to<std::size_t>;
  { M::image_size } -> std::convertible_to<std::size_t>;
  { M::q_mean[0] } -> std::convertible_to<float>;
  { M::q_std[0] } -> std::convertible_to<float>;
  { M::sigma_q[0] } -> std::convertible_to<float>;
  { M::sigma_v[0] } -> std::convertible_to<float>;
  requires model_detail::extent_of(M::q_mean) == M::joint_count;
  requires model_detail::extent_of(M::q_std) == M::joint_count;
  requires model_detail::extent_of(M::sigma_q) == M::joint_count;
  requires model_detail::extent_of(M::sigma_v) == M::image_size;
  requires M::image_size == M::image_height * M::image_width;
  typename M::visual_decoder;
  typename M::proprio_decoder;
  requires DecoderLayers<typename M::visual_decoder>;
  requires DecoderLayers<typename M::proprio_decoder>;
};

template <class M>
concept MaifStartupModel = MaifModel<M> && requires {
  { M::image_mean } -> std::convertible_to<float>;
  { M::image_std } -> std::convertible_to<float>;
  typename M::visual_encoder;
  typename M::proprio_encoder;
  requires NetworkLayers<typename M::visual_encoder>;
  requires NetworkLayers<typename M::proprio_encoder>;
};

}  // namespace maif::kernel
