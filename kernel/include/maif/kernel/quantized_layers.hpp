#pragma once
// One decoder layer's forward pass and input-VJP in integers: the reference integer path of the
// fixed-point MAIF. The layer is a QuantizedDecoderLayer, what `maif-codegen --quantize int16|int8`
// emits (codegen/quantize.hpp): besides the float members of DecoderLayer,
//   static constexpr int weight_bits;                    16 or 8
//   static constexpr std::int8_t weight_shift[out_c];    weight ~= qweight * 2^-weight_shift[o]
//   static constexpr int bias_fraction_bits;             bias ~= qbias * 2^-bias_fraction_bits
//   static const intN_t qweight[];  static const std::int32_t qbias[out_c];   (PyTorch layout)
// Symmetric quantisation (zero point 0) with a power-of-two scale per output channel.
//
// Activations and cotangents are raw signed 32-bit fixed-point words (value = raw 2^-F), the formats
// chosen by the caller (q_formats.hpp): the forward pass reads its input with FI fraction bits and
// writes its output with FO; the VJP is linear, so its cotangents keep one format throughout (the
// caller's). Each output is one 64-bit sum of exact products and one rounding (to nearest, ties away
// from zero):
//   forward  y_o = act( round( (sum_i q_oi x_i + b_o) 2^-(s_o + FI - FO) ) ),  b_o = qbias aligned to 2^-(s_o + FI)
//   vjp      d_o = act'(y_o) dy_o;  dx_i = round( sum_o q_oi d_o 2^(S - s_o) 2^-S ),  S = max_o s_o
// The VJP's weights are the forward's, so it is the exact transpose of the forward's linear part up to
// that one rounding per input (tests/maif/test_quantized_decoder.cpp checks <J v, w> = <v, J^T w>).
// The sums cannot overflow: static_asserts below bound them from the weight bits, the fan-in / fan-out
// and the shifts (which codegen caps for the purpose). A result outside +-(2^31 - 1) is written as the
// overflow marker (INT32_MIN, fixed_point.hpp) and the pass reports it (returns false).
// Activations: identity and ReLU (what mvae128 and fixture32 use; codegen refuses the others).
// No heap, no floating point.
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "maif/kernel/fixed_point.hpp"
#include "maif/kernel/layer_desc.hpp"
#include "maif/kernel/model.hpp"

