#pragma once
// One decoder's forward pass, a caller's per-pixel stage and the decoder's input-VJP as one resumable
// sequence of small work units, so that a pass that does not fit one control period can be spread over
// several (MAIF's time-sliced visual pathway: maif.hpp, MaifParameters::visual_slices).
//
// The sequence, in stages:
//   0 .. L-1     forward of layer l, bias and activation included: a fully connected layer one output
//                value (a dot product) per unit, a transposed convolution one output channel row per
//                unit (each pixel the gather of the kernel taps that land on it)
//   L            the pixel stage, one pixel per unit: pixel(p, g_p) returns dL/dg_p; the last layer's
//                activation derivative is applied to it
//   L+1 .. 2L    input-VJP of layer L-1 down to 0, the previous layer's activation derivative applied:
//                a fully connected layer one input cotangent per unit (the gather of the weights that
//                connect it to the outputs), a transposed convolution one input channel row per unit;
//                layer 0's go to dz
// A unit's work is the multiply-adds it performs (for a transposed convolution, taps outside the input
// or output are not counted); a pixel unit counts PixelWork.
// run_sliced_decoder() runs units in order until the cumulative work reaches a target, so that slice k
// of S, run with target sliced_decoder_target(k, S), performs at most ceil(total / S) plus one unit's
// work (the units cannot be split) and slice S - 1 finishes the sequence.
//
// The arithmetic is the reference path's (decoder_layers.hpp): every output value and every input
// cotangent is summed in the reference loops' order, so a completed sequence gives the same bits as
// decoder_forward / decoder_vjp<DecoderPath::reference> with the same cotangent (in a build without
// floating-point contraction, which may fuse the two loops' products differently). Against the fast
// path it agrees to rounding. The transposed convolutions' weights are read from the fast path's packed
// array (ConvTGather::packed_tap), so that a fast-path build links one copy of them; a fully connected
// layer with int16 rows (int16_rows.hpp) is read from those, as the fast path reads it, and so computes
// the dequantised rows' layer (the forward adds the bias after the scaled dot product, not before: the
// reference's bits only up to that order and the rows' rounding). Why not the fast
// path's shifted GEMMs: their blocks are whole phases
// over all output channels (one block of mvae128's third layer is ~1 M multiply-adds, more than one
// period's budget), while a unit here is at most one row (mvae128: at most 4,032 multiply-adds). Within
// a row the interior columns run a fixed tap pattern without bounds checks, the border columns their
// tap lists (ConvTGather).
//
// State: a SlicedDecoderCursor (where the sequence is and the work done so far; a few words, the
// caller keeps it with its other state) and the DecoderWorkspace (its two ping-pong buffers, the
// output and the kept ReLU bits, decoder.hpp: the same schedule as the unsliced passes). The input z
// is read during stage 0 only. A stage overwrites the buffer that the stage two before it read, so
// the sequence runs forward only: the caller keeps the cursor of every run (re-running units from an
// older cursor of another stage would read overwritten values; MAIF keeps the cursor on a fault step
// too). No heap; 32-bit counters (the total work must be < 2^32, checked at compile time).
#include <array>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <utility>

#include "maif/kernel/decoder.hpp"
#include "maif/kernel/decoder_layers.hpp"
#include "maif/kernel/layer_desc.hpp"

