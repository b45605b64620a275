#pragma once
// The fast path of the integer decoder layers: the same arithmetic as quantized_layers.hpp (read its
// header for the formats, the one rounding per output and the overflow marker), in loop orders a
// compiler turns into SIMD. Integer sums of exact products do not depend on their order, and every
// output is formed by the same requantize() / activate() as the reference, so the two paths agree bit
// for bit, markers and return values included (tests/maif/test_quantized_fast.cpp checks it on every
// quantised model we generate, with ordinary and overflowing inputs).
//
// What is reordered, and why:
//   FC forward       the reference's contiguous row dot products, two rows per pass over the input.
//   FC VJP           the reference reads weights with a stride of `in` (a column); here the outer loop is
//                    the output, the inner loop a contiguous weight row added into `in` 64-bit sums, and
//                    outputs whose cotangent is 0 (ReLU's dead units) are skipped. The per-channel
//                    alignment 2^(S - s_o) is folded into the row's cotangent once (exact), and rows
//                    whose aligned cotangent fits 32 bits are added two at a time.
//   conv_t forward   per output row, one 64-bit sum per output pixel, kept per output phase (ox mod s),
//                    so that each (input channel, tap) adds one contiguous input row times one weight:
//                    output ox = s ix - p + kx is phase (kx - p) mod s, slot ix + (kx - p - phase) / s.
//   conv_t VJP       per input row and output channel, the taps' contributions are summed (a stride-s
//                    read of the cotangent row), then aligned by the channel's shift and added.
// On x86-64 with AVX-512 the transposed convolutions' inner loops are quantized_avx512.hpp's (sums in
// registers, vpmuldq); elsewhere (and with MAIF_KERNEL_PORTABLE) the loops below, which compilers
// vectorise less well. No AVX-512 VNNI (vpdpwssd / vpdpbusd): those multiply 16- or 8-bit pairs, and
// the activations here are 32-bit words (Q15.16 image and joints, Q7.24 latent). Scratch lives on the stack (a few output rows of 64-bit sums:
// 1 KB for a 128-pixel row, 8 B per input of the widest FC layer). No heap, no floating point.
#include <array>
#include <cstddef>
#include <cstdint>

#include "maif/kernel/quantized_layers.hpp"

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
#define MAIF_QUANTIZED_AVX512 1
#include "maif/kernel/quantized_avx512.hpp"
#endif