namespace maif::kernel {

template <class L>
concept QuantizedDecoderLayer = DecoderLayer<L> && requires {
  { L::weight_bits } -> std::convertible_to<int>;
  { L::bias_fraction_bits } -> std::convertible_to<int>;
  { L::weight_shift[0] } -> std::convertible_to<int>;
  { L::qweight[0] } -> std::convertible_to<std::int32_t>;
  { L::qbias[0] } -> std::convertible_to<std::int32_t>;
  requires model_detail::extent_of(L::qweight) == L::desc.weight_count();
  requires model_detail::extent_of(L::qbias) == L::desc.bias_count();
  requires model_detail::extent_of(L::weight_shift) == L::desc.bias_count();
};

namespace quantized_detail {

using Wide = std::int64_t;
inline constexpr std::int32_t raw_max = std::numeric_limits<std::int32_t>::max();
inline constexpr std::int32_t marker = std::numeric_limits<std::int32_t>::min();

constexpr int ceil_log2(std::size_t n) {
  int b = 0;
  while ((std::size_t{1} << b) < n) ++b;
  return b;
}

template <class L>
struct Scales {
  static constexpr std::size_t channels = L::desc.bias_count();
  static constexpr int min_shift = [] {
    int m = L::weight_shift[0];
    for (std::size_t o = 1; o < channels; ++o) m = L::weight_shift[o] < m ? L::weight_shift[o] : m;
    return m;
  }();
  static constexpr int max_shift = [] {
    int m = L::weight_shift[0];
    for (std::size_t o = 1; o < channels; ++o) m = L::weight_shift[o] > m ? L::weight_shift[o] : m;
    return m;
  }();
  static constexpr std::size_t fan_in =
      L::desc.kind == LayerKind::fully_connected ? L::desc.in.size()
                                                 : static_cast<std::size_t>(L::desc.in.c) * L::desc.kernel * L::desc.kernel;
  static constexpr std::size_t fan_out =
      L::desc.kind == LayerKind::fully_connected ? L::desc.out.size()
                                                 : static_cast<std::size_t>(L::desc.out.c) * L::desc.kernel * L::desc.kernel;
  // |sum| < 2^(bits-1) 2^31 fan (2^spread for the VJP's alignment) + the bias, below 2^62.
  static_assert(L::weight_bits == 16 || L::weight_bits == 8, "int16 or int8 weights");
  static_assert((L::weight_bits - 1) + 31 + ceil_log2(fan_in) + 1 <= 62, "forward sum may overflow 64 bits");
  static_assert((L::weight_bits - 1) + 31 + (max_shift - min_shift) + ceil_log2(fan_out) <= 62,
                "VJP sum may overflow 64 bits: the weight shifts spread too far (codegen caps them)");
  // The VJP's per-channel alignment 2^(S - s_o).
  static constexpr std::array<Wide, channels> align = [] {
    std::array<Wide, channels> a{};
    for (std::size_t o = 0; o < channels; ++o) a[o] = Wide(1) << (max_shift - L::weight_shift[o]);
    return a;
  }();
};

// qbias[o] at the forward accumulator's scale 2^-(s_o + FI): exact when the accumulator is finer than
// the bias (the usual case), else rounded.
template <class L, int FI>
constexpr Wide aligned_bias(std::size_t o) {
  static_assert(31 + (FI + Scales<L>::max_shift - L::bias_fraction_bits) <= 61, "bias alignment may overflow");
  const int shift = FI + L::weight_shift[o] - L::bias_fraction_bits;
  return fixed_detail::round_shift(Wide(L::qbias[o]), -shift);
}

// round(acc 2^-shift) as a raw word, or the marker (ok = false) outside +-raw_max.
inline std::int32_t requantize(Wide acc, int shift, bool& ok) {
  if (shift < 0 && (acc > (Wide(raw_max) >> -shift) || acc < -(Wide(raw_max) >> -shift))) {
    ok = false;
    return marker;
  }
  const Wide r = fixed_detail::round_shift(acc, shift);
  if (r > raw_max || r < -Wide(raw_max)) {
    ok = false;
    return marker;
  }
  return static_cast<std::int32_t>(r);
}

// The marker passes through (ReLU would turn it into 0 and hide the overflow).
template <Activation A>
constexpr std::int32_t activate(std::int32_t y) {
  static_assert(A == Activation::identity || A == Activation::relu,
                "the integer decoder supports identity and ReLU layers");
  if constexpr (A == Activation::relu) {
    return y > 0 || y == marker ? y : 0;
  } else {
    return y;
  }
}

template <Activation A>
constexpr std::int32_t activation_vjp(std::int32_t y, std::int32_t dy) {
  if constexpr (A == Activation::relu) {
    return y > 0 ? dy : 0;
  } else {
    return dy;
  }
}

// Writes one input cotangent r into `slot`: as is, or, in the decoder's in-place schedule
// (quantized_decoder.hpp), times act'_Prev of the previous layer's output that the slot holds and r
// replaces. The same values as applying act'_Prev at the start of the previous layer's VJP.
template <Activation Prev>
constexpr void store_cotangent(std::int32_t& slot, std::int32_t r) {
  if constexpr (Prev == Activation::identity) {
    slot = r;
  } else {
    slot = activation_vjp<Prev>(slot, r);
  }
}

// The start of a layer's VJP: dy <- act'(y) dy in place, unless the decoder's in-place schedule
// already applied it (OwnActivation false; y is then not read).
template <class L, bool OwnActivation>
void activate_cotangent(const std::int32_t* y, std::int32_t* dy) {
  if constexpr (OwnActivation)
    for (std::size_t o = 0; o < L::desc.out.size(); ++o) dy[o] = activation_vjp<L::desc.activation>(y[o], dy[o]);
}

}  // namespace quantized_detail

// y = act(W x + b): x with FI fraction bits, y with FO. False if an output overflowed (it holds the marker).
template <QuantizedDecoderLayer L, int FI, int FO>
bool quantized_layer_forward(const std::int32_t* x, std::int32_t* y) {
  using namespace quantized_detail;
  using S = Scales<L>;
  (void)S::align;
  constexpr auto A = L::desc.activation;
  bool ok = true;
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    for (std::size_t o = 0; o < out; ++o) {
      Wide acc = aligned_bias<L, FI>(o);
      const auto* w = &L::qweight[o * in];
      for (std::size_t i = 0; i < in; ++i) acc += Wide(w[i]) * x[i];
      y[o] = activate<A>(requantize(acc, L::weight_shift[o] + FI - FO, ok));
    }
  } else {
    constexpr int ci_n = L::desc.in.c, ih = L::desc.in.h, iw = L::desc.in.w;
    constexpr int co_n = L::desc.out.c, oh = L::desc.out.h, ow = L::desc.out.w;
    constexpr int k = L::desc.kernel, s = L::desc.stride, p = L::desc.padding;
    for (int co = 0; co < co_n; ++co) {
      const Wide bias = aligned_bias<L, FI>(static_cast<std::size_t>(co));
      const int shift = L::weight_shift[co] + FI - FO;
      for (int oy = 0; oy < oh; ++oy)
        for (int ox = 0; ox < ow; ++ox) {
          // Only the taps whose scatter lands on (oy, ox): ky = (oy + p) mod s + s m, reading input row
          // iy = (oy + p - ky) / s (likewise kx); integer sums are exact, so the order is free.
          Wide acc = bias;
          for (int ky = (oy + p) % s; ky < k && oy + p - ky >= 0; ky += s) {
            const int iy = (oy + p - ky) / s;
            if (iy >= ih) continue;
            for (int kx = (ox + p) % s; kx < k && ox + p - kx >= 0; kx += s) {
              const int ix = (ox + p - kx) / s;
              if (ix >= iw) continue;
              for (int ci = 0; ci < ci_n; ++ci)
                acc += Wide(L::qweight[conv_t_weight_index(L::desc, ci, co, ky, kx)]) *
                       x[(static_cast<std::size_t>(ci) * ih + iy) * iw + ix];
            }
          }
          y[(static_cast<std::size_t>(co) * oh + oy) * ow + ox] = activate<A>(requantize(acc, shift, ok));
        }
    }
  }
  return ok;
}