namespace maif::kernel {

struct SlicedDecoderCursor {
  std::uint32_t stage = 0;      // 0 .. 2L; 2L + 1 = done
  std::uint32_t element = 0;    // next unit of the stage
  std::uint32_t work_done = 0;  // work of the units run so far
};

namespace sliced_detail {

// The kernel taps that connect one output row (or column) to the input, or one input row (column) to
// the output, of a transposed convolution, in ascending tap order (the reference loops' order).
template <int Max>
struct TapList {
  int count = 0;
  std::array<int, Max> tap{}, at{};  // kernel index ky, and the input (forward) or output (VJP) row
};

template <class L>
struct ConvTGather {
  using G = decoder_detail::ConvT<L>;
  static constexpr int forward_max = (G::k + G::s - 1) / G::s;
  // The units read the fast path's packed weights (layer_desc.hpp), the model's one copy in a fast-path
  // build: W[ci][co][ky][kx] is forward_weights[pair(co, ci) + packed_tap[ky][kx]] (the tap's phase and
  // slot, found by inverting conv_t_slot_tap, the packing's own definition). The values are the same,
  // so the sums are.
  static constexpr std::size_t slots = static_cast<std::size_t>(conv_t_slots(L::desc));
  static constexpr std::size_t pair(int co, int ci) { return (static_cast<std::size_t>(co) * G::ci + ci) * slots; }
  static constexpr std::array<std::array<std::size_t, G::k>, G::k> packed_tap = [] {
    std::array<std::array<std::size_t, G::k>, G::k> table{};
    for (int f = 0; f < conv_t_phase_count(L::desc); ++f)
      for (int t = 0; t < conv_t_slots(L::desc); ++t) {
        const ConvTTap tap = conv_t_slot_tap(L::desc, f, t);
        if (tap.ky >= 0)
          table[tap.ky][tap.kx] = static_cast<std::size_t>(f) * G::co * G::ci * slots + static_cast<std::size_t>(t);
      }
    return table;
  }();
  static_assert([] {  // every tap (ky, kx) has exactly one slot in exactly one phase
    std::array<std::array<int, G::k>, G::k> count{};
    for (int f = 0; f < conv_t_phase_count(L::desc); ++f)
      for (int t = 0; t < conv_t_slots(L::desc); ++t) {
        const ConvTTap tap = conv_t_slot_tap(L::desc, f, t);
        if (tap.ky >= 0) ++count[tap.ky][tap.kx];
      }
    for (const auto& row : count)
      for (int c : row)
        if (c != 1) return false;
    return true;
  }(), "packed tap table");
  // Forward: output row o reads input row i via tap t when o + p - t = s i, 0 <= i < in_extent.
  template <int OutExtent, int InExtent>
  static constexpr std::array<TapList<forward_max>, OutExtent> forward_taps() {
    std::array<TapList<forward_max>, OutExtent> out{};
    for (int o = 0; o < OutExtent; ++o)
      for (int t = 0; t < G::k; ++t) {
        const int shifted = o + G::p - t;
        if (shifted < 0 || shifted % G::s != 0 || shifted / G::s >= InExtent) continue;
        TapList<forward_max>& l = out[o];
        l.tap[l.count] = t;
        l.at[l.count] = shifted / G::s;
        ++l.count;
      }
    return out;
  }
  // VJP: input row i meets output row o = s i - p + t via tap t, 0 <= o < out_extent.
  template <int InExtent, int OutExtent>
  static constexpr std::array<TapList<G::k>, InExtent> vjp_taps() {
    std::array<TapList<G::k>, InExtent> out{};
    for (int i = 0; i < InExtent; ++i)
      for (int t = 0; t < G::k; ++t) {
        const int o = i * G::s - G::p + t;
        if (o < 0 || o >= OutExtent) continue;
        TapList<G::k>& l = out[i];
        l.tap[l.count] = t;
        l.at[l.count] = o;
        ++l.count;
      }
    return out;
  }
  static constexpr auto forward_rows = forward_taps<G::oh, G::ih>();
  static constexpr auto forward_cols = forward_taps<G::ow, G::iw>();
  static constexpr auto vjp_rows = vjp_taps<G::ih, G::oh>();
  static constexpr auto vjp_cols = vjp_taps<G::iw, G::ow>();
  // Output columns ox and ox + s (one phase) whose tap lists are the same taps one input column apart:
  // the integer forward units compute such a pair in one pass, sharing the weight loads.
  static constexpr auto forward_pair = [] {
    std::array<bool, G::ow> out{};
    for (int ox = 0; ox + G::s < G::ow; ++ox) {
      const auto& a = forward_cols[static_cast<std::size_t>(ox)];
      const auto& b = forward_cols[static_cast<std::size_t>(ox + G::s)];
      bool same = a.count == b.count;
      for (int j = 0; same && j < a.count; ++j) same = a.tap[j] == b.tap[j] && b.at[j] == a.at[j] + 1;
      out[static_cast<std::size_t>(ox)] = same;
    }
    return out;
  }();
  template <class List, std::size_t Count>
  static constexpr int tap_sum(const std::array<List, Count>& lists) {
    int n = 0;
    for (const List& l : lists) n += l.count;
    return n;
  }
  template <class List, std::size_t Count>
  static constexpr int tap_max(const std::array<List, Count>& lists) {
    int n = 0;
    for (const List& l : lists) n = l.count > n ? l.count : n;
    return n;
  }
  // Every (output pixel, input pixel) pair is one multiply-add per channel pair, in either direction.
  static constexpr std::uint64_t work = static_cast<std::uint64_t>(G::ci) * G::co * tap_sum(forward_rows) *
                                        static_cast<std::uint64_t>(tap_sum(forward_cols));
  static_assert(work == static_cast<std::uint64_t>(G::ci) * G::co * tap_sum(vjp_rows) *
                            static_cast<std::uint64_t>(tap_sum(vjp_cols)),
                "the forward and the VJP see the same tap pairs");

