#pragma once
// One decoder layer's forward pass and input-VJP over compile-time shapes, for the MAIF kernel.
//
// A layer is a type L (the DecoderLayer concept of model.hpp; maif-codegen emits them, see
// codegen/maif_codegen.cpp) with
//   static constexpr LayerDesc desc;         kind, in/out (C,H,W), kernel, stride, padding, activation
//   static const float weight[], bias[];     PyTorch layout: FC [out, in], ConvTranspose2d
//                                            [in_c, out_c, k, k], bias [out_c]
//   static const float forward_weights[];    transposed convolutions only: the same weights packed
//                                            per output phase (layer_desc.hpp), which the fast path's
//                                            forward reads as is and its VJP transposed (one copy)
//   static const std::int16_t row_weights[]; optional, fully connected only: the weights as int16 rows,
//   static const float row_scale[];          weight[o][i] ~= row_weights[o * in + i] * row_scale[o] with
//                                            row_scale[o] a power of two (maif-codegen --fc-int16-rows;
//                                            int16_rows.hpp). When present, the fast path reads these and
//                                            not weight[]: half the flash of a big layer.
// Activations are CHW, contiguous. Supported kinds: fully_connected and conv_transpose2d (what both
// decoders use); activations identity, relu, sigmoid, tanh_relu. The arrays need not be constexpr:
// a generated model defines them once, in its own object file.
//
//   forward:  y = act(W x + b)
//   vjp:      given y (the forward output) and the output cotangent dy, overwrites dy with the
//             pre-activation cotangent d = act'(y) * dy and writes dx = W^T d; in two halves,
//             layer_activation_vjp (d from y and dy) and layer_input_vjp_* (dx from d), so that a
//             caller that keeps less than y (decoder.hpp keeps one bit per ReLU output) forms d itself.
// Every activation's derivative is a function of its output y, so no pre-activation is stored.
//
// Two implementations of the same arithmetic, selected by DecoderPath:
//   reference  plain gather loops, one output value at a time, written to be obviously right. The
//              transposed convolution gathers, for each output pixel, the (k/s)^2 kernel taps whose
//              scatter would land on it; its VJP is the strided convolution with the same kernel.
//   fast       the same sums reordered for the vectoriser. FC: dot products in 16 partial sums
//              (forward), row axpys (VJP). Transposed convolution: split into its s*s output phases
//              (outputs s*a + py, s*b + px); each phase is a dense convolution of a zero-padded copy
//              of the input with ceil(k/s)^2 taps. Stored with the padded row stride Wp, a tap is a
//              constant shift of the flattened plane, so a phase is a "shifted GEMM"
//                out[o][j] += sum_{i,t} w[o][i][t] in[i][j + shift_t]
//              over long unit-stride runs of j, register-blocked over 8 output channels x 2 vector
//              registers of j (shifted_gemm below; float uses vector-typed accumulators so they stay
//              in registers, MAIF_KERNEL_PORTABLE turns that off). The VJP is the same shifted GEMM with the roles of input and
//              output channels swapped and the shifts negated, over the phase's cotangent plane:
//              again a gather, no scatter, reading the forward's packed weights transposed (strides, not a second copy).
//              Sums run in a different order than the reference, so results agree to rounding.
//              In the unpinned float builds, wide 4x4 stride-2 layers run Winograd F(2x2, 2x2)
//              instead (winograd_conv_t.hpp, winograd_chosen below): 9 products per 2x2 tile of a
//              phase instead of 16, again to rounding of the reference; and a layer with one output
//              channel runs its forward's phases in one pass (ConvTPlan::fwd_one_channel,
//              conv_t_one_channel_forward_vector): the same sums in the same order, the same bits.
// Both run in the scalar T (float, double, or a fixed-point type: weights enter as T(w)); no heap.
// With int16 rows the fast path computes exactly the layer whose weights are row_weights * row_scale
// (the scale is a power of two, so scaling a product or a sum by it is exact): the same bits as the
// fast path over those dequantised float weights, and within the rows' rounding (half a step of
// row_scale per weight) of the reference over weight[].
// The fast path works in a caller-owned scratch array of fast_scratch_size<L>() values.
#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "maif/kernel/decoder_vector.hpp"
#include "maif/kernel/int16_rows.hpp"
#include "maif/kernel/layer_desc.hpp"
#include "maif/kernel/winograd_conv_t.hpp"