namespace maif::kernel {

namespace quantized_detail {

constexpr int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// d 2^(S - s_o): output o's cotangent aligned to the layer's largest weight shift S, the factor the
// VJP multiplies row o by (exact in 64 bits: the codegen's shift-spread bound); and whether a value
// fits a 32-bit word, where the product with a weight is one 32 x 32 -> 64-bit multiply-add.
template <class L>
constexpr Wide aligned_cotangent(std::int32_t d, std::size_t o) {
  return Wide(d) * (Wide(1) << (Scales<L>::max_shift - L::weight_shift[o]));
}
constexpr bool fits_word(Wide v) { return v >= Wide(marker) && v <= Wide(raw_max); }
constexpr int positive_mod(int a, int b) { return ((a % b) + b) % b; }

// The layers quantized_avx512.hpp has inner loops for: 4x4, stride 2, padding 1, output twice the
// input, rows a multiple of 8 and at most 64 wide (its sums of a row stay in registers).
template <class L>
constexpr bool avx512_conv_t() {
#ifdef MAIF_QUANTIZED_AVX512
  constexpr auto d = L::desc;
  return d.kind == LayerKind::conv_transpose2d && d.kernel == 4 && d.stride == 2 && d.padding == 1 &&
         d.out.w == 2 * d.in.w && d.out.h == 2 * d.in.h && d.in.w % 8 == 0 && d.in.w <= 64;
#else
  return false;
#endif
}

}  // namespace quantized_detail

// Same contract as quantized_layer_forward.
template <QuantizedDecoderLayer L, int FI, int FO>
bool quantized_layer_forward_fast(const std::int32_t* x, std::int32_t* y) {
  using namespace quantized_detail;
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    // Two rows a pass over x (each input loaded once for both): on a Cortex-M 3.5 instructions a
    // product against 5; the same exact sums and the same requantize() per output.
    constexpr auto A = L::desc.activation;
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    bool ok = true;
    std::size_t o = 0;
    for (; o + 2 <= out; o += 2) {
      Wide acc0 = aligned_bias<L, FI>(o), acc1 = aligned_bias<L, FI>(o + 1);
      const auto* w0 = &L::qweight[o * in];
      const auto* w1 = w0 + in;
      for (std::size_t i = 0; i < in; ++i) {
        const Wide xi = x[i];
        acc0 += Wide(std::int32_t(w0[i])) * xi;
        acc1 += Wide(std::int32_t(w1[i])) * xi;
      }
      y[o] = activate<A>(requantize(acc0, L::weight_shift[o] + FI - FO, ok));
      y[o + 1] = activate<A>(requantize(acc1, L::weight_shift[o + 1] + FI - FO, ok));
    }
    for (; o < out; ++o) {
      Wide acc = aligned_bias<L, FI>(o);
      const auto* w = &L::qweight[o * in];
      for (std::size_t i = 0; i < in; ++i) acc += Wide(std::int32_t(w[i])) * Wide(x[i]);
      y[o] = activate<A>(requantize(acc, L::weight_shift[o] + FI - FO, ok));
    }
    return ok;
  } else {
    constexpr auto A = L::desc.activation;
    constexpr int ci_n = L::desc.in.c, ih = L::desc.in.h, iw = L::desc.in.w;
    constexpr int co_n = L::desc.out.c, oh = L::desc.out.h, ow = L::desc.out.w;
    constexpr int k = L::desc.kernel, s = L::desc.stride, p = L::desc.padding;
    constexpr int slots = (ow + s - 1) / s;  // output pixels of one phase in a row, at most
    bool ok = true;
    std::array<std::array<Wide, slots>, s> acc;
    for (int co = 0; co < co_n; ++co) {
      const Wide bias = aligned_bias<L, FI>(static_cast<std::size_t>(co));
      const int shift = L::weight_shift[co] + FI - FO;
      for (int oy = 0; oy < oh; ++oy) {
#ifdef MAIF_QUANTIZED_AVX512
        if constexpr (avx512_conv_t<L>()) {
          const auto weight = [co](int ci, int ky, int kx) {
            return static_cast<long long>(L::qweight[conv_t_weight_index(L::desc, ci, co, ky, kx)]);
          };
          quantized_avx512::conv_t_forward_row<ci_n, ih, iw>(x, bias, oy, weight, acc[0].data(), acc[1].data());
        } else
#endif
        {
        for (auto& phase : acc) phase.fill(bias);
        for (int ky = (oy + p) % s; ky < k && oy + p - ky >= 0; ky += s) {
          const int iy = (oy + p - ky) / s;
          if (iy >= ih) continue;
          for (int ci = 0; ci < ci_n; ++ci) {
            const std::int32_t* row = x + (static_cast<std::size_t>(ci) * ih + iy) * iw;
            for (int kx = 0; kx < k; ++kx) {
              const int phase = positive_mod(kx - p, s);
              const int shift_slots = (kx - p - phase) / s;          // slot = ix + shift_slots
              const int count = (ow - phase + s - 1) / s;            // slots of this phase in the row
              const int lo = shift_slots > 0 ? shift_slots : 0;
              const int hi = iw + shift_slots < count ? iw + shift_slots : count;
              const Wide w = L::qweight[conv_t_weight_index(L::desc, ci, co, ky, kx)];
              Wide* a = acc[static_cast<std::size_t>(phase)].data();
              for (int j = lo; j < hi; ++j) a[j] += w * Wide(row[j - shift_slots]);
            }
          }
        }
        }
        std::int32_t* out = y + (static_cast<std::size_t>(co) * oh + oy) * ow;
        for (int phase = 0; phase < s; ++phase) {
          const Wide* a = acc[static_cast<std::size_t>(phase)].data();
          for (int j = 0, ox = phase; ox < ow; ++j, ox += s) out[ox] = activate<A>(requantize(a[j], shift, ok));
        }
      }
    }
    return ok;
  }
}