  // A row unit's columns, split so that the inner loops have no bounds checks: the interior columns
  // (every tap of their column phase inside the input / output) run a fixed tap pattern; the few
  // border columns run their tap lists.
  //   forward  output column ox = s b + px reads input column b + off[j] through tap kx[j], j ascending
  //            (ascending kx: the reference order), for b in [b_lo, b_hi)
  //   VJP      input column ix meets output column s ix - p + kx for every kx, for ix in [vjp_lo, vjp_hi)
  struct ForwardPhase {
    int px = 0, taps = 0, b_lo = 0, b_hi = 0;
    std::array<int, forward_max> kx{}, off{};
  };
  static constexpr std::array<ForwardPhase, G::s> forward_phases = [] {
    std::array<ForwardPhase, G::s> out{};
    for (int px = 0; px < G::s; ++px) {
      ForwardPhase& f = out[px];
      f.px = px;
      for (int kx = 0; kx < G::k; ++kx) {
        if ((px + G::p - kx) % G::s != 0) continue;
        f.kx[f.taps] = kx;
        f.off[f.taps] = (px + G::p - kx) / G::s;  // exact: px + p - kx is a multiple of s
        ++f.taps;
      }
      const int cols = (G::ow - px + G::s - 1) / G::s;
      int lo = 0, hi = cols;
      for (int j = 0; j < f.taps; ++j) {
        lo = -f.off[j] > lo ? -f.off[j] : lo;
        hi = G::iw - f.off[j] < hi ? G::iw - f.off[j] : hi;
      }
      f.b_lo = lo < hi ? lo : 0;
      f.b_hi = lo < hi ? hi : 0;
    }
    return out;
  }();
  static constexpr bool forward_interior(int ox) {
    const ForwardPhase& f = forward_phases[ox % G::s];
    const int b = ox / G::s;
    return b >= f.b_lo && b < f.b_hi;
  }
  static constexpr int vjp_lo = [] {
    int i = 0;
    while (i < G::iw && i * G::s - G::p < 0) ++i;
    return i;
  }();
  static constexpr int vjp_hi = [] {
    int i = G::iw;
    while (i > vjp_lo && (i - 1) * G::s - G::p + G::k > G::ow) --i;
    return i;
  }();
  // Border columns, ascending: forward output columns outside every phase's interior; VJP input columns
  // outside [vjp_lo, vjp_hi).
  template <bool Forward>
  static constexpr auto border_columns() {
    constexpr int extent = Forward ? G::ow : G::iw;
    std::array<int, extent + 1> out{};  // out[extent]: the count
    for (int c = 0; c < extent; ++c) {
      const bool interior = Forward ? forward_interior(c) : (c >= vjp_lo && c < vjp_hi);
      if (!interior) out[out[extent]++] = c;
    }
    return out;
  }
  static constexpr auto forward_border = border_columns<true>();
  static constexpr auto vjp_border = border_columns<false>();
  static_assert([] {  // the interior columns use every tap their list has
    for (int ox = 0; ox < G::ow; ++ox)
      if (forward_interior(ox) && forward_cols[ox].count != forward_phases[ox % G::s].taps) return false;
    for (int ix = vjp_lo; ix < vjp_hi; ++ix)
      if (vjp_cols[ix].count != G::k) return false;
    return true;
  }(), "interior columns");
};

template <class L>
constexpr std::uint64_t layer_work() {
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    return static_cast<std::uint64_t>(L::desc.in.size()) * L::desc.out.size();
  } else {
    return ConvTGather<L>::work;
  }
}

// Units per stage: a fully connected layer's outputs (forward) or inputs (VJP) one value at a time; a
// transposed convolution's one channel row at a time (out.c x out.h forward, in.c x in.h VJP).
template <class L>
constexpr std::uint32_t forward_units() {
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    return static_cast<std::uint32_t>(L::desc.out.size());
  } else {
    return static_cast<std::uint32_t>(L::desc.out.c * L::desc.out.h);
  }
}
template <class L>
constexpr std::uint32_t vjp_units() {
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    return static_cast<std::uint32_t>(L::desc.in.size());
  } else {
    return static_cast<std::uint32_t>(L::desc.in.c * L::desc.in.h);
  }
}