namespace maif::kernel {

enum class DecoderPath { reference, fast };

namespace decoder_detail {


template <Activation A, class T>
inline T activate(T x) {
  if constexpr (A == Activation::identity) {
    return x;
  } else if constexpr (A == Activation::relu) {
    return x > T(0) ? x : T(0);
  } else if constexpr (A == Activation::sigmoid) {
    using std::exp;
    return T(1) / (T(1) + exp(-x));
  } else {
    static_assert(A == Activation::tanh_relu, "unsupported activation");
    using std::tanh;
    return x > T(0) ? tanh(x) : T(0);
  }
}

// d(activation)/d(input) times dy, expressed through the output y.
template <Activation A, class T>
inline T activation_vjp(T y, T dy) {
  if constexpr (A == Activation::identity) {
    return dy;
  } else if constexpr (A == Activation::relu) {
    return y > T(0) ? dy : T(0);
  } else if constexpr (A == Activation::sigmoid) {
    return dy * y * (T(1) - y);
  } else {
    static_assert(A == Activation::tanh_relu, "unsupported activation");
    return y > T(0) ? dy * (T(1) - y * y) : T(0);  // y > 0 exactly where the input > 0
  }
}

// The fast path's activation: activate, except that float tanh_relu uses the kernel's own vectorisable
// tanh where the build has it (decoder_vector.hpp; libm's tanhf is a call per value).
template <Activation A, class T>
inline T activate_fast(T x) {
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
  if constexpr (A == Activation::tanh_relu && std::is_same_v<T, float> && unpinned_float_kernels) {
    return tanh_of_positive_part(x);
  } else {
    return activate<A>(x);
  }
#else
  return activate<A>(x);
#endif
}

// The element count of a C array or std::array (std::size without <iterator>, which pulls in iostream and locale
// headers that an embedded toolchain need not ship).
template <class E, std::size_t Count>
constexpr std::size_t layer_extent(const E (&)[Count]) {
  return Count;
}
template <class E, std::size_t Count>
constexpr std::size_t layer_extent(const std::array<E, Count>&) {
  return Count;
}

template <class L>
constexpr void check_layer() {
  static_assert(L::desc.kind == LayerKind::fully_connected || L::desc.kind == LayerKind::conv_transpose2d,
                "the MAIF kernel's decoders support fully connected and transposed-convolution layers");
  static_assert(layer_extent(L::weight) == L::desc.weight_count(), "weight count");
  static_assert(layer_extent(L::bias) == L::desc.bias_count(), "bias count");
}

// The fast path reads a transposed convolution's weights in the packed layouts.
template <class L>
constexpr void check_packed_layer() {
  check_layer<L>();
  if constexpr (L::desc.kind == LayerKind::conv_transpose2d) {
    static_assert(layer_extent(L::forward_weights) == conv_t_packed_size(L::desc), "packed weight count");
  }
  if constexpr (Int16RowLayer<L>) {
    static_assert(L::desc.kind == LayerKind::fully_connected, "int16 rows are for fully connected layers");
    static_assert(layer_extent(L::row_weights) == L::desc.weight_count(), "int16 row weight count");
    static_assert(layer_extent(L::row_scale) == L::desc.out.size(), "one scale per row");
  }
}

// Geometry of a transposed convolution as constants.
template <class L>
struct ConvT {
  static constexpr int ci = L::desc.in.c, ih = L::desc.in.h, iw = L::desc.in.w;
  static constexpr int co = L::desc.out.c, oh = L::desc.out.h, ow = L::desc.out.w;
  static constexpr int k = L::desc.kernel, s = L::desc.stride, p = L::desc.padding;
  static constexpr std::size_t w_index(int in_c, int out_c, int ky, int kx) {
    return conv_t_weight_index(L::desc, in_c, out_c, ky, kx);
  }
  // Fast path: output phase (py, px) holds outputs oy = s*a + py. The taps ky with
  // (py + p - ky) % s == 0 contribute, reading input row iy = a + (py + p - ky) / s. The rows a of a
  // phase run over ceil((oh - py) / s) values; pad = the most any tap reads outside the input.
  static constexpr int phase_rows(int py) { return (oh - py + s - 1) / s; }
  static constexpr int phase_cols(int px) { return (ow - px + s - 1) / s; }
  static constexpr int tap_offset(int phase, int tap) { return (phase + p - tap) / s; }
  static constexpr bool tap_hits(int phase, int tap) { return conv_t_tap_hits(L::desc, phase, tap); }
  static constexpr int max_rows = (oh + s - 1) / s, max_cols = (ow + s - 1) / s;
  static constexpr int pad_lo() {  // how far before the first input row/column a tap reads
    int m = 0;
    for (int ph = 0; ph < s; ++ph)
      for (int t = 0; t < k; ++t)
        if (tap_hits(ph, t) && -tap_offset(ph, t) > m) m = -tap_offset(ph, t);
    return m;
  }
  static constexpr int pad_hi() {  // how far past the last input row/column a tap reads
    int m = 0;
    for (int ph = 0; ph < s; ++ph)
      for (int t = 0; t < k; ++t) {
        if (!tap_hits(ph, t)) continue;
        const int past_h = max_rows - 1 + tap_offset(ph, t) - (ih - 1);
        const int past_w = max_cols - 1 + tap_offset(ph, t) - (iw - 1);
        if (past_h > m) m = past_h;
        if (past_w > m) m = past_w;
      }
    return m;
  }
  static constexpr int padded_h() { return ih + pad_lo() + pad_hi(); }
  static constexpr int padded_w() { return iw + pad_lo() + pad_hi(); }
};

// The phase decomposition of a transposed convolution, computed at compile time.
template <class L>
struct ConvTPlan {
  using G = ConvT<L>;
  static constexpr int taps = conv_t_slots(L::desc);  // per phase (unused slots: weight 0)
  static constexpr int phases = conv_t_phase_count(L::desc);
  static constexpr int lo = G::pad_lo(), Hp = G::padded_h(), Wp = G::padded_w();
  // j values per register block: two vector registers of floats per output channel, whatever the
  // instruction set the including translation unit targets (see output_block for the channels).
#if defined(__AVX512F__)
  static constexpr int block_j = 32;
#elif defined(__AVX__)
  static constexpr int block_j = 16;
#else
  static constexpr int block_j = 8;
#endif
  // The shifted GEMMs' length: a multiple of half a block (one vector register where the build has
  // vectors), their last block a half one when needed, rather than a whole block: mvae128's 8x8 layer
  // (80 values of j per phase) then computes 80, not 96. The values of j beyond the plane are dropped
  // either way; the sums of every j are the same whatever the blocking.
  static constexpr int round_up(int n) { return (n + block_j / 2 - 1) / (block_j / 2) * (block_j / 2); }
  // The j a GEMM computes over planes of `rows` rows of the padded width Wp whose valid values are
  // `cols` columns from column `first` of each row: each row's valid columns (rounded up to half a
  // block, or a quarter block, half a vector register, for an even count of rows that narrow, which
  // the vector kernels pair into whole vectors) where that is fewer values than the flat range over
  // whole padded rows and rows do not overlap, else the flat range (from j = 0). mvae128's 16x16
  // phases (padded width 18) then compute 256 values of j, not 288, and its 8x8 ones (width 10) 64
  // (on AVX-512 in pairs of rows), not 80.
  static constexpr JRange j_range(int rows, int cols, int first) {
    const bool pairs = rows % 2 == 0 && cols <= block_j / 4;
    const int flat = round_up(rows * Wp), row = pairs ? block_j / 4 : round_up(cols);
    if (rows > 1 && rows * row < flat && first + row <= Wp) return JRange{rows, Wp, row};
    return JRange{1, 0, flat};
  }
  static constexpr int j_first(JRange r, int first) { return r.rows > 1 ? first : 0; }

  struct Phase {
    int py = 0, px = 0, rows = 0, cols = 0;
    std::array<int, taps> ky{}, kx{};     // kernel taps (ky = -1: unused slot)
    std::array<int, taps> shift{};        // forward: read padded input at j + shift
  };
  static constexpr std::array<Phase, phases> plan = [] {
    std::array<Phase, phases> out{};
    for (int py = 0; py < G::s; ++py)
      for (int px = 0; px < G::s; ++px) {
        Phase& ph = out[py * G::s + px];
        ph.py = py;
        ph.px = px;
        ph.rows = G::phase_rows(py);
        ph.cols = G::phase_cols(px);
        for (int t = 0; t < taps; ++t) {  // the packed weights' slot order (layer_desc.hpp)
          const ConvTTap tap = conv_t_slot_tap(L::desc, py * G::s + px, t);
          ph.ky[t] = tap.ky;
          ph.kx[t] = tap.kx;
          if (tap.ky >= 0)
            ph.shift[t] = (G::tap_offset(py, tap.ky) + lo) * Wp + G::tap_offset(px, tap.kx) + lo;
        }
      }
    return out;
  }();
  static constexpr int max_shift = [] {
    int m = 0;
    for (const Phase& ph : plan)
      for (int t = 0; t < taps; ++t) m = ph.shift[t] > m ? ph.shift[t] : m;
    return m;
  }();