// Overwrites dy with act'(y) dy and writes dx = W^T dy, all in the caller's cotangent format. False if
// an input cotangent overflowed. The decoder's in-place schedule (quantized_decoder.hpp) passes
// OwnActivation = false when dy already carries act'(y) (y is then not read), and Prev, the previous
// layer's activation, when dx is that layer's output: each dx_i is written as act'_Prev(x_i) dx_i.
template <QuantizedDecoderLayer L, Activation Prev = Activation::identity, bool OwnActivation = true>
bool quantized_layer_vjp(const std::int32_t* y, std::int32_t* dy, std::int32_t* dx) {
  using namespace quantized_detail;
  using S = Scales<L>;
  constexpr int total = S::max_shift;
  bool ok = true;
  activate_cotangent<L, OwnActivation>(y, dy);
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    for (std::size_t i = 0; i < in; ++i) {
      Wide acc = 0;
      for (std::size_t o = 0; o < out; ++o) acc += Wide(L::qweight[o * in + i]) * (Wide(dy[o]) * S::align[o]);
      store_cotangent<Prev>(dx[i], requantize(acc, total, ok));
    }
  } else {
    // dx[ci][iy][ix] = sum_{co,ky,kx} W[ci][co][ky][kx] d[co][iy*s - p + ky][ix*s - p + kx]
    constexpr int ci_n = L::desc.in.c, ih = L::desc.in.h, iw = L::desc.in.w;
    constexpr int co_n = L::desc.out.c, oh = L::desc.out.h, ow = L::desc.out.w;
    constexpr int k = L::desc.kernel, s = L::desc.stride, p = L::desc.padding;
    for (int ci = 0; ci < ci_n; ++ci)
      for (int iy = 0; iy < ih; ++iy)
        for (int ix = 0; ix < iw; ++ix) {
          Wide acc = 0;
          for (int co = 0; co < co_n; ++co) {
            const Wide align = S::align[static_cast<std::size_t>(co)];
            for (int ky = 0; ky < k; ++ky) {
              const int oy = iy * s - p + ky;
              if (oy < 0 || oy >= oh) continue;
              for (int kx = 0; kx < k; ++kx) {
                const int ox = ix * s - p + kx;
                if (ox < 0 || ox >= ow) continue;
                acc += Wide(L::qweight[conv_t_weight_index(L::desc, ci, co, ky, kx)]) *
                       (Wide(dy[(static_cast<std::size_t>(co) * oh + oy) * ow + ox]) * align);
              }
            }
          }
          store_cotangent<Prev>(dx[(static_cast<std::size_t>(ci) * ih + iy) * iw + ix], requantize(acc, total, ok));
        }
  }
  return ok;
}

}  // namespace maif::kernel