// The largest single unit of layer L, forward or VJP.
template <class L>
constexpr std::uint32_t layer_max_unit() {
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    const std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    return static_cast<std::uint32_t>(in > out ? in : out);
  } else {
    using C = ConvTGather<L>;
    const int forward = C::G::ci * C::tap_max(C::forward_rows) * C::tap_sum(C::forward_cols);
    const int vjp = C::G::co * C::tap_max(C::vjp_rows) * C::tap_sum(C::vjp_cols);
    return static_cast<std::uint32_t>(forward > vjp ? forward : vjp);
  }
}

// Forward unit e of layer L from input x (one output value, or one output channel row); returns its work.
// Each output value is summed as the reference loop sums it: bias, then ci, ky, kx ascending.
template <class T, class L>
std::uint32_t forward_unit(const T* x, T* y, std::uint32_t e) {
  constexpr auto A = L::desc.activation;
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size();
    const auto* w = fast_fc_weights<L>() + static_cast<std::size_t>(e) * in;
    if constexpr (Int16RowLayer<L>) {
      // Int16 rows (int16_rows.hpp): the dot product from 0, scaled (exactly), then the bias.
      T acc = T(0);
      for (std::size_t i = 0; i < in; ++i) acc += T(w[i]) * x[i];
      y[e] = decoder_detail::activate<A>(scale_fc_row<T, L>(acc, e) + T(L::bias[e]));
    } else {
      T acc = T(L::bias[e]);
      for (std::size_t i = 0; i < in; ++i) acc += T(w[i]) * x[i];
      y[e] = decoder_detail::activate<A>(acc);
    }
    return static_cast<std::uint32_t>(in);
  } else {
    using C = ConvTGather<L>;
    using G = typename C::G;
    const int co = static_cast<int>(e / static_cast<std::uint32_t>(G::oh));
    const int oy = static_cast<int>(e - static_cast<std::uint32_t>(co) * G::oh);
    const auto& rows = C::forward_rows[oy];
    T* y_row = y + (static_cast<std::size_t>(co) * G::oh + oy) * G::ow;
    const T bias = T(L::bias[co]);
    for (int ox = 0; ox < G::ow; ++ox) y_row[ox] = bias;
    for (int ci = 0; ci < G::ci; ++ci)
      for (int a = 0; a < rows.count; ++a) {
        const T* x_row = x + (static_cast<std::size_t>(ci) * G::ih + rows.at[a]) * G::iw;
        const float* w = std::data(L::forward_weights) + C::pair(co, ci);
        const auto& tap = C::packed_tap[rows.tap[a]];  // W(ky, kx) = w[tap[kx]]
        // Each phase's taps unrolled at compile time, their weights held in locals (y_row may alias the
        // weights as far as the compiler knows, so it would reload them after every store).
        [&]<std::size_t... P>(std::index_sequence<P...>) {
          (
              [&] {
                constexpr auto& f = C::forward_phases[P];
                [&]<std::size_t... J>(std::index_sequence<J...>) {
                  const T wv[] = {T(w[tap[f.kx[J]]])..., T(0)};
                  for (int b = f.b_lo; b < f.b_hi; ++b) {
                    T acc = y_row[G::s * b + f.px];
                    ((acc += wv[J] * x_row[b + f.off[J]]), ...);
                    y_row[G::s * b + f.px] = acc;
                  }
                }(std::make_index_sequence<static_cast<std::size_t>(f.taps)>{});
              }(),
              ...);
        }(std::make_index_sequence<static_cast<std::size_t>(G::s)>{});
        for (int n = 0; n < C::forward_border[G::ow]; ++n) {
          const int ox = C::forward_border[n];
          const auto& cols = C::forward_cols[ox];
          T acc = y_row[ox];
          for (int j = 0; j < cols.count; ++j) acc += T(w[tap[cols.tap[j]]]) * x_row[cols.at[j]];
          y_row[ox] = acc;
        }
      }
    for (int ox = 0; ox < G::ow; ++ox) y_row[ox] = decoder_detail::activate<A>(y_row[ox]);
    return static_cast<std::uint32_t>(G::ci * rows.count * C::tap_sum(C::forward_cols));
  }
}