  // Forward: padded input (ci planes of Hp*Wp, then a tail that blocked reads may touch), phase
  // accumulators (co planes of fwd_n).
  static constexpr int fwd_n = round_up(G::max_rows * Wp);
  static constexpr JRange fwd_range = j_range(G::max_rows, G::max_cols, 0);
  static constexpr bool fwd_by_rows = fwd_range.rows > 1;
  static constexpr std::size_t fwd_padded = static_cast<std::size_t>(G::ci) * Hp * Wp + fwd_n + max_shift;
  // Phases computed before their outputs are written (see layer_forward_fast): the s phases of one
  // row phase py where the build interleaves them, else one.
  static constexpr int group = interleave_phases ? G::s : 1;
  // One output channel, in the unpinned builds: every phase in one pass (conv_t_one_channel_forward_vector),
  // which needs every phase's plane at once. Its tables: each shift the phases read as a row offset (a
  // multiple of Wp) plus a column offset below one_channel_cols, both descending, and each phase's slot
  // for each such pair.
  static constexpr int one_channel_cols = 3;
  static constexpr bool phases_alike = [] {
    for (const Phase& ph : plan)
      if (ph.rows != G::max_rows || ph.cols != G::max_cols) return false;
    return true;
  }();
  // The distinct row offsets of the phases' shifts, descending (count 0 if the scheme does not apply).
  struct RowOffsets {
    std::array<int, phases * taps> row{};
    int count = 0;
  };
  static constexpr RowOffsets one_channel_rows = [] {
    RowOffsets out;
    for (const Phase& ph : plan)
      for (int t = 0; t < taps; ++t) {
        const int row = ph.shift[t] / Wp * Wp, col = ph.shift[t] - row;
        // every slot used, columns within reach of the lane shifts, slots in descending shifts
        if (ph.ky[t] < 0 || col >= one_channel_cols || (t > 0 && ph.shift[t] >= ph.shift[t - 1])) return RowOffsets{};
        bool found = false;
        for (int k = 0; k < out.count; ++k) found = found || out.row[k] == row;
        if (!found) out.row[out.count++] = row;
      }
    for (int i = 0; i < out.count; ++i)
      for (int k = i + 1; k < out.count; ++k)
        if (out.row[k] > out.row[i]) {
          const int tmp = out.row[i];
          out.row[i] = out.row[k];
          out.row[k] = tmp;
        }
    return out;
  }();
  // (Its accumulators, one row of every phase in vectors of block_j / 2 floats, must fit half the
  // registers: AVX-512's 16 for mvae128's and the paper's last layers; an AVX2 build keeps the
  // per-phase GEMM there.)
  static constexpr bool fwd_one_channel = unpinned_build && G::co == 1 && phases > 1 && phases_alike &&
                                          one_channel_rows.count > 0 && fwd_range.rows > 1 &&
                                          fwd_range.cols % (block_j / 2) == 0 &&
                                          phases * (fwd_range.cols / (block_j / 2)) <= 2 * max_output_block;
  static constexpr int one_channel_row_count = one_channel_rows.count > 0 ? one_channel_rows.count : 1;
  static constexpr std::array<int, one_channel_row_count> one_channel_row_offset = [] {
    std::array<int, one_channel_row_count> out{};
    for (int r = 0; r < one_channel_rows.count; ++r) out[r] = one_channel_rows.row[r];
    return out;
  }();
  static constexpr std::array<std::array<int, one_channel_row_count * one_channel_cols>, phases> one_channel_slot = [] {
    std::array<std::array<int, one_channel_row_count * one_channel_cols>, phases> out{};
    for (int f = 0; f < phases; ++f)
      for (int r = 0; r < one_channel_row_count; ++r)
        for (int c = 0; c < one_channel_cols; ++c) {
          out[f][r * one_channel_cols + c] = -1;
          for (int t = 0; t < taps; ++t)
            if (plan[f].ky[t] >= 0 && plan[f].shift[t] == one_channel_row_offset[r] + c) out[f][r * one_channel_cols + c] = t;
        }
    return out;
  }();
  static constexpr int fwd_planes = fwd_one_channel ? phases : group;
  // conv_t_one_channel_forward_vector reads a vector past each row's values: still inside the padded copy.
  static_assert(!fwd_one_channel ||
                (G::ci - 1) * Hp * Wp + (fwd_range.rows - 1) * fwd_range.stride + one_channel_row_offset[0] +
                        fwd_range.cols + 2 * (block_j / 2) <= static_cast<int>(fwd_padded));
  static constexpr std::size_t fwd_size = fwd_padded + static_cast<std::size_t>(fwd_planes) * G::co * fwd_n;
  // VJP: the phase's cotangent planes (co planes of stride vjp_ds, valid values at [front, front + rows*Wp))
  // and the input cotangent accumulators (ci planes of vjp_n, padded coordinates from row lo).
  static constexpr int vjp_n = round_up(G::ih * Wp);
  static constexpr JRange vjp_range = j_range(G::ih, G::iw, lo);
  static constexpr int vjp_first = j_first(vjp_range, lo);  // the range's j = 0 in dpad's coordinates
  static constexpr int vjp_m0 = lo * Wp;
  static constexpr int vjp_front = max_shift > vjp_m0 ? max_shift - vjp_m0 : 0;
  static constexpr int vjp_ds =
      vjp_front + (vjp_m0 + vjp_n > G::max_rows * Wp ? vjp_m0 + vjp_n : G::max_rows * Wp);
  // The phases whose cotangent planes are held at once: all of them where the VJP runs them as one
  // GEMM (shifted_gemm_phases_vector: the unpinned builds, layers with at most two output channels,
  // where one phase's GEMM is too short to pay for its accumulators' loads and stores; on wider
  // layers the larger scratch cost more than it saved), else one at a time.
  static constexpr bool vjp_phases_fused = unpinned_build && G::co <= 2;
  static constexpr int vjp_group = vjp_phases_fused ? phases : 1;
  static constexpr std::size_t vjp_size = static_cast<std::size_t>(vjp_group) * G::co * vjp_ds +
                                          static_cast<std::size_t>(G::ci) * vjp_n;
  static constexpr std::size_t scratch_size = fwd_size > vjp_size ? fwd_size : vjp_size;
};

// out[o * out_stride + j] (+)= sum_{i < NI, t < NT} w[o * WO + i * WI + t] * in[i * in_stride + j + shift[t]]
// for o < NO and the j of S (JRange: rows of S.cols values, a multiple of J / 2: a row's last block may
// be half a one). Block: OB outputs x J values of j; the inputs of
// a (i, t) pair are loaded once per block and used OB times. The weight strides: WO = NI * NT, WI = NT
// for weights stored [o][i][t] (the forward pass: the packed layout's [out_c][in_c][slot]); WO = NT,
// WI = NO * NT for the same array read transposed (the VJP, whose outputs are the input channels).
template <class T, int NO, int NI, int NT, JRange S, int J, int WO = NI * NT, int WI = NT>
inline void shifted_gemm(T* out, std::ptrdiff_t out_stride, const T* in, std::ptrdiff_t in_stride,
                         const float* w, const std::array<int, NT>& shift, bool accumulate) {
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
  if constexpr (std::is_same_v<T, float>) {
    shifted_gemm_vector<NO, NI, NT, S, J, WO, WI>(out, out_stride, in, in_stride, w, shift, accumulate);
    return;
  }
#endif
  constexpr int OB = output_block(NO);
  static_assert(J % 4 == 0 && (S.cols % (J / 2) == 0 || (S.rows > 1 && S.cols == J / 4)),
                "rows of multiples of half the block, or of a quarter block");
  // One block of OB outputs x JB values of j from j0.
  const auto block = [&]<int JB>(int o0, int j0) {
    T acc[OB][JB];
    for (int ob = 0; ob < OB; ++ob)
      for (int jj = 0; jj < JB; ++jj) acc[ob][jj] = accumulate ? out[(o0 + ob) * out_stride + j0 + jj] : T(0);
    for (int i = 0; i < NI; ++i) {
      for (int t = 0; t < NT; ++t) {
        const T* src = in + i * in_stride + shift[t] + j0;
        for (int ob = 0; ob < OB; ++ob) {
          const T wv = T(w[(o0 + ob) * WO + i * WI + t]);
          for (int jj = 0; jj < JB; ++jj) acc[ob][jj] += wv * src[jj];
        }
      }
    }
    for (int ob = 0; ob < OB; ++ob)
      for (int jj = 0; jj < JB; ++jj) out[(o0 + ob) * out_stride + j0 + jj] = acc[ob][jj];
  };
  constexpr int whole = S.cols / J * J, rest = S.cols - whole;  // a half or a quarter block
  for (int o0 = 0; o0 < NO; o0 += OB)
    for (int r = 0; r < S.rows; ++r) {
      const int row = r * S.stride;
      for (int j0 = 0; j0 < whole; j0 += J) block.template operator()<J>(o0, row + j0);
      if constexpr (rest > 0) block.template operator()<rest>(o0, row + whole);
    }
}

// dst[S * b + x] = src[x * Plane + b] for b < Cols, x < Group: a row of Group phases interleaved (the
// pointers do not alias, which lets the compiler vectorise the interleave).
template <class T, int S, int Group, std::size_t Plane, int Cols>
inline void interleave(T* __restrict dst, const T* __restrict src) {
  for (int b = 0; b < Cols; ++b)
    for (int x = 0; x < Group; ++x) dst[S * b + x] = src[x * Plane + b];
}

// The fast forward's output of one group of a transposed convolution's phases (ConvTPlan::group of
// them, consecutive px of one py, or a single phase), from their phase planes: bias and activation
// written to y, the group's phases interleaved, so that a row of y is written contiguously rather than
// one strided value at a time.
template <class T, class L, std::size_t R>
inline void conv_t_forward_epilogue(T* y, T* phase_out) {
  using G = ConvT<L>;
  using P = ConvTPlan<L>;
  constexpr auto A = L::desc.activation;
  constexpr std::size_t plane = static_cast<std::size_t>(G::co) * P::fwd_n;
  constexpr auto& first = P::plan[R * P::group];
  constexpr int cols = P::plan[R * P::group + P::group - 1].cols;  // the group's fewest
  for (int co = 0; co < G::co; ++co) {
    const T bias = T(L::bias[co]);
    // Bias and activation in place: over whole phase planes where the GEMM computed them (contiguous,
    // so the loop vectorises; the padding columns are computed and never read), else over each row's
    // computed columns (the padding columns hold whatever the scratch held).
    for (std::size_t x = 0; x < P::group; ++x) {
      T* p = phase_out + x * plane + static_cast<std::size_t>(co) * P::fwd_n;
      if constexpr (P::fwd_by_rows) {
        for (int a = 0; a < first.rows; ++a)
          for (int b = 0; b < P::fwd_range.cols; ++b) p[a * P::Wp + b] = activate_fast<A>(p[a * P::Wp + b] + bias);
      } else {
        for (int i = 0; i < first.rows * P::Wp; ++i) p[i] = activate_fast<A>(p[i] + bias);
      }
    }
    for (int a = 0; a < first.rows; ++a) {
      const T* src = phase_out + static_cast<std::size_t>(co) * P::fwd_n + a * P::Wp;
      T* dst = y + (static_cast<std::size_t>(co) * G::oh + G::s * a + first.py) * G::ow + first.px;
      interleave<T, G::s, P::group, plane, cols>(dst, src);
      for (int x = 0; x < P::group; ++x)
        for (int b = cols; b < P::plan[R * P::group + x].cols; ++b) dst[G::s * b + x] = src[x * plane + b];
    }
  }
}

// The fast forward of one group of phases: the group's shifted GEMMs into its phase planes, then
// conv_t_forward_epilogue.
template <class T, class L, std::size_t R, std::size_t... X>
inline void conv_t_forward_group(T* y, const T* padded, T* phase_out, std::index_sequence<X...>) {
  using G = ConvT<L>;
  using P = ConvTPlan<L>;
  constexpr std::size_t plane = static_cast<std::size_t>(G::co) * P::fwd_n;
  (shifted_gemm<T, G::co, G::ci, P::taps, P::fwd_range, P::block_j>(
       phase_out + X * plane, P::fwd_n, padded, static_cast<std::ptrdiff_t>(P::Hp) * P::Wp,
       std::data(L::forward_weights) + (R * P::group + X) * G::co * G::ci * P::taps, P::plan[R * P::group + X].shift,
       false),
   ...);
  conv_t_forward_epilogue<T, L, R>(y, phase_out);
}

// Winograd F(2x2, 2x2) (winograd_conv_t.hpp) for a transposed convolution: in the unpinned float
// builds, on the layers where it measured faster than the direct shifted GEMM: at least 16 input and
// 16 output channels (the 9 GEMMs' depth and width) and at least 256 tiles per phase. Measured with
// bench/conv_t_bench on this repository's decoder layers (bench/README.md): the paper decoder's
// 32 -> 16 channels, 32x32 -> 64x64 runs 69.9 against 84.8 us forward, 68.4 against 82.1 input-VJP;
// forced onto the others it is slower (up to 2.1x), except mvae128's 16 -> 8 channels, 32x32 -> 64x64
// (4 % and 15 % faster), left direct so that the shipped model's float results stay as they are.
template <class L>
using WinogradOf = WinogradConvT<L, ConvT<L>, ConvTPlan<L>>;
// A layer type may set `static constexpr bool winograd` to override the size rule: false runs the
// direct GEMM, true runs Winograd wherever its geometry allows (bench/conv_t_bench.cpp times every
// layer both ways, so the rule can be checked on any machine).
template <class T, class L>
constexpr bool winograd_chosen() {
  if constexpr (L::desc.kind != LayerKind::conv_transpose2d || !std::is_same_v<T, float> || !unpinned_build) {
    return false;
  } else if constexpr (requires { requires !L::winograd; }) {
    return false;
  } else {
    using W = WinogradOf<L>;
    if constexpr (!W::shape_ok) {
      return false;
    } else {
      constexpr bool possible = W::chunks_ok && W::column_phases_pair && W::forward_in_bounds && W::vjp_in_bounds;
      if constexpr (requires { requires L::winograd; }) return possible;
      return possible && ConvT<L>::ci >= 16 && ConvT<L>::co >= 16 && W::tiles >= 256;
    }
  }
}

// The forward of every phase from the padded input (layer_forward_fast's copy) into y: the weight
// transforms of all phases, then per chunk of tile rows and phase the input transform, 9 GEMMs and the
// output transform with bias and activation.
template <class T, class L>
void conv_t_forward_winograd(const T* padded, T* y, T* scratch) {
  using G = ConvT<L>;
  using P = ConvTPlan<L>;
  using W = WinogradOf<L>;
  constexpr auto A = L::desc.activation;
  constexpr std::size_t vpoint = W::point_stride(G::ci), mpoint = W::point_stride(G::co);
  constexpr std::size_t uplane = static_cast<std::size_t>(G::co) * G::ci;
  T* u = scratch + P::fwd_padded;  // [phase][point][co][ci]
  T* v = u + W::u_size;            // [px][point][ci][chunk tile]
  T* m = v + 2 * 9 * vpoint;       // [point][co][chunk tile]
  T* stage = m + 9 * mpoint;       // [px][co][chunk's phase rows][iw]
  for (int f = 0; f < 4; ++f) W::template transform_weights<T>(f, u + f * 9 * uplane);
  for (int chunk = 0; chunk < W::chunks; ++chunk) {
    const int m0 = chunk * W::chunk_rows;
    for (int py = 0; py < 2; ++py) {
      // Both column phases' input transforms at once (px = 1 reads one column right of px = 0).
      W::template transform_input<T>(padded, static_cast<std::ptrdiff_t>(P::Hp) * P::Wp, P::Wp,
                                     W::taps[2 * py].base_y + P::lo, W::taps[2 * py].base_x + P::lo, G::ci, m0, v,
                                     v + 9 * vpoint);
      for (int px = 0; px < 2; ++px) {
        const int f = py * 2 + px;
        const T* vf = v + px * 9 * vpoint;
        for (int k = 0; k < 9; ++k)
          shifted_gemm<T, G::co, G::ci, 1, W::range, P::block_j>(m + k * mpoint, W::chunk_tiles, vf + k * vpoint,
                                                                 W::chunk_tiles, u + (f * 9 + k) * uplane,
                                                                 std::array<int, 1>{0}, false);
        W::template transform_output<T>(m, mpoint, G::co, stage + px * G::co * W::stage_plane, W::stage_plane, G::iw);
      }
      // Output (s a + py, s b + px) of phase (py, px) at phase row a = 2 m0 + r, column b: bias,
      // activation and the two column phases' interleave in one pass (activating the staged rows in
      // place and then calling interleave() reads and writes them twice: 1 us more on the paper layer,
      // 4 us on a tanh_relu one).
      for (int co = 0; co < G::co; ++co) {
        const T bias = T(L::bias[co]);
        for (int r = 0; r < 2 * W::chunk_rows; ++r) {
          const T* __restrict even = stage + static_cast<std::size_t>(co) * W::stage_plane + r * G::iw;
          const T* __restrict odd = even + G::co * W::stage_plane;
          T* __restrict dst = y + (static_cast<std::size_t>(co) * G::oh + G::s * (2 * m0 + r) + py) * G::ow;
          for (int b = 0; b < G::iw; ++b) {
            dst[2 * b] = activate_fast<A>(even[b] + bias);
            dst[2 * b + 1] = activate_fast<A>(odd[b] + bias);
          }
        }
      }
    }
  }
}

// dx = W^T d (d: the pre-activation cotangent, co planes of oh x ow): every phase's cotangent plane
// with a zero border and its flipped taps' transform (U's points reversed) first; then per chunk of
// tile rows the 9 GEMMs accumulated over the phases and one output transform.
template <class T, class L>
void conv_t_input_vjp_winograd(const T* d, T* dx, T* scratch) {
  using G = ConvT<L>;
  using P = ConvTPlan<L>;
  using W = WinogradOf<L>;
  constexpr std::size_t dplane = static_cast<std::size_t>(W::dp_h) * W::dp_w;
  constexpr std::size_t vpoint = W::point_stride(G::co), mpoint = W::point_stride(G::ci);
  constexpr std::size_t uplane = static_cast<std::size_t>(G::co) * G::ci;
  T* dp = scratch;                     // [phase][co] planes of dp_h x dp_w
  T* u = dp + 4 * G::co * dplane + 1;  // [phase][point][co][ci]
  T* v = u + W::u_size;                // [point][co][chunk tile]
  T* m = v + 9 * vpoint;               // [point][ci][chunk tile]
  // Each plane's border zero (its inside is written below), and the value after the last plane that
  // the vector transform reads (winograd_conv_t.hpp).
  for (int plane = 0; plane < 4 * G::co; ++plane) {
    T* q = dp + plane * dplane;
    for (int c = 0; c < W::dp_w; ++c) q[c] = q[(W::dp_h - 1) * W::dp_w + c] = T(0);
    for (int r = 1; r < W::dp_h - 1; ++r) q[r * W::dp_w] = q[r * W::dp_w + W::dp_w - 1] = T(0);
  }
  dp[4 * G::co * dplane] = T(0);
  // Phase (py, px)'s plane holds d's row s a + py, columns s b + px: each row of d split once into its
  // even and odd columns, the two column phases of its row phase.
  for (int co = 0; co < G::co; ++co)
    for (int r = 0; r < G::oh; ++r) {
      const int py = r % 2, a = r / 2;
      const T* __restrict src = d + (static_cast<std::size_t>(co) * G::oh + r) * G::ow;
      T* __restrict even = dp + ((2 * py) * G::co + co) * dplane + (a + 1) * W::dp_w + 1;
      T* __restrict odd = even + G::co * dplane;
      for (int b = 0; b < G::iw; ++b) {
        even[b] = src[2 * b];
        odd[b] = src[2 * b + 1];
      }
    }
  for (int f = 0; f < 4; ++f) W::template transform_weights<T>(f, u + f * 9 * uplane);
  for (int chunk = 0; chunk < W::chunks; ++chunk) {
    const int m0 = chunk * W::chunk_rows;
    for (int f = 0; f < 4; ++f) {
      // dx(i, j) += sum_e h[ey][ex] d(i - base_y - 1 + ey, j - base_x - 1 + ex) with h the flipped taps;
      // in the bordered plane d(a, b) is dp(a + 1, b + 1), so tile (m, n)'s patch starts at
      // dp(2m - base_y, 2n - base_x).
      W::template transform_input<T>(dp + f * G::co * dplane, static_cast<std::ptrdiff_t>(dplane), W::dp_w,
                                     -W::taps[f].base_y, -W::taps[f].base_x, G::co, m0, v, static_cast<T*>(nullptr));
      for (int k = 0; k < 9; ++k)
        shifted_gemm<T, G::ci, G::co, 1, W::range, P::block_j, 1, G::ci>(
            m + k * mpoint, W::chunk_tiles, v + k * vpoint, W::chunk_tiles, u + (f * 9 + 8 - k) * uplane,
            std::array<int, 1>{0}, f > 0);
    }
    W::template transform_output<T>(m, mpoint, G::ci, dx + 2 * m0 * G::iw, static_cast<std::size_t>(G::ih) * G::iw, G::iw);
  }
}

}  // namespace decoder_detail

// Scratch values the fast path of layer L needs (1 for FC layers, which need none).
template <class L>
constexpr std::size_t fast_scratch_size() {
  if constexpr (L::desc.kind == LayerKind::conv_transpose2d) {
    constexpr std::size_t direct = decoder_detail::ConvTPlan<L>::scratch_size;
    if constexpr (decoder_detail::winograd_chosen<float, L>()) {
      constexpr std::size_t winograd = decoder_detail::WinogradOf<L>::scratch_size;
      return winograd > direct ? winograd : direct;
    }
    return direct;
  } else {
    return 1;
  }
}

// ---------------------------------------------------------------- reference path

template <class T, class L>
void layer_forward_reference(const T* x, T* y) {
  decoder_detail::check_layer<L>();
  constexpr auto A = L::desc.activation;
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    for (std::size_t o = 0; o < out; ++o) {
      T acc = T(L::bias[o]);
      for (std::size_t i = 0; i < in; ++i) acc += T(L::weight[o * in + i]) * x[i];
      y[o] = decoder_detail::activate<A>(acc);
    }
  } else {
    using G = decoder_detail::ConvT<L>;
    for (int co = 0; co < G::co; ++co)
      for (int oy = 0; oy < G::oh; ++oy)
        for (int ox = 0; ox < G::ow; ++ox) {
          T acc = T(L::bias[co]);
          for (int ci = 0; ci < G::ci; ++ci)
            for (int ky = 0; ky < G::k; ++ky) {
              const int ty = oy + G::p - ky;  // = iy * s when input row iy scatters onto oy via ky
              if (ty < 0 || ty % G::s != 0 || ty / G::s >= G::ih) continue;
              for (int kx = 0; kx < G::k; ++kx) {
                const int tx = ox + G::p - kx;
                if (tx < 0 || tx % G::s != 0 || tx / G::s >= G::iw) continue;
                acc += T(L::weight[G::w_index(ci, co, ky, kx)]) *
                       x[(static_cast<std::size_t>(ci) * G::ih + ty / G::s) * G::iw + tx / G::s];
              }
            }
          y[(static_cast<std::size_t>(co) * G::oh + oy) * G::ow + ox] = decoder_detail::activate<A>(acc);
        }
  }
}

