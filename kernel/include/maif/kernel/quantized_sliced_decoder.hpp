#pragma once
// The integer decoders' time-sliced sequence, for the fixed-point MAIF's sliced visual pathway
// (maif_fixed.hpp, visual_slices > 1): quantized_decoder.hpp's forward pass, a caller's pixel stage and
// its input-VJP as resumable work units. The float sequence's frame (sliced_decoder.hpp) is reused as
// is: the stages, the units (a fully connected layer one value per unit, a transposed convolution one
// channel row), their work counts, SlicedDecoderPlan, SlicedDecoderCursor and sliced_decoder_target,
// so a slice of S does at most ceil(total / S) plus one unit's multiply-adds. The workspace is the
// unsliced passes' (QuantizedDecoderWorkspace: layer i's output in buffer i mod 2, one bit per ReLU
// output; a stage overwrites the buffer the stage two before read, so the sequence runs forward only).
//
// Each value is the unsliced reference's (quantized_layers.hpp): one 64-bit sum of exact products,
// which does not depend on the order of its terms, and the same requantize() / activate(), so a
// completed sequence gives the unsliced passes' bits, overflow markers and the overflow report
// included: `ok` is cleared when a value overflowed, when z holds the marker (checked by the first unit)
// or when the pixel stage returned the marker, as the unsliced passes report false.
// No heap, no floating point; the scratch of a unit is its sums on the stack (none: one sum at a time).
#include <cstddef>
#include <cstdint>
#include <utility>

#include "maif/kernel/quantized_decoder.hpp"
#include "maif/kernel/sliced_decoder.hpp"

