#pragma once
// A quantised decoder (a std::tuple of QuantizedDecoderLayer types, quantized_layers.hpp) run forward
// and backward in integers over a caller-owned workspace of raw 32-bit words, the integer counterpart
// of decoder.hpp:
//   QuantizedDecoderWorkspace<Layers> ws;
//   quantized_decoder_forward<FZ, FA>(z, ws);   // z with FZ fraction bits; every layer output with FA
//   const int32_t* g = ws.output();              // g(z): read it now, the VJP's cotangent replaces it
//   int32_t* dy = ws.output_cotangent();         // == output(): dL/dg in the caller's cotangent format,
//                                                // written over g (each dy_o may be formed from g_o)
//   quantized_decoder_vjp(ws, dz);               // dz = J_g(z)^T dy, same format
// Both return false when a value overflowed (the pass's outputs then hold the overflow marker
// somewhere; the caller treats the step as non-finite). An input holding the marker is refused too.
//
// Memory: two ping-pong buffers and one bit per ReLU output, not every layer's output. The input
// VJP needs of the forward pass only act'(y) of each layer, which for ReLU is the bit y > 0, so
// the forward pass writes layer i's output into buffer i mod 2 (the last layer's too), keeps the
// bits of each ReLU layer, and the VJP runs back through the same two buffers: layer i reads its
// output cotangent from buffer i mod 2 and writes its input cotangent, times act' of layer i - 1
// from its bits, into the other buffer. Buffer 0 holds the largest of the even layers' outputs,
// buffer 1 the largest of the odd ones'; the decoder's output cotangent is written over its output.
// (mvae128's visual decoder: buffers of 64 + 128 KB and 7.4 KB of bits, where keeping every
// layer's output took 296 KB.) The VJP uses the bits of the last forward pass, which must have been
// at the same z.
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

// Where the forward pass puts each layer's output and its ReLU bits (header comment).
template <QuantizedDecoderLayers Layers>
struct QuantizedDecoderSchedule : PingPongBuffers<Layers> {  // buffer_of, buffer_size (decoder.hpp)
  using Base = PingPongBuffers<Layers>;
  using typename Base::Shape;
  using Base::count;
  template <std::size_t I>
  static constexpr bool relu = Shape::template layer<I>::desc.activation == Activation::relu;
  // bits_offset[i]: the first 32-bit word of layer i's bits (ReLU layers only; others take none).
  static constexpr std::array<std::size_t, count + 1> bits_offset = [] {
    std::array<std::size_t, count + 1> o{};
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((o[I + 1] = o[I] + (relu<I> ? (Shape::template layer<I>::desc.out.size() + 31) / 32 : 0)), ...);
    }(std::make_index_sequence<count>{});
    return o;
  }();
};

template <QuantizedDecoderLayers Layers>
struct QuantizedDecoderWorkspace {
  using Shape = DecoderShape<Layers>;
  using Schedule = QuantizedDecoderSchedule<Layers>;
  static constexpr std::size_t output_buffer = Schedule::buffer_of(Shape::count - 1);
  std::array<std::int32_t, Schedule::buffer_size[0]> buffer0{};
  std::array<std::int32_t, Schedule::buffer_size[1]> buffer1{};
  std::array<std::uint32_t, Schedule::bits_offset[Shape::count] + 1> relu_bits{};  // y > 0 per ReLU output
  // The sliced sequence's fully connected VJP stage in flight found every cotangent times its channel's
  // alignment within 32 bits and wrote those products over the cotangents (quantized_sliced_decoder.hpp).
  std::uint32_t fc_cotangents_aligned = 0;

