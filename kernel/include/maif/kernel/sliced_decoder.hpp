#pragma once
// One decoder's forward pass, a caller's per-pixel stage and the decoder's input-VJP as one resumable
// sequence of small work units, so that a pass that does not fit one control period can be spread over
// several (MAIF's time-sliced visual pathway: maif.hpp, MaifParameters::visual_slices).
//
// The sequence, in stages:
//   0 .. L-1     forward of layer l: its output values one at a time (a dot product for a fully
//                connected layer; for a transposed convolution, the gather of the kernel taps that land
//                on one output pixel), bias, activation
//   L            the pixel stage: for each output value p, pixel(p, g_p) returns dL/dg_p; the last
//                layer's activation derivative is applied to it
//   L+1 .. 2L    input-VJP of layer L-1 down to 0: one input cotangent at a time (the gather of the
//                weights that connect it to the layer's outputs), the previous layer's activation
//                derivative applied to it; layer 0's go to dz
// A unit is one such value. Its work is the multiply-adds it performs (fan-in; for a transposed
// convolution, taps outside the input or output are not counted), a pixel unit counts PixelWork.
// run_sliced_decoder() runs units in order until the cumulative work reaches a target, so that slice k
// of S, run with target sliced_decoder_target(k, S), performs at most ceil(total / S) plus one unit's
// work (the units cannot be split) and slice S - 1 finishes the sequence.
//
// The arithmetic is the reference path's (decoder_layers.hpp): every output value and every input
// cotangent is summed in the reference loops' order, so a completed sequence gives the same bits as
// decoder_forward / decoder_vjp<DecoderPath::reference> with the same cotangent (in a build without
// floating-point contraction, which may fuse the two loops' products differently). Against the fast
// path it agrees to rounding. Why not the fast path's shifted GEMMs: their blocks are whole phases
// over all output channels (one block of mvae128's third layer is ~1 M multiply-adds, more than one
// period's budget), while a gather unit is at most one fan-in.
//
// State: a SlicedDecoderCursor (where the sequence is and the work done so far; a few words, the
// caller keeps it with its other state) and the DecoderWorkspace (values and cotangents). The input z
// is read during stage 0 only, the workspace's layer outputs from the stage that writes them until
// the VJP of the next layer has run; a unit overwrites only its own value, so re-running units from
// an older cursor (a step that is not committed) gives the same results. No heap; 32-bit counters
// (the total work must be < 2^32, checked at compile time).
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
  template <class List, std::size_t Count>
  static constexpr std::uint64_t tap_sum(const std::array<List, Count>& lists) {
    std::uint64_t n = 0;
    for (const List& l : lists) n += static_cast<std::uint64_t>(l.count);
    return n;
  }
  // Every (output pixel, input pixel) pair is one multiply-add per channel pair, in either direction.
  static constexpr std::uint64_t work =
      static_cast<std::uint64_t>(G::ci) * G::co * tap_sum(forward_rows) * tap_sum(forward_cols);
  static_assert(work == static_cast<std::uint64_t>(G::ci) * G::co * tap_sum(vjp_rows) * tap_sum(vjp_cols),
                "the forward and the VJP see the same tap pairs");
};

template <class L>
constexpr std::uint64_t layer_work() {
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    return static_cast<std::uint64_t>(L::desc.in.size()) * L::desc.out.size();
  } else {
    return ConvTGather<L>::work;
  }
}

// The largest single unit of layer L: forward (one output) and VJP (one input cotangent).
template <class L>
constexpr std::uint32_t layer_max_unit() {
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    const std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    return static_cast<std::uint32_t>(in > out ? in : out);
  } else {
    using C = ConvTGather<L>;
    int fr = 0, fc = 0, vr = 0, vc = 0;
    for (const auto& l : C::forward_rows) fr = l.count > fr ? l.count : fr;
    for (const auto& l : C::forward_cols) fc = l.count > fc ? l.count : fc;
    for (const auto& l : C::vjp_rows) vr = l.count > vr ? l.count : vr;
    for (const auto& l : C::vjp_cols) vc = l.count > vc ? l.count : vc;
    const int forward = C::G::ci * fr * fc, vjp = C::G::co * vr * vc;
    return static_cast<std::uint32_t>(forward > vjp ? forward : vjp);
  }
}

// Output value e of layer L from input x; returns its work.
template <class T, class L>
std::uint32_t forward_unit(const T* x, T* y, std::uint32_t e) {
  constexpr auto A = L::desc.activation;
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size();
    const float* w = &L::weight[static_cast<std::size_t>(e) * in];
    T acc = T(L::bias[e]);
    for (std::size_t i = 0; i < in; ++i) acc += T(w[i]) * x[i];
    y[e] = decoder_detail::activate<A>(acc);
    return static_cast<std::uint32_t>(in);
  } else {
    using C = ConvTGather<L>;
    using G = typename C::G;
    constexpr std::uint32_t plane = static_cast<std::uint32_t>(G::oh) * G::ow;
    const int co = static_cast<int>(e / plane);
    const std::uint32_t rest = e - static_cast<std::uint32_t>(co) * plane;
    const int oy = static_cast<int>(rest / G::ow), ox = static_cast<int>(rest % G::ow);
    const auto& rows = C::forward_rows[oy];
    const auto& cols = C::forward_cols[ox];
    T acc = T(L::bias[co]);
    for (int ci = 0; ci < G::ci; ++ci)
      for (int a = 0; a < rows.count; ++a) {
        const T* x_row = x + (static_cast<std::size_t>(ci) * G::ih + rows.at[a]) * G::iw;
        for (int b = 0; b < cols.count; ++b)
          acc += T(L::weight[G::w_index(ci, co, rows.tap[a], cols.tap[b])]) * x_row[cols.at[b]];
      }
    y[e] = decoder_detail::activate<A>(acc);
    return static_cast<std::uint32_t>(G::ci * rows.count * cols.count);
  }
}