// dy := act'(y) dy in place, act' expressed through the layer's output y (the first half of a VJP).
template <class T, class L>
void layer_activation_vjp(const T* y, T* dy) {
  constexpr auto A = L::desc.activation;
  constexpr std::size_t out_size = L::desc.out.size();
  for (std::size_t o = 0; o < out_size; ++o) dy[o] = decoder_detail::activation_vjp<A>(y[o], dy[o]);
}

// dx = W^T d for the pre-activation cotangent d (act' already applied: the second half of a VJP).
template <class T, class L>
void layer_input_vjp_reference(const T* d, T* dx) {
  decoder_detail::check_layer<L>();
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
    for (std::size_t i = 0; i < in; ++i) {
      T acc = T(0);
      for (std::size_t o = 0; o < out; ++o) acc += T(L::weight[o * in + i]) * d[o];
      dx[i] = acc;
    }
  } else {
    // dx[ci][iy][ix] = sum_{co,ky,kx} W[ci][co][ky][kx] d[co][iy*s - p + ky][ix*s - p + kx]: a strided
    // convolution of the output cotangent with the same kernel.
    using G = decoder_detail::ConvT<L>;
    for (int ci = 0; ci < G::ci; ++ci)
      for (int iy = 0; iy < G::ih; ++iy)
        for (int ix = 0; ix < G::iw; ++ix) {
          T acc = T(0);
          for (int co = 0; co < G::co; ++co)
            for (int ky = 0; ky < G::k; ++ky) {
              const int oy = iy * G::s - G::p + ky;
              if (oy < 0 || oy >= G::oh) continue;
              for (int kx = 0; kx < G::k; ++kx) {
                const int ox = ix * G::s - G::p + kx;
                if (ox < 0 || ox >= G::ow) continue;
                acc += T(L::weight[G::w_index(ci, co, ky, kx)]) *
                       d[(static_cast<std::size_t>(co) * G::oh + oy) * G::ow + ox];
              }
            }
          dx[(static_cast<std::size_t>(ci) * G::ih + iy) * G::iw + ix] = acc;
        }
  }
}