// VJP unit e of layer L: input cotangents sum_o W[o][i] d[o] (d: the layer's output cotangent, its
// activation derivative applied, and for int16 rows its row scales) into dx, one value (fully connected) or one input channel row
// (transposed convolution, each value summed as the reference loop sums it: co, ky, kx ascending), each
// then mapped through post(index, value) (the previous layer's activation derivative, or nothing);
// returns its work.
template <class T, class L, class Post>
std::uint32_t vjp_unit(const T* d, T* dx, std::uint32_t e, Post&& post) {
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    // With int16 rows d arrives scaled by the row scales (d[o] row_scale[o], exact: a power of two;
    // run_sliced_decoder's stage before applies them once per value, not once per multiply-add), and
    // q (d row_scale) is (q row_scale) d: the dequantised layer's products.
    const auto* w = fast_fc_weights<L>();
    T acc = T(0);
    for (std::size_t o = 0; o < out; ++o) acc += T(w[o * in + e]) * d[o];
    dx[e] = post(std::size_t{e}, acc);
    return static_cast<std::uint32_t>(out);
  } else {
    using C = ConvTGather<L>;
    using G = typename C::G;
    const int ci = static_cast<int>(e / static_cast<std::uint32_t>(G::ih));
    const int iy = static_cast<int>(e - static_cast<std::uint32_t>(ci) * G::ih);
    const auto& rows = C::vjp_rows[iy];
    const std::size_t row_start = (static_cast<std::size_t>(ci) * G::ih + iy) * G::iw;
    T* dx_row = dx + row_start;
    for (int ix = 0; ix < G::iw; ++ix) dx_row[ix] = T(0);
    for (int co = 0; co < G::co; ++co)
      for (int a = 0; a < rows.count; ++a) {
        const T* d_row = d + (static_cast<std::size_t>(co) * G::oh + rows.at[a]) * G::ow;
        const float* w = std::data(L::forward_weights) + C::pair(co, ci);
        const auto& tap = C::packed_tap[rows.tap[a]];  // W(ky, kx) = w[tap[kx]]
        [&]<std::size_t... K>(std::index_sequence<K...>) {  // the k taps unrolled, weights in locals
          const T wv[] = {T(w[tap[K]])...};
          for (int ix = C::vjp_lo; ix < C::vjp_hi; ++ix) {
            const T* src = d_row + (ix * G::s - G::p);
            T acc = dx_row[ix];
            ((acc += wv[K] * src[K]), ...);
            dx_row[ix] = acc;
          }
        }(std::make_index_sequence<static_cast<std::size_t>(G::k)>{});
        for (int n = 0; n < C::vjp_border[G::iw]; ++n) {
          const int ix = C::vjp_border[n];
          const auto& cols = C::vjp_cols[ix];
          T acc = dx_row[ix];
          for (int j = 0; j < cols.count; ++j) acc += T(w[tap[cols.tap[j]]]) * d_row[cols.at[j]];
          dx_row[ix] = acc;
        }
      }
    for (int ix = 0; ix < G::iw; ++ix) dx_row[ix] = post(row_start + static_cast<std::size_t>(ix), dx_row[ix]);
    return static_cast<std::uint32_t>(G::co * rows.count * C::tap_sum(C::vjp_cols));
  }
}

}  // namespace sliced_detail

