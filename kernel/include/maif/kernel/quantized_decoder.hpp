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
// The VJP uses the activations of the last forward pass, which must have been at the same z, and
// overwrites them: each layer's input cotangent is written over the previous layer's output (times
// that layer's act', which is all the VJP needs of it), so the workspace holds the layer outputs and
// one output-sized cotangent, not two more activation-sized buffers. The decoder's output (g(z), the
// predicted image or joints) is not overwritten.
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
  // Every layer's output, in order; after a VJP the first count - 1 hold cotangents (header comment).
  std::array<std::int32_t, Shape::values_offset[Shape::count]> values{};
  std::array<std::int32_t, Shape::output_size> cotangent{};  // dL/dg

  const std::int32_t* output() const { return values.data() + Shape::values_offset[Shape::count - 1]; }
  std::int32_t* output_cotangent() { return cotangent.data(); }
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

template <DecoderPath P, class L, Activation Prev, bool OwnActivation>
bool layer_vjp(const std::int32_t* y, std::int32_t* dy, std::int32_t* dx) {
  if constexpr (P == DecoderPath::fast) {
    return quantized_layer_vjp_fast<L, Prev, OwnActivation>(y, dy, dx);
  } else {
    return quantized_layer_vjp<L, Prev, OwnActivation>(y, dy, dx);
  }
}

// Layer I's VJP in the in-place schedule: its cotangent is the workspace's output cotangent (the last
// layer, whose act' is applied here) or the slot of its own output, where layer I + 1 wrote it with
// act' applied; its input cotangent goes over layer I - 1's output (or to dz).
template <DecoderPath P, class Layers, std::size_t I>
bool vjp_from(QuantizedDecoderWorkspace<Layers>& ws, std::int32_t* dz) {
  using Shape = DecoderShape<Layers>;
  using L = typename Shape::template layer<I>;
  constexpr bool last = I + 1 == Shape::count;
  std::int32_t* y = ws.values.data() + Shape::values_offset[I];
  std::int32_t* dy = last ? ws.cotangent.data() : y;
  if constexpr (I == 0) {
    return layer_vjp<P, L, Activation::identity, last>(y, dy, dz);
  } else {
    using Previous = typename Shape::template layer<I - 1>;
    std::int32_t* x = ws.values.data() + Shape::values_offset[I - 1];
    const bool ok = layer_vjp<P, L, Previous::desc.activation, last>(y, dy, x);
    return vjp_from<P, Layers, I - 1>(ws, dz) && ok;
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
  const bool ok = quantized_detail::none_is_marker(ws.cotangent.data(), Shape::output_size);
  return quantized_detail::vjp_from<P, Layers, Shape::count - 1>(ws, dz) && ok;
}

}  // namespace maif::kernel