template <class T, class L>
void layer_vjp_reference(const T* y, T* dy, T* dx) {
  layer_activation_vjp<T, L>(y, dy);
  layer_input_vjp_reference<T, L>(dy, dx);
}

// ---------------------------------------------------------------- fast path

template <class T, class L>
void layer_forward_fast(const T* x, T* y, T* scratch) {
  decoder_detail::check_packed_layer<L>();
  constexpr auto A = L::desc.activation;
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    (void)scratch;
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
    if constexpr (std::is_same_v<T, float> && decoder_detail::unpinned_float_kernels) {
      decoder_detail::fc_dot_vector<in, out>(fast_fc_weights<L>(), x, y);
      for (std::size_t o = 0; o < out; ++o)
        y[o] = decoder_detail::activate_fast<A>(scale_fc_row<T, L>(y[o], o) + L::bias[o]);
      return;
    }
#endif
    // Each dot product in `lanes` independent partial sums (a fixed order, so still deterministic):
    // a single running sum is a serial dependency chain the compiler may not reorder.
    constexpr std::size_t lanes = 16, whole = in / lanes * lanes;
    for (std::size_t o = 0; o < out; ++o) {
      const auto* w = fast_fc_weights<L>() + o * in;
      T part[lanes];
      for (std::size_t l = 0; l < lanes; ++l) part[l] = T(0);
      for (std::size_t i = 0; i < whole; i += lanes)
        for (std::size_t l = 0; l < lanes; ++l) part[l] += T(w[i + l]) * x[i + l];
      T acc = T(0);
      for (std::size_t i = whole; i < in; ++i) acc += T(w[i]) * x[i];
      for (std::size_t l = 0; l < lanes; ++l) acc += part[l];
      y[o] = decoder_detail::activate<A>(scale_fc_row<T, L>(acc, o) + T(L::bias[o]));
    }
  } else {
    using G = decoder_detail::ConvT<L>;
    using P = decoder_detail::ConvTPlan<L>;
    T* padded = scratch;                // ci planes of Hp*Wp (+ tail), zero outside the input
    T* phase_out = scratch + P::fwd_padded;  // group x co planes of fwd_n
    // Each value of the padded copy written once: the input inside, zeros around it and in the tail.
    for (int ci = 0; ci < G::ci; ++ci)
      for (int r = 0; r < P::Hp; ++r) {
        T* dst = padded + (static_cast<std::size_t>(ci) * P::Hp + r) * P::Wp;
        const int iy = r - P::lo;
        if (iy < 0 || iy >= G::ih) {
          for (int c = 0; c < P::Wp; ++c) dst[c] = T(0);
          continue;
        }
        const T* src = x + (static_cast<std::size_t>(ci) * G::ih + iy) * G::iw;
        for (int c = 0; c < P::lo; ++c) dst[c] = T(0);
        for (int ix = 0; ix < G::iw; ++ix) dst[P::lo + ix] = src[ix];
        for (int c = P::lo + G::iw; c < P::Wp; ++c) dst[c] = T(0);
      }
    for (std::size_t i = static_cast<std::size_t>(G::ci) * P::Hp * P::Wp; i < P::fwd_padded; ++i) padded[i] = T(0);
    if constexpr (decoder_detail::winograd_chosen<T, L>()) {
      decoder_detail::conv_t_forward_winograd<T, L>(padded, y, scratch);
      return;
    }
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
    if constexpr (std::is_same_v<T, float> && P::fwd_one_channel) {
      // Every phase at once into phase_out's planes, then each group's output as below.
      constexpr std::size_t plane = P::fwd_n;
      decoder_detail::conv_t_one_channel_forward_vector<G::ci, P::taps, P::phases, P::one_channel_row_count,
                                                        P::one_channel_cols, P::fwd_range, P::one_channel_row_offset,
                                                        P::one_channel_slot>(
          phase_out, plane, padded, static_cast<std::ptrdiff_t>(P::Hp) * P::Wp, std::data(L::forward_weights));
      [&]<std::size_t... R>(std::index_sequence<R...>) {
        (decoder_detail::conv_t_forward_epilogue<T, L, R>(y, phase_out + R * P::group * plane), ...);
      }(std::make_index_sequence<P::phases / P::group>{});
      return;
    }
#endif
    [&]<std::size_t... R>(std::index_sequence<R...>) {
      (decoder_detail::conv_t_forward_group<T, L, R>(y, padded, phase_out, std::make_index_sequence<P::group>{}), ...);
    }(std::make_index_sequence<P::phases / P::group>{});
  }
}

