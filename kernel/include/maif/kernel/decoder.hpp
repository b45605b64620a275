#pragma once
// A decoder (a std::tuple of layer types, as maif-codegen emits them: Model::visual_decoder,
// Model::proprio_decoder) run forward and backward (input-VJP) over a caller-owned workspace of
// compile-time size. No heap, no exceptions; shapes checked at compile time.
//
//   DecoderWorkspace<T, Layers> ws;               // the output, two ping-pong buffers, ReLU bits
//   decoder_forward<Path>(z, ws);                 // ws.output() = g(z)
//   T* dy = ws.output_cotangent();                // write dL/dg here (output_size values), then
//   decoder_vjp<Path>(ws, dz);                    // dz = J_g(z)^T dy (overwrites the buffers)
// The VJP uses what the last forward pass kept, which must have been at the same z; it may run
// again with another cotangent (ws.output() and the kept activations are not overwritten).
//
// Memory: the input-VJP needs of the forward pass only act'(y) of each layer, which for ReLU is the
// bit y > 0. So the forward pass writes layer i's output into buffer i mod 2 (except the last layer's,
// which has its own array: it is the prediction the caller reads, also after the VJP), keeps one bit
// per ReLU output (the value itself for sigmoid and tanh_relu layers, nothing for identity), and the
// VJP runs back through the same two buffers: layer i's output cotangent is in buffer i mod 2, its
// act' comes from the kept bits (or values, or the output), and its input cotangent is written into
// the other buffer, over layer i - 1's output, which is no longer needed. Buffer b holds the largest
// output of the layers of parity b (the last layer's counted: its cotangent goes there). mvae128's
// visual decoder: 64 + 128 KB of buffers, a 64 KB output and 7.4 KB of bits, where keeping every
// layer's output and two cotangent buffers took 552 KB. The same schedule as the integer decoders'
// (quantized_decoder.hpp), and the same values: the forward outputs are the ones a kept-everything
// workspace holds, and act' from a bit is act' from y (y > 0 either way), so the bits are unchanged.
#include <array>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>

#include "maif/kernel/decoder_layers.hpp"

namespace maif::kernel {

template <class Layers>
struct DecoderShape {
  static constexpr std::size_t count = std::tuple_size_v<Layers>;
  template <std::size_t I>
  using layer = std::tuple_element_t<I, Layers>;
  static constexpr std::size_t input_size = layer<0>::desc.in.size();
  static constexpr std::size_t output_size = layer<count - 1>::desc.out.size();

  static constexpr std::size_t max_scratch = [] {
    std::size_t m = 1;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((m = fast_scratch_size<layer<I>>() > m ? fast_scratch_size<layer<I>>() : m), ...);
    }(std::make_index_sequence<count>{});
    return m;
  }();
  // Multiply-adds of one forward pass; the input-VJP costs the same (each weight meets each output
  // position it touches once either way).
  static constexpr std::uint64_t multiply_adds = [] {
    std::uint64_t m = 0;
    [&]<std::size_t... I>(std::index_sequence<I...>) { ((m += layer<I>::desc.multiply_adds()), ...); }(
        std::make_index_sequence<count>{});
    return m;
  }();

  static constexpr bool chained = [] {
    bool ok = true;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((ok = ok && (I == 0 || layer<I>::desc.in.size() == layer<(I > 0 ? I - 1 : 0)>::desc.out.size())), ...);
    }(std::make_index_sequence<count>{});
    return ok;
  }();
  static_assert(chained, "each layer's input must be the previous layer's output");
};

// The ReLU bits' layout: value i is bit (i / 16) % 32 of word (i / 512) * 16 + i % 16, so that 16
// consecutive values set or test the same bit of 16 consecutive words. A layer's loops over its bits
// are then vertical: per value a compare (or a shift and a mask) in lanes, which the compiler
// vectorises, where one word per 32 consecutive values needs a horizontal gather of 32 compares.
inline constexpr std::size_t relu_bit_lanes = 16, relu_bit_block = 32 * relu_bit_lanes;
constexpr std::size_t relu_bit_words(std::size_t values) {
  return (values + relu_bit_block - 1) / relu_bit_block * relu_bit_lanes;
}
constexpr std::size_t relu_bit_word(std::size_t i) { return i / relu_bit_block * relu_bit_lanes + i % relu_bit_lanes; }
constexpr unsigned relu_bit_shift(std::size_t i) { return static_cast<unsigned>(i / relu_bit_lanes % 32); }