namespace maif::kernel {

namespace quantized_sliced_detail {

using quantized_detail::Wide;

inline void set_bit(std::uint32_t* bits, std::size_t i, bool on) {
  const std::uint32_t mask = std::uint32_t{1} << (i % 32);
  bits[i / 32] = on ? bits[i / 32] | mask : bits[i / 32] & ~mask;
}

// Forward unit e of layer L (input FI fraction bits, output FO): one output value (fully connected) or
// one output channel row (transposed convolution, each pixel the taps that land on it); returns its work.
template <class L, int FI, int FO>
std::uint32_t forward_unit(const std::int32_t* x, std::int32_t* y, std::uint32_t e, bool& ok) {
  using namespace quantized_detail;
  constexpr auto A = L::desc.activation;
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size();
    Wide acc = aligned_bias<L, FI>(e);
    const auto* w = &L::qweight[static_cast<std::size_t>(e) * in];
    for (std::size_t i = 0; i < in; ++i) acc += Wide(w[i]) * x[i];
    y[e] = activate<A>(requantize(acc, L::weight_shift[e] + FI - FO, ok));
    return static_cast<std::uint32_t>(in);
  } else {
    using C = sliced_detail::ConvTGather<L>;
    using G = typename C::G;
    const int co = static_cast<int>(e / static_cast<std::uint32_t>(G::oh));
    const int oy = static_cast<int>(e - static_cast<std::uint32_t>(co) * G::oh);
    const auto& rows = C::forward_rows[oy];
    const Wide bias = aligned_bias<L, FI>(static_cast<std::size_t>(co));
    const int shift = L::weight_shift[co] + FI - FO;
    std::int32_t* y_row = y + (static_cast<std::size_t>(co) * G::oh + oy) * G::ow;
    constexpr std::size_t w_stride = static_cast<std::size_t>(G::co) * G::k * G::k;  // next input channel
    constexpr std::size_t x_stride = static_cast<std::size_t>(G::ih) * G::iw;
    // Output columns ox and ox + s (the same phase) read the same taps one input column apart, so a
    // pair shares each weight load: about 4 instructions a product on a Cortex-M instead of 7.
    const auto sums = [&]<int Width>(int ox, Wide* acc) {
      const auto& cols = C::forward_cols[ox];
      for (int a = 0; a < rows.count; ++a)
        for (int j = 0; j < cols.count; ++j) {
          const std::int32_t* xv = x + static_cast<std::size_t>(rows.at[a]) * G::iw + cols.at[j];
          const auto* w = &L::qweight[conv_t_weight_index(L::desc, 0, co, rows.tap[a], cols.tap[j])];
          for (int ci = 0; ci < G::ci; ++ci) {
            const Wide wv = Wide(std::int32_t(w[static_cast<std::size_t>(ci) * w_stride]));
            const std::int32_t* xc = xv + static_cast<std::size_t>(ci) * x_stride;
            acc[0] += wv * Wide(xc[0]);
            if constexpr (Width == 2) acc[1] += wv * Wide(xc[1]);
          }
        }
    };
    for (int px = 0; px < G::s; ++px)
      for (int ox = px; ox < G::ow;) {
        Wide acc[2] = {bias, bias};
        if (C::forward_pair[static_cast<std::size_t>(ox)]) {
          sums.template operator()<2>(ox, acc);
          y_row[ox] = activate<A>(requantize(acc[0], shift, ok));
          y_row[ox + G::s] = activate<A>(requantize(acc[1], shift, ok));
          ox += 2 * G::s;
        } else {
          sums.template operator()<1>(ox, acc);
          y_row[ox] = activate<A>(requantize(acc[0], shift, ok));
          ox += G::s;
        }
      }
    return static_cast<std::uint32_t>(G::ci * rows.count * C::tap_sum(C::forward_cols));
  }
}

// VJP unit e of layer L: input cotangents sum_o q_oi d_o 2^(S - s_o), rounded once, into dx, one value
// (fully connected) or one input channel row (transposed convolution), each mapped through post(index,
// value) (the previous layer's act' from its bits, or nothing); returns its work. d carries act' of L.
template <class L, class Post>
std::uint32_t vjp_unit(const std::int32_t* d, std::int32_t* dx, std::uint32_t e, bool& ok, Post&& post, bool aligned) {
  using namespace quantized_detail;
  using S = Scales<L>;
  constexpr int total = S::max_shift;
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    // aligned: d holds d_o 2^(S - s_o) (align_fc_cotangents), so each term is one 32 x 32 -> 64-bit
    // multiply-add (SMLAL on a Cortex-M); otherwise each product is aligned by a shift (exact). Dead
    // outputs (a cotangent of 0, ReLU's) are skipped.
    Wide acc = 0;
    const auto* w = &L::qweight[e];
    if (aligned) {
      for (std::size_t o = 0; o < out; ++o, w += in)
        if (const std::int32_t t = d[o]; t != 0) acc += Wide(std::int32_t(*w)) * Wide(t);
    } else {
      for (std::size_t o = 0; o < out; ++o, w += in)
        if (d[o] != 0) acc += (Wide(*w) * d[o]) << (total - L::weight_shift[o]);
    }
    dx[e] = post(std::size_t{e}, requantize(acc, total, ok));
    return static_cast<std::uint32_t>(out);
  } else {
    (void)aligned;  // a fully connected layer's option
    using C = sliced_detail::ConvTGather<L>;
    using G = typename C::G;
    const int ci = static_cast<int>(e / static_cast<std::uint32_t>(G::ih));
    const int iy = static_cast<int>(e - static_cast<std::uint32_t>(ci) * G::ih);
    const auto& rows = C::vjp_rows[iy];
    const std::size_t row_start = (static_cast<std::size_t>(ci) * G::ih + iy) * G::iw;
    // Interior columns (C::vjp_lo <= ix < C::vjp_hi) meet every kx, at output columns s ix - p + kx: a
    // fixed, unrolled pattern of contiguous weights and cotangents, computed two columns at a time (ix
    // and ix + 1 meet the same taps s output columns apart, so the pair shares each weight load); a
    // border column walks its tap list alone (on a Cortex-M, 2.5 instructions a product against 8).
    const auto sums = [&]<bool Interior>(int ix, Wide* acc) {
      const auto& cols = C::vjp_cols[ix];
      for (int co = 0; co < G::co; ++co) {
        // The channel's terms summed first, then aligned once by its shift 2^(S - s_co) (exact).
        Wide part[2] = {0, 0};
        for (int a = 0; a < rows.count; ++a) {
          const std::int32_t* d_row = d + (static_cast<std::size_t>(co) * G::oh + rows.at[a]) * G::ow;
          const auto* w = &L::qweight[conv_t_weight_index(L::desc, ci, co, rows.tap[a], 0)];
          if constexpr (Interior) {
            const std::int32_t* dv = d_row + (ix * G::s - G::p);
            [&]<int... K>(std::integer_sequence<int, K...>) {
              ((part[0] += Wide(std::int32_t(w[K])) * Wide(dv[K])), ...);
              ((part[1] += Wide(std::int32_t(w[K])) * Wide(dv[K + G::s])), ...);
            }(std::make_integer_sequence<int, G::k>{});
          } else {
            for (int j = 0; j < cols.count; ++j) part[0] += Wide(std::int32_t(w[cols.tap[j]])) * Wide(d_row[cols.at[j]]);
          }
        }
        const int align = total - L::weight_shift[co];
        acc[0] += part[0] << align;
        if constexpr (Interior) acc[1] += part[1] << align;
      }
    };
    for (int ix = 0; ix < G::iw;) {
      Wide acc[2] = {0, 0};
      const std::size_t at = row_start + static_cast<std::size_t>(ix);
      if (!(ix >= C::vjp_lo && ix + 1 < C::vjp_hi)) {  // a border column, alone
        sums.template operator()<false>(ix, acc);
        dx[at] = post(at, requantize(acc[0], total, ok));
        ix += 1;
        continue;
      }
      sums.template operator()<true>(ix, acc);  // ix and ix + 1, both interior
      dx[at] = post(at, requantize(acc[0], total, ok));
      dx[at + 1] = post(at + 1, requantize(acc[1], total, ok));
      ix += 2;
    }
    return static_cast<std::uint32_t>(G::co * rows.count * C::tap_sum(C::vjp_cols));
  }
}