template <class T, class L>
void layer_input_vjp_fast(const T* d, T* dx, T* scratch) {
  decoder_detail::check_packed_layer<L>();
  if constexpr (L::desc.kind == LayerKind::fully_connected) {
    (void)scratch;
    constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
    if constexpr (std::is_same_v<T, float> && decoder_detail::unpinned_float_kernels) {
      if constexpr (Int16RowLayer<L>) {
        decoder_detail::fc_vjp_vector<in, out>(std::data(L::row_weights), d, dx, std::data(L::row_scale));
      } else {
        decoder_detail::fc_vjp_vector<in, out>(std::data(L::weight), d, dx);
      }
      return;
    }
#endif
    // dx += d_o W[o, :] over o in order: contiguous rows, no gather. Four rows per pass over dx, each
    // dx[i] still summed o = 0, 1, 2, ... with one rounding per product and per sum (the same bits as one
    // row per pass), but loaded and stored once per four rows: on a Cortex-M7 (no FMA contraction in
    // the pinned build) 3.5 instead of 5 instructions per multiply-add.
    for (std::size_t i = 0; i < in; ++i) dx[i] = T(0);
    constexpr std::size_t rows = 4, whole_rows = out / rows * rows;
    for (std::size_t o = 0; o < whole_rows; o += rows) {
      const auto* w0 = fast_fc_weights<L>() + o * in;
      const auto *w1 = w0 + in, *w2 = w1 + in, *w3 = w2 + in;
      const T d0 = scale_fc_row<T, L>(d[o], o), d1 = scale_fc_row<T, L>(d[o + 1], o + 1);
      const T d2 = scale_fc_row<T, L>(d[o + 2], o + 2), d3 = scale_fc_row<T, L>(d[o + 3], o + 3);
      for (std::size_t i = 0; i < in; ++i) {
        T acc = dx[i];
        acc += T(w0[i]) * d0;
        acc += T(w1[i]) * d1;
        acc += T(w2[i]) * d2;
        acc += T(w3[i]) * d3;
        dx[i] = acc;
      }
    }
    for (std::size_t o = whole_rows; o < out; ++o) {
      const auto* w = fast_fc_weights<L>() + o * in;
      const T d_o = scale_fc_row<T, L>(d[o], o);
      for (std::size_t i = 0; i < in; ++i) dx[i] += T(w[i]) * d_o;
    }
  } else {
    // dx[ci][iy][ix] = sum_{phase, co, tap} W d[co][s a + py][s b + px] with (a, b) the phase
    // coordinates that tap maps onto (iy, ix): in padded flattened coordinates m, the phase's
    // cotangent is read at m - shift_t, a shifted GEMM over the cotangent planes.
    using G = decoder_detail::ConvT<L>;
    using P = decoder_detail::ConvTPlan<L>;
    if constexpr (decoder_detail::winograd_chosen<T, L>()) {
      decoder_detail::conv_t_input_vjp_winograd<T, L>(d, dx, scratch);
      return;
    }
    T* planes = scratch;                                                          // co planes of vjp_ds
    T* dpad = scratch + static_cast<std::size_t>(P::vjp_group) * G::co * P::vjp_ds;  // ci planes of vjp_n
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
    if constexpr (std::is_same_v<T, float> && P::vjp_phases_fused) {
      // Every phase's cotangent planes first (zero outside its values), then one GEMM over all phases.
      constexpr std::size_t phase_stride = static_cast<std::size_t>(G::co) * P::vjp_ds;
      for (std::size_t i = 0; i < P::phases * phase_stride; ++i) planes[i] = T(0);
      std::array<std::array<int, P::taps>, P::phases> back{};
      for (int f = 0; f < P::phases; ++f) {
        const auto& ph = P::plan[f];
        for (int t = 0; t < P::taps; ++t) back[f][t] = -ph.shift[t];
        for (int co = 0; co < G::co; ++co)
          for (int a = 0; a < ph.rows; ++a) {
            const T* src = d + (static_cast<std::size_t>(co) * G::oh + G::s * a + ph.py) * G::ow + ph.px;
            T* dst = planes + f * phase_stride + static_cast<std::size_t>(co) * P::vjp_ds + P::vjp_front + a * P::Wp;
            for (int b = 0; b < ph.cols; ++b) dst[b] = src[G::s * b];
          }
      }
      decoder_detail::shifted_gemm_phases_vector<G::ci, G::co, P::taps, P::vjp_range, P::block_j, P::phases, P::taps,
                                                 G::ci * P::taps>(
          dpad + P::vjp_first, P::vjp_n, planes + P::vjp_front + P::vjp_m0 + P::vjp_first, P::vjp_ds, phase_stride,
          std::data(L::forward_weights), back);
      for (int ci = 0; ci < G::ci; ++ci)
        for (int iy = 0; iy < G::ih; ++iy) {
          const T* src = dpad + static_cast<std::size_t>(ci) * P::vjp_n + iy * P::Wp + P::lo;
          T* dst = dx + (static_cast<std::size_t>(ci) * G::ih + iy) * G::iw;
          for (int ix = 0; ix < G::iw; ++ix) dst[ix] = src[ix];
        }
      return;
    }
#endif
    // The planes are zero outside each phase's values. Where every phase has the same rows and
    // columns, each overwrites exactly the previous one's values, so they are zeroed once.
    constexpr std::size_t planes_size = static_cast<std::size_t>(G::co) * P::vjp_ds;
    constexpr bool phases_alike = P::phases_alike;
    if constexpr (phases_alike)
      for (std::size_t i = 0; i < planes_size; ++i) planes[i] = T(0);
    [&]<std::size_t... F>(std::index_sequence<F...>) {
      (
          [&] {
            constexpr auto& ph = P::plan[F];
            if constexpr (!phases_alike)
              for (std::size_t i = 0; i < planes_size; ++i) planes[i] = T(0);
            for (int co = 0; co < G::co; ++co)
              for (int a = 0; a < ph.rows; ++a) {
                const T* src = d + (static_cast<std::size_t>(co) * G::oh + G::s * a + ph.py) * G::ow + ph.px;
                T* dst = planes + static_cast<std::size_t>(co) * P::vjp_ds + P::vjp_front + a * P::Wp;
                for (int b = 0; b < ph.cols; ++b) dst[b] = src[G::s * b];
              }
            std::array<int, P::taps> back{};
            for (int t = 0; t < P::taps; ++t) back[t] = -ph.shift[t];
            decoder_detail::shifted_gemm<T, G::ci, G::co, P::taps, P::vjp_range, P::block_j, P::taps, G::ci * P::taps>(
                dpad + P::vjp_first, P::vjp_n, planes + P::vjp_front + P::vjp_m0 + P::vjp_first, P::vjp_ds,
                std::data(L::forward_weights) + F * G::ci * G::co * P::taps, back, F > 0);
          }(),
          ...);
    }(std::make_index_sequence<P::phases>{});
    for (int ci = 0; ci < G::ci; ++ci)
      for (int iy = 0; iy < G::ih; ++iy) {
        const T* src = dpad + static_cast<std::size_t>(ci) * P::vjp_n + iy * P::Wp + P::lo;
        T* dst = dx + (static_cast<std::size_t>(ci) * G::ih + iy) * G::iw;
        for (int ix = 0; ix < G::iw; ++ix) dst[ix] = src[ix];
      }
  }
}

template <class T, class L>
void layer_vjp_fast(const T* y, T* dy, T* dx, T* scratch) {
  layer_activation_vjp<T, L>(y, dy);
  layer_input_vjp_fast<T, L>(dy, dx, scratch);
}

}  // namespace maif::kernel