// The two ping-pong buffers both decoder workspaces (this one and quantized_decoder.hpp's) run on:
// layer i's output (or, for the last layer, its cotangent) in buffer i mod 2, so buffer b holds the
// largest output of the layers of parity b.
template <class Layers>
struct PingPongBuffers {
  using Shape = DecoderShape<Layers>;
  static constexpr std::size_t count = Shape::count, last = Shape::count - 1;
  static constexpr std::size_t buffer_of(std::size_t layer) { return layer % 2; }
  static constexpr std::array<std::size_t, 2> buffer_size = [] {
    std::array<std::size_t, 2> b{1, 1};
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((b[I % 2] = Shape::template layer<I>::desc.out.size() > b[I % 2] ? Shape::template layer<I>::desc.out.size()
                                                                           : b[I % 2]),
       ...);
    }(std::make_index_sequence<count>{});
    return b;
  }();
};

// Where each layer's output goes and what the VJP keeps of it (header comment).
template <class Layers>
struct DecoderSchedule : PingPongBuffers<Layers> {
  using Base = PingPongBuffers<Layers>;
  using typename Base::Shape;
  using Base::count, Base::last;
  template <std::size_t I>
  static constexpr Activation activation = Shape::template layer<I>::desc.activation;
  // Layer I < last keeps one bit per output (ReLU) or its values (sigmoid, tanh_relu: act' needs y);
  // identity layers keep nothing; the last layer's act' reads the output array.
  template <std::size_t I>
  static constexpr bool keeps_bits = I < last && activation<I> == Activation::relu;
  template <std::size_t I>
  static constexpr bool keeps_values =
      I < last && (activation<I> == Activation::sigmoid || activation<I> == Activation::tanh_relu);
  // bits_offset[i]: layer i's first 32-bit word of bits; kept_offset[i]: its first kept value.
  static constexpr std::array<std::size_t, count + 1> bits_offset = [] {
    std::array<std::size_t, count + 1> o{};
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((o[I + 1] = o[I] + (keeps_bits<I> ? relu_bit_words(Shape::template layer<I>::desc.out.size()) : 0)), ...);
    }(std::make_index_sequence<count>{});
    return o;
  }();
  static constexpr std::array<std::size_t, count + 1> kept_offset = [] {
    std::array<std::size_t, count + 1> o{};
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((o[I + 1] = o[I] + (keeps_values<I> ? Shape::template layer<I>::desc.out.size() : 0)), ...);
    }(std::make_index_sequence<count>{});
    return o;
  }();
};

template <class T, class Layers>
struct DecoderWorkspace {
  using Shape = DecoderShape<Layers>;
  using Schedule = DecoderSchedule<Layers>;
  // Each array on a cache line of its own: the fast path's vector loads and stores then do not
  // straddle lines because an array before them has an odd length (the bits' word count).
  alignas(64) std::array<T, Shape::output_size> output_values{};  // g(z), the last layer's output
  alignas(64) std::array<T, Schedule::buffer_size[0]> buffer0{};  // layer outputs and cotangents of even layers
  alignas(64) std::array<T, Schedule::buffer_size[1]> buffer1{};  // ... of odd layers
  alignas(64) std::array<std::uint32_t, Schedule::bits_offset[Shape::count] + 1> relu_bits{};  // y > 0 per ReLU output
  alignas(64) std::array<T, Schedule::kept_offset[Shape::count] + 1> kept_values{};  // sigmoid / tanh_relu outputs
  alignas(64) std::array<T, Shape::max_scratch> scratch{};  // the fast path's zero-padded copies