// Before the first unit of a fully connected layer's VJP stage: d_o 2^(S - s_o) written over every
// cotangent d_o when all of them fit 32 bits (true returned), else d left as it is (false). The stage
// is the last reader of d (the schedule's buffer reuse), and the sums are the same exact integers.
template <class L>
bool align_fc_cotangents(std::int32_t* d) {
  using quantized_detail::aligned_cotangent;
  constexpr std::size_t out = L::desc.out.size();
  for (std::size_t o = 0; o < out; ++o)
    if (!quantized_detail::fits_word(aligned_cotangent<L>(d[o], o))) return false;
  for (std::size_t o = 0; o < out; ++o) d[o] = std::int32_t(aligned_cotangent<L>(d[o], o));
  return true;
}

}  // namespace quantized_sliced_detail

// Runs units from `cursor` until cursor.work_done >= target, or to the end when `to_end`, as
// run_sliced_decoder (sliced_decoder.hpp; both on its run_sliced_stages). z: the decoder input (raw words, FZ fraction bits; every
// layer output has FA); dz: where layer 0's input cotangents go (the cotangent format of the pixel
// stage); pixel(std::size_t p, std::int32_t g_p) -> std::int32_t: the cotangent dL/dg_p (raw word) for
// output g_p, called once per pixel in ascending p. ok: cleared on an overflow (header comment).
// Returns true when the sequence is complete.
template <int FZ, int FA, class Layers, std::uint32_t PixelWork, class PixelStage>
bool run_quantized_sliced_decoder(SlicedDecoderCursor& cursor, std::uint32_t target, bool to_end, const std::int32_t* z,
                                  QuantizedDecoderWorkspace<Layers>& ws, std::int32_t* dz, bool& ok, PixelStage&& pixel) {
  using Shape = DecoderShape<Layers>;
  using Schedule = QuantizedDecoderSchedule<Layers>;
  const auto forward = [&]<std::size_t I>(std::uint32_t e) {
    using Layer = typename Shape::template layer<I>;
    if (I == 0 && e == 0) ok = quantized_detail::none_is_marker(z, Shape::input_size) && ok;
    const std::int32_t* x = I == 0 ? z : ws.buffer(Schedule::buffer_of(I + 1));  // (I - 1) mod 2
    std::int32_t* y = ws.buffer(Schedule::buffer_of(I));
    constexpr std::size_t unit_values =
        Layer::desc.kind == LayerKind::fully_connected ? 1 : static_cast<std::size_t>(Layer::desc.out.w);
    const std::uint32_t work = quantized_sliced_detail::forward_unit<Layer, I == 0 ? FZ : FA, FA>(x, y, e, ok);
    if constexpr (Schedule::template relu<I>) {
      std::uint32_t* bits = ws.relu_bits.data() + Schedule::bits_offset[I];
      for (std::size_t v = e * unit_values; v < (e + 1) * unit_values; ++v) quantized_sliced_detail::set_bit(bits, v, y[v] > 0);
    }
    return work;
  };
  const auto pixel_unit = [&](std::uint32_t p) {
    constexpr std::size_t last = Shape::count - 1;
    std::int32_t* d = ws.output_cotangent();  // == output(): pixel p's cotangent replaces g_p once read
    const std::int32_t c = pixel(std::size_t{p}, d[p]);
    ok = ok && c != quantized_detail::marker;
    if constexpr (Schedule::template relu<last>) {
      d[p] = quantized_detail::bit(ws.relu_bits.data() + Schedule::bits_offset[last], p) ? c : 0;
    } else {
      d[p] = c;
    }
  };
  const auto vjp = [&]<std::size_t I>(std::uint32_t e) {
    using Layer = typename Shape::template layer<I>;
    std::int32_t* d = ws.buffer(Schedule::buffer_of(I));
    std::int32_t* dx = I == 0 ? dz : ws.buffer(Schedule::buffer_of(I > 0 ? I - 1 : 0));
    const auto post = [&ws](std::size_t index, std::int32_t r) {
      if constexpr (I > 0 && Schedule::template relu<(I > 0 ? I - 1 : 0)>) {
        return quantized_detail::bit(ws.relu_bits.data() + Schedule::bits_offset[I - 1], index) ? r : 0;
      } else {
        (void)ws;
        (void)index;
        return r;
      }
    };
    if constexpr (Layer::desc.kind == LayerKind::fully_connected) {
      if (e == 0) ws.fc_cotangents_aligned = quantized_sliced_detail::align_fc_cotangents<Layer>(d) ? 1u : 0u;
    }
    return quantized_sliced_detail::vjp_unit<Layer>(d, dx, e, ok, post, ws.fc_cotangents_aligned != 0);
  };
  return run_sliced_stages<Layers, PixelWork>(cursor, target, to_end, forward, pixel_unit, vjp);
}

}  // namespace maif::kernel