// The sequence's shape and work for decoder Layers, a pixel unit weighing PixelWork.
template <class Layers, std::uint32_t PixelWork>
struct SlicedDecoderPlan {
  using Shape = DecoderShape<Layers>;
  static constexpr std::uint32_t layer_count = static_cast<std::uint32_t>(Shape::count);
  static constexpr std::uint32_t pixel_stage = layer_count;
  static constexpr std::uint32_t done_stage = 2 * layer_count + 1;

  static constexpr std::uint64_t total_work_64 = [] {
    std::uint64_t w = static_cast<std::uint64_t>(PixelWork) * Shape::output_size;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((w += 2 * sliced_detail::layer_work<typename Shape::template layer<I>>()), ...);
    }(std::make_index_sequence<Shape::count>{});
    return w;
  }();
  static_assert(total_work_64 < (std::uint64_t(1) << 32), "the sliced sequence's work must fit 32 bits");
  // Work of the whole sequence: forward + VJP multiply-adds of every layer + PixelWork per pixel.
  static constexpr std::uint32_t total_work = static_cast<std::uint32_t>(total_work_64);
  // The largest unit (what one slice may overrun its share by).
  static constexpr std::uint32_t max_unit_work = [] {
    std::uint32_t m = PixelWork;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      ((m = sliced_detail::layer_max_unit<typename Shape::template layer<I>>() > m
                ? sliced_detail::layer_max_unit<typename Shape::template layer<I>>()
                : m),
       ...);
    }(std::make_index_sequence<Shape::count>{});
    return m;
  }();
};

// Cumulative work target of slice k of S (0 <= k < S): total / S per slice, the remainder spread one
// unit over the first slices; slice S - 1's target is the total. 32-bit arithmetic only.
constexpr std::uint32_t sliced_decoder_target(std::uint32_t total, std::uint32_t slice, std::uint32_t slices) {
  const std::uint32_t share = total / slices, rest = total % slices;
  const std::uint32_t k = slice + 1;
  return k * share + (k < rest ? k : rest);
}

// The sequence's control flow, shared by the float sequence (run_sliced_decoder below) and the integer
// one (quantized_sliced_decoder.hpp): runs units from `cursor` until cursor.work_done >= target, or to
// the end of the sequence when `to_end`, stage after stage, each unit through its stage's callback:
//   forward.template operator()<I>(e) -> work   unit e of layer I's forward pass
//   pixel(p)                                     pixel unit p (counts PixelWork)
//   vjp.template operator()<I>(e) -> work        unit e of layer I's input-VJP (layers L-1 down to 0)
// Returns true when the sequence is complete.
template <class Layers, std::uint32_t PixelWork, class Forward, class Pixel, class Vjp>
bool run_sliced_stages(SlicedDecoderCursor& cursor, std::uint32_t target, bool to_end, Forward&& forward, Pixel&& pixel,
                       Vjp&& vjp) {
  using Plan = SlicedDecoderPlan<Layers, PixelWork>;
  using Shape = typename Plan::Shape;
  constexpr std::uint32_t L = Plan::layer_count;
  const auto more = [&] { return to_end || cursor.work_done < target; };
  // The units of the current stage (n of them) while work is owed, then on to the next stage when done.
  const auto run_stage = [&](std::uint32_t n, auto&& unit) {
    while (cursor.element < n && more()) cursor.work_done += unit(cursor.element++);
    if (cursor.element == n) {
      ++cursor.stage;
      cursor.element = 0;
    }
  };
  while (cursor.stage < Plan::done_stage && more()) {
    const std::uint32_t stage = cursor.stage;
    if (stage < L) {
      [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((stage == I ? run_stage(sliced_detail::forward_units<typename Shape::template layer<I>>(),
                                 [&](std::uint32_t e) { return forward.template operator()<I>(e); })
                     : void()),
         ...);
      }(std::make_index_sequence<Shape::count>{});
    } else if (stage == L) {
      run_stage(static_cast<std::uint32_t>(Shape::output_size), [&](std::uint32_t p) {
        pixel(p);
        return PixelWork;
      });
    } else {
      const std::uint32_t m = stage - L - 1;  // VJP of layer L - 1 - m
      [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((m == L - 1 - I ? run_stage(sliced_detail::vjp_units<typename Shape::template layer<I>>(),
                                     [&](std::uint32_t e) { return vjp.template operator()<I>(e); })
                         : void()),
         ...);
      }(std::make_index_sequence<Shape::count>{});
    }
  }
  return cursor.stage >= Plan::done_stage;
}