  std::int32_t* buffer(std::size_t b) { return b == 0 ? buffer0.data() : buffer1.data(); }
  const std::int32_t* buffer(std::size_t b) const { return b == 0 ? buffer0.data() : buffer1.data(); }
  // g(z) after a forward pass, until its cotangent is written over it (header comment).
  const std::int32_t* output() const { return buffer(output_buffer); }
  std::int32_t* output_cotangent() { return buffer(output_buffer); }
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

template <DecoderPath P, class L, Activation Prev>
bool layer_vjp(std::int32_t* dy, std::int32_t* dx) {
  // dy already carries act'(y) (the decoder applied it), so the layer's own y is not read.
  if constexpr (P == DecoderPath::fast) {
    return quantized_layer_vjp_fast<L, Prev, false>(nullptr, dy, dx);
  } else {
    return quantized_layer_vjp<L, Prev, false>(nullptr, dy, dx);
  }
}

inline void store_bits(const std::int32_t* y, std::size_t n, std::uint32_t* bits) {
  for (std::size_t w = 0; w < (n + 31) / 32; ++w) {
    std::uint32_t word = 0;
    const std::size_t end = n - 32 * w < 32 ? n - 32 * w : 32;
    for (std::size_t b = 0; b < end; ++b) word |= static_cast<std::uint32_t>(y[32 * w + b] > 0) << b;
    bits[w] = word;
  }
}

inline bool bit(const std::uint32_t* bits, std::size_t i) { return (bits[i / 32] >> (i % 32)) & 1u; }

// The slots a layer's VJP writes its input cotangent into, primed with act' of the previous layer's
// output from its bits (1 where y > 0, else 0): the layers' store (store_cotangent, quantized_layers.hpp)
// multiplies by act'_Prev of what the slot holds, so it then gives act'(y) dx as when the slot held y.
inline void prime_slots(const std::uint32_t* bits, std::size_t n, std::int32_t* slots) {
  for (std::size_t i = 0; i < n; ++i) slots[i] = bit(bits, i) ? 1 : 0;
}

// Layer I's VJP: its output cotangent (act' applied) is in buffer I mod 2; its input cotangent goes
// into the other buffer (layer I - 1's, primed from its bits) or to dz.
template <DecoderPath P, class Layers, std::size_t I>
bool vjp_from(QuantizedDecoderWorkspace<Layers>& ws, std::int32_t* dz) {
  using Schedule = QuantizedDecoderSchedule<Layers>;
  using L = typename DecoderShape<Layers>::template layer<I>;
  std::int32_t* dy = ws.buffer(Schedule::buffer_of(I));
  if constexpr (I == 0) {
    return layer_vjp<P, L, Activation::identity>(dy, dz);
  } else {
    using Previous = typename DecoderShape<Layers>::template layer<I - 1>;
    std::int32_t* dx = ws.buffer(Schedule::buffer_of(I - 1));
    if constexpr (Schedule::template relu<I - 1>)
      prime_slots(ws.relu_bits.data() + Schedule::bits_offset[I - 1], Previous::desc.out.size(), dx);
    const bool ok = layer_vjp<P, L, Previous::desc.activation>(dy, dx);
    return vjp_from<P, Layers, I - 1>(ws, dz) && ok;
  }
}

}  // namespace quantized_detail

template <int FZ, int FA, DecoderPath P = DecoderPath::reference, QuantizedDecoderLayers Layers>
bool quantized_decoder_forward(const std::int32_t* z, QuantizedDecoderWorkspace<Layers>& ws) {
  using Shape = DecoderShape<Layers>;
  using Schedule = QuantizedDecoderSchedule<Layers>;
  bool ok = quantized_detail::none_is_marker(z, Shape::input_size);
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (
        [&] {
          using L = typename Shape::template layer<I>;
          std::int32_t* y = ws.buffer(Schedule::buffer_of(I));
          const std::int32_t* x = I == 0 ? z : ws.buffer(Schedule::buffer_of(I + 1));  // (I - 1) mod 2
          ok = quantized_detail::layer_forward<P, L, I == 0 ? FZ : FA, FA>(x, y) && ok;
          if constexpr (Schedule::template relu<I>)
            quantized_detail::store_bits(y, L::desc.out.size(), ws.relu_bits.data() + Schedule::bits_offset[I]);
        }(),
        ...);
  }(std::make_index_sequence<Shape::count>{});
  return ok;
}

template <DecoderPath P = DecoderPath::reference, QuantizedDecoderLayers Layers>
bool quantized_decoder_vjp(QuantizedDecoderWorkspace<Layers>& ws, std::int32_t* dz) {
  using Shape = DecoderShape<Layers>;
  using Schedule = QuantizedDecoderSchedule<Layers>;
  constexpr std::size_t last = Shape::count - 1;
  std::int32_t* dy = ws.output_cotangent();
  const bool ok = quantized_detail::none_is_marker(dy, Shape::output_size);
  // The last layer's own act' from its bits (its output was overwritten by the cotangent).
  if constexpr (Schedule::template relu<last>) {
    const std::uint32_t* bits = ws.relu_bits.data() + Schedule::bits_offset[last];
    for (std::size_t o = 0; o < Shape::output_size; ++o) dy[o] = quantized_detail::bit(bits, o) ? dy[o] : 0;
  }
  return quantized_detail::vjp_from<P, Layers, last>(ws, dz) && ok;
}

}  // namespace maif::kernel