// Input cotangent e of layer L, sum_o W[o][e] d[o] with d the layer's output cotangent (activation
// derivative applied); its work in `work`.
template <class T, class L>
T vjp_unit(const T* d, std::uint32_t e, std::uint32_t& work) {
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    T acc = T(0);
    for (std::size_t o = 0; o < out; ++o) acc += T(L::weight[o * in + e]) * d[o];
    work = static_cast<std::uint32_t>(out);
    return acc;
  } else {
    using C = ConvTGather<L>;
    using G = typename C::G;
    constexpr std::uint32_t plane = static_cast<std::uint32_t>(G::ih) * G::iw;
    const int ci = static_cast<int>(e / plane);
    const std::uint32_t rest = e - static_cast<std::uint32_t>(ci) * plane;
    const int iy = static_cast<int>(rest / G::iw), ix = static_cast<int>(rest % G::iw);
    const auto& rows = C::vjp_rows[iy];
    const auto& cols = C::vjp_cols[ix];
    T acc = T(0);
    for (int co = 0; co < G::co; ++co)
      for (int a = 0; a < rows.count; ++a) {
        const T* d_row = d + (static_cast<std::size_t>(co) * G::oh + rows.at[a]) * G::ow;
        for (int b = 0; b < cols.count; ++b)
          acc += T(L::weight[G::w_index(ci, co, rows.tap[a], cols.tap[b])]) * d_row[cols.at[b]];
      }
    work = static_cast<std::uint32_t>(G::co * rows.count * cols.count);
    return acc;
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

// Runs units from `cursor` until cursor.work_done >= target, or to the end of the sequence when
// `to_end`. z: the decoder input (Shape::input_size values); dz: where layer 0's input cotangents go;
// pixel(std::size_t p, T g_p) -> T: the pixel stage's dL/dg_p for output value g_p (called once per
// pixel per run of its unit, in ascending p). Returns true when the sequence is complete.
template <class T, class Layers, std::uint32_t PixelWork, class PixelStage>
bool run_sliced_decoder(SlicedDecoderCursor& cursor, std::uint32_t target, bool to_end, const T* z,
                        DecoderWorkspace<T, Layers>& ws, T* dz, PixelStage&& pixel) {
  using Plan = SlicedDecoderPlan<Layers, PixelWork>;
  using Shape = typename Plan::Shape;
  constexpr std::uint32_t L = Plan::layer_count;
  const auto more = [&] { return to_end || cursor.work_done < target; };
  const auto next_stage = [&] {
    ++cursor.stage;
    cursor.element = 0;
  };
  // The cotangent buffers alternate: the pixel stage writes a, VJP stage m reads buffer m % 2 and writes
  // the other.
  T* const buffers[2] = {ws.cotangent_a.data(), ws.cotangent_b.data()};
  while (cursor.stage < Plan::done_stage && more()) {
    const std::uint32_t stage = cursor.stage;
    if (stage < L) {
      [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((stage == I ? [&] {
          using Layer = typename Shape::template layer<I>;
          const T* x = I == 0 ? z : ws.values.data() + Shape::values_offset[I > 0 ? I - 1 : 0];
          T* y = ws.values.data() + Shape::values_offset[I];
          constexpr std::uint32_t n = static_cast<std::uint32_t>(Layer::desc.out.size());
          while (cursor.element < n && more())
            cursor.work_done += sliced_detail::forward_unit<T, Layer>(x, y, cursor.element++);
          if (cursor.element == n) next_stage();
        }() : void()), ...);
      }(std::make_index_sequence<Shape::count>{});
    } else if (stage == L) {
      using Last = typename Shape::template layer<Shape::count - 1>;
      const T* g = ws.output();
      T* d = buffers[0];
      constexpr std::uint32_t n = static_cast<std::uint32_t>(Shape::output_size);
      while (cursor.element < n && more()) {
        const std::uint32_t p = cursor.element++;
        d[p] = decoder_detail::activation_vjp<Last::desc.activation>(g[p], pixel(std::size_t{p}, g[p]));
        cursor.work_done += PixelWork;
      }
      if (cursor.element == n) next_stage();
    } else {
      const std::uint32_t m = stage - L - 1;  // VJP of layer L - 1 - m
      [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((m == L - 1 - I ? [&] {
          using Layer = typename Shape::template layer<I>;
          const T* d = buffers[m % 2];
          T* dx = I == 0 ? dz : buffers[1 - m % 2];
          const T* y_in = ws.values.data() + Shape::values_offset[I > 0 ? I - 1 : 0];
          constexpr std::uint32_t n = static_cast<std::uint32_t>(Layer::desc.in.size());
          while (cursor.element < n && more()) {
            const std::uint32_t e = cursor.element++;
            std::uint32_t work = 0;
            const T v = sliced_detail::vjp_unit<T, Layer>(d, e, work);
            if constexpr (I == 0) {
              (void)y_in;
              dx[e] = v;
            } else {
              using Previous = typename Shape::template layer<(I > 0 ? I - 1 : 0)>;
              dx[e] = decoder_detail::activation_vjp<Previous::desc.activation>(y_in[e], v);
            }
            cursor.work_done += work;
          }
          if (cursor.element == n) next_stage();
        }() : void()), ...);
      }(std::make_index_sequence<Shape::count>{});
    }
  }
  return cursor.stage >= Plan::done_stage;
}

}  // namespace maif::kernel