  const T* output() const { return output_values.data(); }
  T* output_cotangent() { return buffer(Schedule::buffer_of(Schedule::last)); }  // where the VJP reads dL/d(output)
  T* buffer(std::size_t b) { return b == 0 ? buffer0.data() : buffer1.data(); }
  const T* buffer(std::size_t b) const { return b == 0 ? buffer0.data() : buffer1.data(); }
  // Where layer I's output goes, and where its input comes from (the decoder input z for layer 0).
  template <std::size_t I>
  T* layer_output() {
    if constexpr (I == Schedule::last) {
      return output_values.data();
    } else {
      return buffer(Schedule::buffer_of(I));
    }
  }
  template <std::size_t I>
  const T* layer_input(const T* z) const {
    if constexpr (I == 0) {
      return z;
    } else {
      return buffer(Schedule::buffer_of(I - 1));
    }
  }
};

namespace decoder_detail {

inline void set_relu_bit(std::uint32_t* bits, std::size_t i, bool value) {
  const std::uint32_t mask = std::uint32_t(1) << relu_bit_shift(i);
  std::uint32_t& word = bits[relu_bit_word(i)];
  word = value ? word | mask : word & ~mask;
}
inline bool relu_bit(const std::uint32_t* bits, std::size_t i) {
  return (bits[relu_bit_word(i)] >> relu_bit_shift(i)) & 1u;
}

#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
// The two loops below over whole blocks of 512 values, in vector registers (the unpinned float builds):
// GCC vectorised the scalar loops over the bit rows, with two permutes per 16 values, and the two
// passes took 8 % of the paper decoder's step. The same bits and the same dy, in the same layout.
typedef std::int32_t relu_word_vector
    __attribute__((vector_size(float_lanes * sizeof(std::int32_t)), aligned(alignof(std::int32_t)), __may_alias__));
inline constexpr std::size_t relu_word_vectors = relu_bit_lanes / float_lanes;  // per row of 16 values
static_assert(relu_bit_lanes % float_lanes == 0, "rows of whole vectors");

// Returns the values done (whole blocks).
inline std::size_t store_relu_bits_vector(const float* y, std::size_t n, std::uint32_t* bits) {
  const std::size_t whole = n / relu_bit_block * relu_bit_block;
  for (std::size_t base = 0; base < whole; base += relu_bit_block) {
    relu_word_vector word[relu_word_vectors] = {};
    for (unsigned k = 0; k < 32; ++k) {
      const auto bit = static_cast<std::int32_t>(std::uint32_t(1) << k);
#pragma GCC unroll 4
      for (std::size_t h = 0; h < relu_word_vectors; ++h)
        word[h] |= (load_vector(y + base + k * relu_bit_lanes + h * float_lanes) > float_vector{}) & bit;
    }
    for (std::size_t h = 0; h < relu_word_vectors; ++h)
      *reinterpret_cast<relu_word_vector*>(bits + base / 32 + h * float_lanes) = word[h];
  }
  return whole;
}

inline std::size_t apply_relu_bits_vector(const std::uint32_t* bits, std::size_t n, float* dy) {
  const std::size_t whole = n / relu_bit_block * relu_bit_block;
  for (std::size_t base = 0; base < whole; base += relu_bit_block) {
    relu_word_vector word[relu_word_vectors];
    for (std::size_t h = 0; h < relu_word_vectors; ++h)
      word[h] = *reinterpret_cast<const relu_word_vector*>(bits + base / 32 + h * float_lanes);
    for (unsigned k = 0; k < 32; ++k)
#pragma GCC unroll 4
      for (std::size_t h = 0; h < relu_word_vectors; ++h) {
        float* d = dy + base + k * relu_bit_lanes + h * float_lanes;
        const relu_word_vector set = (word[h] >> k) & 1;
        store_vector(d, set != 0 ? load_vector(d) : float_vector{});
      }
  }
  return whole;
}
#endif

// bits := (y > 0) for a whole layer of n values.
// (Both loops run whole rows of 16 values, including the rows of a last, partial block: the joint
// decoder's ReLU layers, 128 and 64 values, are all partial block; only a last partial row is scalar.)
template <class T>
void store_relu_bits(const T* y, std::size_t n, std::uint32_t* bits) {
  std::size_t first = 0;
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
  if constexpr (std::is_same_v<T, float> && unpinned_float_kernels) first = store_relu_bits_vector(y, n, bits);
#endif
  for (std::size_t base = first; base < n; base += relu_bit_block) {
    const std::size_t left = n - base;
    const unsigned rows = left >= relu_bit_block ? 32u : static_cast<unsigned>(left / relu_bit_lanes);
    std::uint32_t word[relu_bit_lanes] = {};
    for (unsigned k = 0; k < rows; ++k)
      for (std::size_t l = 0; l < relu_bit_lanes; ++l)
        word[l] |= std::uint32_t(y[base + k * relu_bit_lanes + l] > T(0)) << k;
    for (std::size_t i = base + rows * relu_bit_lanes; i < n && rows < 32; ++i)  // the last partial row
      word[i % relu_bit_lanes] |= std::uint32_t(y[i] > T(0)) << rows;
    for (std::size_t l = 0; l < relu_bit_lanes; ++l) bits[base / 32 + l] = word[l];
  }
}

// dy := (y > 0) ? dy : 0 from the bits, for a whole layer of n values (act' of ReLU).
template <class T>
void apply_relu_bits(const std::uint32_t* bits, std::size_t n, T* dy) {
  std::size_t first = 0;
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
  if constexpr (std::is_same_v<T, float> && unpinned_float_kernels) first = apply_relu_bits_vector(bits, n, dy);
#endif
  for (std::size_t base = first; base < n; base += relu_bit_block) {
    const std::size_t left = n - base;
    const unsigned rows = left >= relu_bit_block ? 32u : static_cast<unsigned>(left / relu_bit_lanes);
    const std::uint32_t* word = bits + base / 32;
    for (unsigned k = 0; k < rows; ++k)
      for (std::size_t l = 0; l < relu_bit_lanes; ++l) {
        T& d = dy[base + k * relu_bit_lanes + l];
        d = (word[l] >> k) & 1u ? d : T(0);
      }
    for (std::size_t i = base + rows * relu_bit_lanes; i < n && rows < 32; ++i)
      dy[i] = (word[i % relu_bit_lanes] >> rows) & 1u ? dy[i] : T(0);
  }
}

// Keeps what layer I's VJP needs of its outputs y[begin, end) (its bits or values; nothing otherwise):
// the sliced pathway's units, a few values at a time.
template <class T, class Layers, std::size_t I>
void keep_activation(DecoderWorkspace<T, Layers>& ws, const T* y, std::size_t begin, std::size_t end) {
  using Schedule = DecoderSchedule<Layers>;
  if constexpr (Schedule::template keeps_bits<I>) {
    std::uint32_t* bits = ws.relu_bits.data() + Schedule::bits_offset[I];
    for (std::size_t i = begin; i < end; ++i) set_relu_bit(bits, i, y[i] > T(0));
  } else if constexpr (Schedule::template keeps_values<I>) {
    T* kept = ws.kept_values.data() + Schedule::kept_offset[I];
    for (std::size_t i = begin; i < end; ++i) kept[i] = y[i];
  } else {
    (void)ws, (void)y, (void)begin, (void)end;
  }
}

// The same for the whole layer (the unsliced forward pass).
template <class T, class Layers, std::size_t I>
void keep_layer_activation(DecoderWorkspace<T, Layers>& ws, const T* y) {
  using Schedule = DecoderSchedule<Layers>;
  constexpr std::size_t n = DecoderShape<Layers>::template layer<I>::desc.out.size();
  if constexpr (Schedule::template keeps_bits<I>) {
    store_relu_bits(y, n, ws.relu_bits.data() + Schedule::bits_offset[I]);
  } else {
    keep_activation<T, Layers, I>(ws, y, 0, n);
  }
}

// act' of layer I applied to value `index` of its output cotangent, from what the forward pass kept
// (the sliced pathway's units).
template <class T, class Layers, std::size_t I>
T kept_activation_vjp(const DecoderWorkspace<T, Layers>& ws, std::size_t index, T dy) {
  using Schedule = DecoderSchedule<Layers>;
  if constexpr (I == Schedule::last) {
    return activation_vjp<Schedule::template activation<I>>(ws.output_values[index], dy);
  } else if constexpr (Schedule::template keeps_bits<I>) {
    return relu_bit(ws.relu_bits.data() + Schedule::bits_offset[I], index) ? dy : T(0);
  } else if constexpr (Schedule::template keeps_values<I>) {
    return activation_vjp<Schedule::template activation<I>>(ws.kept_values[Schedule::kept_offset[I] + index], dy);
  } else {
    static_assert(Schedule::template activation<I> == Activation::identity, "unkept activation");
    (void)ws, (void)index;
    return dy;
  }
}

// The same for the whole layer's cotangent dy (the unsliced VJP).
template <class T, class Layers, std::size_t I>
void apply_kept_activation_vjp(const DecoderWorkspace<T, Layers>& ws, T* dy) {
  using Schedule = DecoderSchedule<Layers>;
  using L = typename DecoderShape<Layers>::template layer<I>;
  if constexpr (I == Schedule::last) {
    layer_activation_vjp<T, L>(ws.output_values.data(), dy);
  } else if constexpr (Schedule::template keeps_bits<I>) {
    apply_relu_bits(ws.relu_bits.data() + Schedule::bits_offset[I], L::desc.out.size(), dy);
  } else if constexpr (Schedule::template keeps_values<I>) {
    layer_activation_vjp<T, L>(ws.kept_values.data() + Schedule::kept_offset[I], dy);
  } else {
    static_assert(Schedule::template activation<I> == Activation::identity, "unkept activation");
    (void)ws, (void)dy;
  }
}

template <DecoderPath P, class T, class L>
void forward_layer(const T* x, T* y, T* scratch) {
  if constexpr (P == DecoderPath::reference) {
    (void)scratch;
    layer_forward_reference<T, L>(x, y);
  } else {
    layer_forward_fast<T, L>(x, y, scratch);
  }
}

template <DecoderPath P, class T, class L>
void input_vjp_layer(const T* d, T* dx, T* scratch) {
  if constexpr (P == DecoderPath::reference) {
    (void)scratch;
    layer_input_vjp_reference<T, L>(d, dx);
  } else {
    layer_input_vjp_fast<T, L>(d, dx, scratch);
  }
}

// Layers I = count-1 down to 0: layer I's cotangent (buffer I mod 2) times act', then its input
// cotangent into the other buffer, or into dz for layer 0.
template <DecoderPath P, class T, class Layers, std::size_t I>
void vjp_from(DecoderWorkspace<T, Layers>& ws, T* dz) {
  using Schedule = DecoderSchedule<Layers>;
  using L = typename DecoderShape<Layers>::template layer<I>;
  T* dy = ws.buffer(Schedule::buffer_of(I));
  apply_kept_activation_vjp<T, Layers, I>(ws, dy);
  if constexpr (I == 0) {
    input_vjp_layer<P, T, L>(dy, dz, ws.scratch.data());
  } else {
    input_vjp_layer<P, T, L>(dy, ws.buffer(Schedule::buffer_of(I - 1)), ws.scratch.data());
    vjp_from<P, T, Layers, I - 1>(ws, dz);
  }
}

}  // namespace decoder_detail

template <DecoderPath P, class T, class Layers>
void decoder_forward(const T* z, DecoderWorkspace<T, Layers>& ws) {
  using Shape = DecoderShape<Layers>;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (
        [&] {
          T* y = ws.template layer_output<I>();
          decoder_detail::forward_layer<P, T, typename Shape::template layer<I>>(ws.template layer_input<I>(z), y,
                                                                                ws.scratch.data());
          decoder_detail::keep_layer_activation<T, Layers, I>(ws, y);
        }(),
        ...);
  }(std::make_index_sequence<Shape::count>{});
}

// dz = J(z)^T (the cotangent in ws.output_cotangent()), at the z of the last decoder_forward (whose
// kept activations it uses). Overwrites the two buffers.
template <DecoderPath P, class T, class Layers>
void decoder_vjp(DecoderWorkspace<T, Layers>& ws, T* dz) {
  decoder_detail::vjp_from<P, T, Layers, DecoderShape<Layers>::count - 1>(ws, dz);
}

}  // namespace maif::kernel