// Runs units from `cursor` until cursor.work_done >= target, or to the end of the sequence when
// `to_end`. z: the decoder input (Shape::input_size values); dz: where layer 0's input cotangents go;
// pixel(std::size_t p, T g_p) -> T: the pixel stage's dL/dg_p for output value g_p (called once per
// pixel per run of its unit, in ascending p). Returns true when the sequence is complete.
template <class T, class Layers, std::uint32_t PixelWork, class PixelStage>
bool run_sliced_decoder(SlicedDecoderCursor& cursor, std::uint32_t target, bool to_end, const T* z,
                        DecoderWorkspace<T, Layers>& ws, T* dz, PixelStage&& pixel) {
  using Shape = DecoderShape<Layers>;
  using Schedule = DecoderSchedule<Layers>;
  const auto forward = [&]<std::size_t I>(std::uint32_t e) {
    using Layer = typename Shape::template layer<I>;
    T* y = ws.template layer_output<I>();
    // A unit's values: one (fully connected) or one output row (transposed convolution).
    constexpr std::size_t unit_values =
        Layer::desc.kind == LayerKind::fully_connected ? 1 : static_cast<std::size_t>(Layer::desc.out.w);
    const std::uint32_t work = sliced_detail::forward_unit<T, Layer>(ws.template layer_input<I>(z), y, e);
    decoder_detail::keep_activation<T, Layers, I>(ws, y, e * unit_values, (e + 1) * unit_values);
    return work;
  };
  const auto pixel_unit = [&](std::uint32_t p) {
    using Last = typename Shape::template layer<Shape::count - 1>;
    const T g = ws.output()[p];
    ws.output_cotangent()[p] =
        scale_fc_row<T, Last>(decoder_detail::activation_vjp<Last::desc.activation>(g, pixel(std::size_t{p}, g)), p);
  };
  const auto vjp = [&]<std::size_t I>(std::uint32_t e) {
    using Layer = typename Shape::template layer<I>;
    const T* d = ws.buffer(Schedule::buffer_of(I));
    T* dx = I == 0 ? dz : ws.buffer(Schedule::buffer_of(I > 0 ? I - 1 : 0));
    const auto post = [&ws](std::size_t index, T v) {
      if constexpr (I == 0) {
        (void)ws;
        (void)index;
        return v;
      } else {
        // Layer I - 1's output cotangent, its activation derivative and (int16 rows) its row scale applied.
        using Previous = typename Shape::template layer<(I > 0 ? I - 1 : 0)>;
        return scale_fc_row<T, Previous>(decoder_detail::kept_activation_vjp<T, Layers, (I > 0 ? I - 1 : 0)>(ws, index, v),
                                         index);
      }
    };
    return sliced_detail::vjp_unit<T, Layer>(d, dx, e, post);
  };
  return run_sliced_stages<Layers, PixelWork>(cursor, target, to_end, forward, pixel_unit, vjp);
}

}  // namespace maif::kernel