// Same contract as quantized_layer_vjp (Prev and OwnActivation included).
template <QuantizedDecoderLayer L, Activation Prev = Activation::identity, bool OwnActivation = true>
bool quantized_layer_vjp_fast(const std::int32_t* y, std::int32_t* dy, std::int32_t* dx) {
  using namespace quantized_detail;
  using S = Scales<L>;
  constexpr int total = S::max_shift;
  bool ok = true;
  activate_cotangent<L, OwnActivation>(y, dy);
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    std::array<Wide, in> acc{};
    // Row o adds w[o][i] d_o 2^(S - s_o) to sum i. The factor t_o = d_o 2^(S - s_o) is formed once per
    // row (exact; the codegen's shift spread keeps it and the sums within 64 bits), and where it fits
    // 32 bits (the usual case: cotangents are small) two rows share one pass over the sums with 32 x 32
    // -> 64-bit products (SMLAL on a Cortex-M: 16 instructions a product with the shift in the loop, 5
    // with the rows paired). Integer sums do not depend on their order: the same bits.
    const auto wide_row = [&acc](std::size_t o, Wide t) {
      const auto* w = &L::qweight[o * in];
      for (std::size_t i = 0; i < in; ++i) acc[i] += Wide(w[i]) * t;
    };
    const auto narrow_row = [&acc](std::size_t o, std::int32_t t) {
      const auto* w = &L::qweight[o * in];
      for (std::size_t i = 0; i < in; ++i) acc[i] += Wide(std::int32_t(w[i])) * Wide(t);
    };
    const auto narrow_rows = [&acc](std::size_t o0, std::int32_t t0, std::size_t o1, std::int32_t t1) {
      const auto* w0 = &L::qweight[o0 * in];
      const auto* w1 = &L::qweight[o1 * in];
      for (std::size_t i = 0; i < in; ++i)
        acc[i] += Wide(std::int32_t(w0[i])) * Wide(t0) + Wide(std::int32_t(w1[i])) * Wide(t1);
    };
    std::size_t pending = out;  // a row whose factor fits 32 bits, waiting for a second one
    std::int32_t pending_t = 0;
    for (std::size_t o = 0; o < out; ++o) {
      if (dy[o] == 0) continue;
      const Wide t = aligned_cotangent<L>(dy[o], o);
      if (!fits_word(t)) {
        wide_row(o, t);
      } else if (pending == out) {
        pending = o;
        pending_t = std::int32_t(t);
      } else {
        narrow_rows(pending, pending_t, o, std::int32_t(t));
        pending = out;
      }
    }
    if (pending != out) narrow_row(pending, pending_t);
    for (std::size_t i = 0; i < in; ++i) store_cotangent<Prev>(dx[i], requantize(acc[i], total, ok));
  } else {
    constexpr int ci_n = L::desc.in.c, ih = L::desc.in.h, iw = L::desc.in.w;
    constexpr int co_n = L::desc.out.c, oh = L::desc.out.h, ow = L::desc.out.w;
    constexpr int k = L::desc.kernel, s = L::desc.stride, p = L::desc.padding;
    std::array<Wide, iw> acc, part;
    for (int ci = 0; ci < ci_n; ++ci)
      for (int iy = 0; iy < ih; ++iy) {
#ifdef MAIF_QUANTIZED_AVX512
        if constexpr (avx512_conv_t<L>()) {
          const auto weight = [](int i, int o, int ky, int kx) {
            return static_cast<long long>(L::qweight[conv_t_weight_index(L::desc, i, o, ky, kx)]);
          };
          const auto align = [](int o) { return total - L::weight_shift[o]; };
          quantized_avx512::conv_t_vjp_row<co_n, oh, ow, iw>(dy, ci, iy, weight, align, acc.data());
          (void)part;
        } else
#endif
        {
        acc.fill(0);
        for (int co = 0; co < co_n; ++co) {
          part.fill(0);
          for (int ky = 0; ky < k; ++ky) {
            const int oy = iy * s - p + ky;
            if (oy < 0 || oy >= oh) continue;
            const std::int32_t* row = dy + (static_cast<std::size_t>(co) * oh + oy) * ow;
            for (int kx = 0; kx < k; ++kx) {
              // ox = ix s - p + kx within [0, ow).
              const int first = floor_div(p - kx + s - 1, s);
              const int lo = first > 0 ? first : 0;
              const int last = floor_div(ow - 1 + p - kx, s);
              const int hi = last + 1 < iw ? last + 1 : iw;
              const Wide w = L::qweight[conv_t_weight_index(L::desc, ci, co, ky, kx)];
              for (int ix = lo; ix < hi; ++ix) part[static_cast<std::size_t>(ix)] += w * Wide(row[ix * s + kx - p]);
            }
          }
          const int align = total - L::weight_shift[co];
          for (int ix = 0; ix < iw; ++ix) acc[static_cast<std::size_t>(ix)] += part[static_cast<std::size_t>(ix)] << align;
        }
        }
        std::int32_t* out = dx + (static_cast<std::size_t>(ci) * ih + iy) * iw;
        for (int ix = 0; ix < iw; ++ix) store_cotangent<Prev>(out[ix], requantize(acc[static_cast<std::size_t>(ix)], total, ok));
      }
  }
  return ok;
}

}  // namespace maif::kernel
