#pragma once
// A quantised decoder (a std::tuple of QuantizedDecoderLayer types, quantized_layers.hpp) run forward
// and backward in integers over a caller-owned workspace of raw 32-bit words, the integer counterpart
// of decoder.hpp:
//   QuantizedDecoderWorkspace<Layers> ws;
//   quantized_decoder_forward<FZ, FA>(z, ws);   // z with FZ fraction bits; every layer output with FA
//   int32_t* dy = ws.output_cotangent();         // dL/dg in the caller's cotangent format, then
//   quantized_decoder_vjp(ws, dz);               // dz = J_g(z)^T dy, same format
// Both return false when a value overflowed (the pass's outputs then hold the overflow marker
// somewhere; the caller treats the step as non-finite). An input holding the marker is refused too.
// The VJP uses the activations of the last forward pass, which must have been at the same z.
// DecoderPath picks the layers' loops: reference (quantized_layers.hpp) or fast
// (quantized_layers_fast.hpp); the two give the same bits, so the path is a speed choice only.
#include <array>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <utility>

#include "maif/kernel/decoder.hpp"
#include "maif/kernel/quantized_layers.hpp"
#include "maif/kernel/quantized_layers_fast.hpp"

namespace maif::kernel {

namespace quantized_detail {
template <class Tuple>
inline constexpr bool quantized_layers = false;
template <class... L>
inline constexpr bool quantized_layers<std::tuple<L...>> = sizeof...(L) > 0 && (QuantizedDecoderLayer<L> && ...);
}  // namespace quantized_detail

template <class Tuple>
concept QuantizedDecoderLayers = DecoderLayers<Tuple> && quantized_detail::quantized_layers<Tuple>;

template <QuantizedDecoderLayers Layers>
struct QuantizedDecoderWorkspace {
  using Shape = DecoderShape<Layers>;
  std::array<std::int32_t, Shape::values_offset[Shape::count]> values{};  // every layer's output, in order
  std::array<std::int32_t, Shape::max_activation> cotangent_a{}, cotangent_b{};

  const std::int32_t* output() const { return values.data() + Shape::values_offset[Shape::count - 1]; }
  std::int32_t* output_cotangent() { return cotangent_a.data(); }
};

namespace quantized_detail {

inline bool none_is_marker(const std::int32_t* v, std::size_t n) {
  bool ok = true;
  for (std::size_t i = 0; i < n; ++i) ok = ok && v[i] != marker;
  return ok;
}

template <DecoderPath P, class L, int FI, int FO>
bool layer_forward(const std::int32_t* x, std::int32_t* y) {
  if constexpr (P == DecoderPath::fast) {
    return quantized_layer_forward_fast<L, FI, FO>(x, y);
  } else {
    return quantized_layer_forward<L, FI, FO>(x, y);
  }
}

template <DecoderPath P, class L>
bool layer_vjp(const std::int32_t* y, std::int32_t* dy, std::int32_t* dx) {
  if constexpr (P == DecoderPath::fast) {
    return quantized_layer_vjp_fast<L>(y, dy, dx);
  } else {
    return quantized_layer_vjp<L>(y, dy, dx);
  }
}

template <DecoderPath P, class Layers, std::size_t I>
bool vjp_from(QuantizedDecoderWorkspace<Layers>& ws, std::int32_t* dy, std::int32_t* other, std::int32_t* dz) {
  using Shape = DecoderShape<Layers>;
  using L = typename Shape::template layer<I>;
  const std::int32_t* y = ws.values.data() + Shape::values_offset[I];
  if constexpr (I == 0) {
    return layer_vjp<P, L>(y, dy, dz);
  } else {
    const bool ok = layer_vjp<P, L>(y, dy, other);
    return vjp_from<P, Layers, I - 1>(ws, other, dy, dz) && ok;
  }
}

}  // namespace quantized_detail

template <int FZ, int FA, DecoderPath P = DecoderPath::reference, QuantizedDecoderLayers Layers>
bool quantized_decoder_forward(const std::int32_t* z, QuantizedDecoderWorkspace<Layers>& ws) {
  using Shape = DecoderShape<Layers>;
  bool ok = quantized_detail::none_is_marker(z, Shape::input_size);
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((ok = quantized_detail::layer_forward<P, typename Shape::template layer<I>, I == 0 ? FZ : FA, FA>(
               I == 0 ? z : ws.values.data() + Shape::values_offset[I > 0 ? I - 1 : 0],
               ws.values.data() + Shape::values_offset[I]) &&
           ok),
     ...);
  }(std::make_index_sequence<Shape::count>{});
  return ok;
}

template <DecoderPath P = DecoderPath::reference, QuantizedDecoderLayers Layers>
bool quantized_decoder_vjp(QuantizedDecoderWorkspace<Layers>& ws, std::int32_t* dz) {
  using Shape = DecoderShape<Layers>;
  const bool ok = quantized_detail::none_is_marker(ws.cotangent_a.data(), Shape::output_size);
  return quantized_detail::vjp_from<P, Layers, Shape::count - 1>(ws, ws.cotangent_a.data(), ws.cotangent_b.data(), dz) &&
         ok;
}

}  // namespace maif::kernel
