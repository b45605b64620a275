#pragma once
// The decoders' register blocking, and the float kernels of the fast path written with GCC/Clang
// vector extensions (decoder_layers.hpp calls them; MAIF_KERNEL_PORTABLE turns them off):
//   shifted_gemm_vector  the transposed convolutions' shifted GEMM, the same sums in the same order as
//                        decoder_layers.hpp's generic shifted_gemm, so every build that has vector
//                        extensions (the pinned golden builds too) gets the same bits from it;
//   fc_dot_vector,       fully connected forward and VJP, register-blocked over rows, in the generic
//   fc_vjp_vector        loops' order of every sum (so the same values as those loops built for the
//                        same target), and a tanh without libm, which rounds differently from tanhf.
//   tanh_of_positive_part All three only in the unpinned builds (unpinned_build below): the pinned
//                        golden builds keep the generic loops.

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <utility>

namespace maif::kernel::decoder_detail {

// Output channels per register block: 8 with AVX-512's 32 vector registers (16 accumulators), 4
// with the 16 registers of AVX/SSE (8 accumulators), always a divisor of the channel count.
#if defined(__AVX512F__)
inline constexpr int max_output_block = 8;
#else
inline constexpr int max_output_block = 4;
#endif
constexpr int output_block(int n) {
  for (int b = max_output_block; b > 1; b /= 2)
    if (n % b == 0) return b;
  return 1;
}

// The AVX2 / AVX-512 builds with vector extensions (-march builds, maif_kernel_fast), where no golden
// trace pins the bits (the pinned golden builds are baseline x86-64 and Cortex-M7 and must not change):
// only there do the kernels that round differently from the generic loops run (the FC kernels and
// the tanh below, the MAIF step's partial pixel sums), and the layout choices that cost scratch memory.
#if defined(__AVX2__) && defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
inline constexpr bool unpinned_build = true;
#else
inline constexpr bool unpinned_build = false;
#endif

// The values of j a shifted GEMM computes: j = r * stride + c for r < rows, c < cols (rows = 1: the
// flat range [0, cols)). A transposed convolution's phase planes are rows of the padded width with the
// valid values in the first columns of each row; computing each row's valid columns, rather than the
// flat range over whole padded rows, skips the padding columns where a row's values fill whole blocks
// (ConvTPlan chooses). The sum of every j is the same either way.
struct JRange {
  int rows = 1;
  int stride = 0;
  int cols = 0;
};

// Whether a transposed convolution's forward computes the s phases of one output row phase before
// writing them out interleaved (contiguous rows of y; s - 1 more phase planes of scratch), rather than
// one phase at a time with strided stores. The same values either way.
inline constexpr bool interleave_phases = unpinned_build;

#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
// One vector register holds `float_lanes` floats. The accumulators are vector-typed locals, which the
// compiler keeps in registers (with plain arrays it keeps them on the stack and loads/stores them
// around every FMA).
#if defined(__AVX512F__)
inline constexpr int float_lanes = 16;
#elif defined(__AVX__)
inline constexpr int float_lanes = 8;
#else
inline constexpr int float_lanes = 4;
#endif
typedef float float_vector
    __attribute__((vector_size(float_lanes * sizeof(float)), aligned(alignof(float)), __may_alias__));

// Accumulators per register block: half the vector registers, the rest holding inputs and weights.
inline constexpr int max_accumulators = 2 * max_output_block;

// Unaligned whole-vector loads and stores through the vector type itself, not __builtin_memcpy: under
// -mprefer-vector-width=256 (GCC's default tuning for Intel AVX-512 targets, e.g. -march=native on a
// Xeon) a 64-byte memcpy is expanded into two 32-byte moves through a stack temporary, and every
// 64-byte FMA operand then reloads two 32-byte stores (a failed store-to-load forward): the decoder
// ran ~4x slower there than on AMD Zen, whose tuning moves 64 bytes at once. Same arithmetic either way.
inline float_vector load_vector(const float* p) { return *reinterpret_cast<const float_vector*>(p); }
inline void store_vector(float* p, float_vector v) { *reinterpret_cast<float_vector*>(p) = v; }
// float_lanes int16 weights (int16_rows.hpp), converted exactly to float (vpmovsxwd + vcvtdq2ps).
typedef std::int16_t int16_vector
    __attribute__((vector_size(float_lanes * sizeof(std::int16_t)), aligned(alignof(std::int16_t)), __may_alias__));
inline float_vector load_vector(const std::int16_t* p) {
  return __builtin_convertvector(*reinterpret_cast<const int16_vector*>(p), float_vector);
}
// w in every lane. Not float_vector{} + w: x + 0 is not x for x = -0, so the compiler keeps a scalar add
// on the FMA ports before every broadcast; x - 0 is x for every x (round to nearest), so this folds to a
// plain broadcast, which the FMA can take from memory. (The products differ only in the sign of a zero
// product, which never changes a sum that starts at +0.)
inline float_vector broadcast(float w) { return w - float_vector{}; }

// Lanes c .. c + float_lanes - 1 of the pair (lo, hi): the vector one would load c floats further on.
template <int C, int... I>
inline float_vector lane_shift(float_vector lo, float_vector hi, std::integer_sequence<int, I...>) {
  return __builtin_shufflevector(lo, hi, (C + I)...);
}
template <int C>
inline float_vector lane_shift(float_vector lo, float_vector hi) {
  if constexpr (C == 0) {
    return lo;
  } else {
    return lane_shift<C>(lo, hi, std::make_integer_sequence<int, float_lanes>{});
  }
}

// The even and the odd lanes of the pair (lo, hi), in order: a row of 2 float_lanes values split into
// its even and odd columns.
template <int... I>
inline float_vector even_lanes(float_vector lo, float_vector hi, std::integer_sequence<int, I...>) {
  return __builtin_shufflevector(lo, hi, (2 * I)...);
}
inline float_vector even_lanes(float_vector lo, float_vector hi) {
  return even_lanes(lo, hi, std::make_integer_sequence<int, float_lanes>{});
}
template <int... I>
inline float_vector odd_lanes(float_vector lo, float_vector hi, std::integer_sequence<int, I...>) {
  return __builtin_shufflevector(lo, hi, (2 * I + 1)...);
}
inline float_vector odd_lanes(float_vector lo, float_vector hi) {
  return odd_lanes(lo, hi, std::make_integer_sequence<int, float_lanes>{});
}

// Half a vector register, for rows of half a vector's floats: two rows (RS apart) fill one vector.
inline constexpr int half_lanes = float_lanes / 2;
typedef float half_vector
    __attribute__((vector_size(half_lanes * sizeof(float)), aligned(alignof(float)), __may_alias__));
template <int... I>
inline float_vector join_halves(const float* low, const float* high, std::integer_sequence<int, I...>) {
  return __builtin_shufflevector(*reinterpret_cast<const half_vector*>(low), *reinterpret_cast<const half_vector*>(high),
                                 I...);
}
template <int... I>
inline void split_halves(float* low, float* high, float_vector v, std::integer_sequence<int, I...>) {
  *reinterpret_cast<half_vector*>(low) = __builtin_shufflevector(v, v, I...);
  *reinterpret_cast<half_vector*>(high) = __builtin_shufflevector(v, v, (I + half_lanes)...);
}

// Vector v of a register block whose rows (RS apart) hold VR vectors each: row v / VR, vector v % VR
// within it; VR = 0: rows of half a vector, vector v the rows 2v and 2v + 1 (its low and high halves).
template <int VR, int RS>
inline float_vector load_block_vector(const float* p, int v) {
  if constexpr (VR == 0) {
    return join_halves(p + 2 * v * RS, p + (2 * v + 1) * RS, std::make_integer_sequence<int, float_lanes>{});
  } else {
    return load_vector(p + v / VR * RS + v % VR * float_lanes);
  }
}
template <int VR, int RS>
inline void store_block_vector(float* p, int v, float_vector x) {
  if constexpr (VR == 0) {
    split_halves(p + 2 * v * RS, p + (2 * v + 1) * RS, x, std::make_integer_sequence<int, half_lanes>{});
  } else {
    store_vector(p + v / VR * RS + v % VR * float_lanes, x);
  }
}

// The register blocks covering a JRange S, for OB outputs at a time: calls block.template
// operator()<JV, VR>(j0) for each block of JV vectors from j0, its rows holding VR vectors each
// (load_block_vector). Blocks of `target` vectors: JV (the build's block_j) when OB fills the
// accumulators, else more (a layer with one output channel would otherwise run two FMA chains, bound
// by their latency). A row of at least `target` vectors is cut into blocks along the row (then
// JV-wide blocks, then single vectors, for the rest of it); shorter rows are blocked several at a
// time, so that every block still fills the accumulators; rows of half a vector (an even count of
// them) two to a vector.
template <int OB, int JV, JRange S, class Block>
inline void for_each_gemm_block(Block&& block) {
  constexpr int target = OB * JV >= max_accumulators ? JV : max_accumulators / OB;
  if constexpr (S.rows > 1 && S.cols == half_lanes) {
    static_assert(S.rows % 2 == 0, "rows of half a vector come in pairs");
    constexpr int pairs = S.rows / 2, whole = pairs / target * target;
    for (int p = 0; p < whole; p += target) block.template operator()<target, 0>(2 * p * S.stride);
    for (int p = whole; p < pairs; ++p) block.template operator()<1, 0>(2 * p * S.stride);
  } else if constexpr (S.rows == 1 || S.cols / float_lanes >= target) {
    static_assert(S.cols % float_lanes == 0, "rows of whole vectors");
    constexpr int wide_j = target * float_lanes, j = JV * float_lanes;
    constexpr int wide_end = S.cols / wide_j * wide_j;
    constexpr int j_end = wide_end + (S.cols - wide_end) / j * j;  // then one vector at a time to cols
    for (int r = 0; r < S.rows; ++r) {
      const int row = r * S.stride;
      for (int j0 = 0; j0 < wide_end; j0 += wide_j) block.template operator()<target, target>(row + j0);
      for (int j0 = wide_end; j0 < j_end; j0 += j) block.template operator()<JV, JV>(row + j0);
      for (int j0 = j_end; j0 < S.cols; j0 += float_lanes) block.template operator()<1, 1>(row + j0);
    }
  } else {
    static_assert(S.cols % float_lanes == 0, "rows of whole vectors");
    constexpr int VR = S.cols / float_lanes, JR = target / VR, whole_rows = S.rows / JR * JR;
    for (int r = 0; r < whole_rows; r += JR) block.template operator()<JR * VR, VR>(r * S.stride);
    for (int r = whole_rows; r < S.rows; ++r) block.template operator()<VR, VR>(r * S.stride);
  }
}

// One register block of the shifted GEMM over PH phases: OB outputs x JV vectors of j
// (load_block_vector), at out/in/w already offset to the block's first output and j:
// out[o][j] (+)= sum over phases F, inputs i, taps t of
// w[F * phase_w_stride + o * WO + i * WI + t] * in[F * phase_stride + i * in_stride + j + shift[F][t]].
// PH = 1 is decoder_layers.hpp's shifted_gemm (the forward, and the VJP phase by phase, accumulating);
// PH > 1 runs all phases of a transposed convolution's VJP (the unpinned builds' layer_vjp_fast), the
// same additions in the same order as PH accumulating single-phase calls, but each register block loads
// and stores its accumulators once instead of once per phase: a layer with few input channels per phase
// (mvae128's last, 1 x 4 taps) was bound by those loads and stores.
template <int OB, int JV, int VR, int RS, int NI, int NT, int PH, int WO, int WI>
inline void shifted_gemm_phases_block(float* out, std::ptrdiff_t out_stride, const float* in, std::ptrdiff_t in_stride,
                                      std::ptrdiff_t phase_stride, const float* w, std::ptrdiff_t phase_w_stride,
                                      const std::array<std::array<int, NT>, PH>& shift, bool accumulate) {
  float_vector acc[OB][JV];
#pragma GCC unroll 16
  for (int ob = 0; ob < OB; ++ob)
#pragma GCC unroll 16
    for (int v = 0; v < JV; ++v)
      acc[ob][v] = accumulate ? load_block_vector<VR, RS>(out + ob * out_stride, v) : float_vector{};
  for (int f = 0; f < PH; ++f)
    for (int i = 0; i < NI; ++i) {
      const float* plane = in + f * phase_stride + i * in_stride;
      const float* wi = w + f * phase_w_stride + i * WI;
#pragma GCC unroll 16
      for (int t = 0; t < NT; ++t) {
        float_vector x[JV];
#pragma GCC unroll 16
        for (int v = 0; v < JV; ++v) x[v] = load_block_vector<VR, RS>(plane + shift[f][t], v);
#pragma GCC unroll 16
        for (int ob = 0; ob < OB; ++ob) {
          const float_vector wv = broadcast(wi[ob * WO + t]);
#pragma GCC unroll 16
          for (int v = 0; v < JV; ++v) acc[ob][v] += wv * x[v];
        }
      }
    }
#pragma GCC unroll 16
  for (int ob = 0; ob < OB; ++ob)
#pragma GCC unroll 16
    for (int v = 0; v < JV; ++v) store_block_vector<VR, RS>(out + ob * out_stride, v, acc[ob][v]);
}

// The shifted GEMM over PH phases and the j of S: blocks of OB = output_block(NO) outputs
// (for_each_gemm_block).
template <int NO, int NI, int NT, JRange S, int J, int PH, int WO, int WI>
inline void shifted_gemm_phases_vector(float* out, std::ptrdiff_t out_stride, const float* in, std::ptrdiff_t in_stride,
                                       std::ptrdiff_t phase_stride, const float* w,
                                       const std::array<std::array<int, NT>, PH>& shift, bool accumulate = false) {
  constexpr int OB = output_block(NO);
  static_assert(J % float_lanes == 0, "blocks of whole vectors");
  constexpr std::ptrdiff_t phase_w_stride = static_cast<std::ptrdiff_t>(NO) * NI * NT;
  for (int o0 = 0; o0 < NO; o0 += OB) {
    float* out_o = out + o0 * out_stride;
    const float* w_o = w + o0 * WO;
    for_each_gemm_block<OB, J / float_lanes, S>([&]<int JV, int VR>(int j0) {
      shifted_gemm_phases_block<OB, JV, VR, S.stride, NI, NT, PH, WO, WI>(out_o + j0, out_stride, in + j0, in_stride,
                                                                          phase_stride, w_o, phase_w_stride, shift,
                                                                          accumulate);
    });
  }
}

// The forward of a one-output-channel transposed convolution, every phase in one pass (the unpinned
// builds' layer_forward_fast): out[f * phase_plane + j] = sum over inputs i and phase f's slots t of
// w[f * NI * NT + i * NT + t] * in[i * in_stride + j + shift_f[t]], for the j of S (rows of whole
// vectors). Every shift the phases read is a row offset (row_offset[r], NR of them) plus a column offset
// c < NC; slot[f][r * NC + c] is phase f's slot reading it (-1: none), both offsets descending, as each
// phase's slots are. Why: with one output channel the per-phase GEMM loads one shifted (misaligned)
// vector per multiply-add; here each row offset's vectors are loaded once and the column-shifted ones
// formed from them by lane shifts, for all phases. Each output's sum runs over i, then its slots in
// order, as the per-phase GEMM's: the same bits. Reads up to a vector past each row's last value.
template <int NI, int NT, int PH, int NR, int NC, JRange S, std::array<int, NR> row_offset,
          std::array<std::array<int, NR * NC>, PH> slot>
inline void conv_t_one_channel_forward_vector(float* out, std::ptrdiff_t phase_plane, const float* in,
                                              std::ptrdiff_t in_stride, const float* w) {
  static_assert(S.cols % float_lanes == 0 && NC <= float_lanes, "rows of whole vectors");
  constexpr int V = S.cols / float_lanes;
  for (int r = 0; r < S.rows; ++r) {
    const int j0 = r * S.stride;
    float_vector acc[PH][V];
#pragma GCC unroll 16
    for (int f = 0; f < PH; ++f)
#pragma GCC unroll 16
      for (int v = 0; v < V; ++v) acc[f][v] = float_vector{};
    for (int i = 0; i < NI; ++i) {
      const float* wi = w + i * NT;
#pragma GCC unroll 4
      for (int ro = 0; ro < NR; ++ro) {
        const float* p = in + i * in_stride + j0 + row_offset[ro];
        float_vector u[V + 1];
#pragma GCC unroll 16
        for (int v = 0; v <= V; ++v) u[v] = load_vector(p + v * float_lanes);
        [&]<int... C>(std::integer_sequence<int, C...>) {
          (
              [&] {
                constexpr int c = NC - 1 - C;  // descending
                float_vector x[V];
#pragma GCC unroll 16
                for (int v = 0; v < V; ++v) x[v] = lane_shift<c>(u[v], u[v + 1]);
#pragma GCC unroll 16
                for (int f = 0; f < PH; ++f) {
                  const int t = slot[f][ro * NC + c];
                  if (t < 0) continue;
                  const float_vector wv = broadcast(wi[f * NI * NT + t]);
#pragma GCC unroll 16
                  for (int v = 0; v < V; ++v) acc[f][v] += wv * x[v];
                }
              }(),
              ...);
        }(std::make_integer_sequence<int, NC>{});
      }
    }
#pragma GCC unroll 16
    for (int f = 0; f < PH; ++f)
#pragma GCC unroll 16
      for (int v = 0; v < V; ++v) store_vector(out + f * phase_plane + j0 + v * float_lanes, acc[f][v]);
  }
}

// The float shifted_gemm (decoder_layers.hpp): the one-phase case of the above.
template <int NO, int NI, int NT, JRange S, int J, int WO, int WI>
inline void shifted_gemm_vector(float* out, std::ptrdiff_t out_stride, const float* in, std::ptrdiff_t in_stride,
                                const float* w, const std::array<int, NT>& shift, bool accumulate) {
  const std::array<std::array<int, NT>, 1> one_phase{shift};
  shifted_gemm_phases_vector<NO, NI, NT, S, J, 1, WO, WI>(out, out_stride, in, in_stride, 0, w, one_phase, accumulate);
}

// The kernels below round differently from the generic loops (another order of the sums, a tanh of
// their own): only in the unpinned builds.
inline constexpr bool unpinned_float_kernels = unpinned_build;

// tanh(max(x, 0)) in float without libm and without branches, so that a loop of it vectorises: an
// odd Taylor polynomial below 0.55 (truncated after x^15: error < 3e-8 there), else
// 1 - 2 / (e^(2x) + 1) with e^(2x) = 2^k e^r, |r| <= ln2 / 2, e^r by its Taylor polynomial to r^7
// (error < 1e-8); x is clamped at 9, where tanh is 1 in float. Within ~2e-7 of tanhf.
inline float tanh_of_positive_part(float x) {
  x = x > 0.0f ? x : 0.0f;
  x = x < 9.0f ? x : 9.0f;
  const float x2 = x * x;
  float p = -929569.0f / 638512875.0f;
  p = p * x2 + 21844.0f / 6081075.0f;
  p = p * x2 - 1382.0f / 155925.0f;
  p = p * x2 + 62.0f / 2835.0f;
  p = p * x2 - 17.0f / 315.0f;
  p = p * x2 + 2.0f / 15.0f;
  p = p * x2 - 1.0f / 3.0f;
  const float small = x + x * x2 * p;
  const float y = 2.0f * x;
  // k = round(y / ln 2) by the 1.5 * 2^23 trick (no float-int conversion, which keeps GCC from
  // if-converting, hence from vectorising, the selects below).
  const float shifted = y * 1.44269504f + 12582912.0f;
  const float kf = shifted - 12582912.0f;
  const int k = std::bit_cast<int>(shifted) - 0x4B400000;
  const float r = (y - kf * 0.693145751953125f) - kf * 1.42860682e-6f;  // ln 2 in two parts
  float e = 1.0f / 5040.0f;
  e = e * r + 1.0f / 720.0f;
  e = e * r + 1.0f / 120.0f;
  e = e * r + 1.0f / 24.0f;
  e = e * r + 1.0f / 6.0f;
  e = e * r + 0.5f;
  e = e * r + 1.0f;
  e = e * r + 1.0f;
  const float two_to_k = std::bit_cast<float>((k + 127) << 23);  // 0 <= k <= 26
  const float big = 1.0f - 2.0f / (e * two_to_k + 1.0f);
  return x < 0.55f ? small : big;
}

// The fully connected kernels keep the generic loops' order of every sum (decoder_layers.hpp): the
// forward's 16 interleaved partial sums per dot product (input i into partial sum i % 16), added in
// order at the end, and the VJP's rows in ascending order. So they differ from the pinned builds only
// by FMA contraction, as the generic loops compiled for the same target would: the MAIF step's explicit
// z update amplifies rounding differences near its stability edge (tests/golden's stability-edge test),
// so a cheaper order (a tree of shuffles for the lane sums, descending rows) is not worth its drift.
inline constexpr std::size_t fc_partial_sums = 16;

// sums[o] = w[o * IN .. o * IN + IN) . x for o < OUT, in the generic loop's order: R rows at a time
// (R independent FMA chains per partial-sum vector), x loaded once per R rows. W is float or int16
// (int16 rows, int16_rows.hpp: the caller scales each sum).
template <std::size_t IN, std::size_t OUT, class W>
inline void fc_dot_vector(const W* w, const float* x, float* sums) {
  constexpr std::size_t lanes = float_lanes, P = fc_partial_sums, LV = P / lanes, whole = IN / P * P;
  static_assert(P % lanes == 0, "the partial sums fill whole vectors");
  constexpr std::size_t R = [] {
    std::size_t r = static_cast<std::size_t>(max_accumulators) / LV;
    r = r < 8 ? r : 8;
    while (r > 1 && OUT % r != 0) r /= 2;
    return r;
  }();
  for (std::size_t o0 = 0; o0 < OUT; o0 += R) {
    float_vector acc[R][LV];
#pragma GCC unroll 8
    for (std::size_t r = 0; r < R; ++r)
#pragma GCC unroll 4
      for (std::size_t v = 0; v < LV; ++v) acc[r][v] = float_vector{};
    for (std::size_t i = 0; i < whole; i += P)
#pragma GCC unroll 4
      for (std::size_t v = 0; v < LV; ++v) {
        const float_vector xv = load_vector(x + i + v * lanes);
#pragma GCC unroll 8
        for (std::size_t r = 0; r < R; ++r) acc[r][v] += load_vector(w + (o0 + r) * IN + i + v * lanes) * xv;
      }
    for (std::size_t r = 0; r < R; ++r) {
      float part[P];
      for (std::size_t v = 0; v < LV; ++v) store_vector(part + v * lanes, acc[r][v]);
      float s = 0.0f;
      for (std::size_t i = whole; i < IN; ++i) s += static_cast<float>(w[(o0 + r) * IN + i]) * x[i];
      for (std::size_t l = 0; l < P; ++l) s += part[l];
      sums[o0 + r] = s;
    }
  }
}

// dx[i] = sum_o d[o] w[o * IN + i] for i < IN, rows in ascending o: dx held in registers, C vectors
// at a time. Rows with d[o] == 0 (a ReLU unit that was off) are skipped and their weights not even
// read: adding the zero products would not change any sum, which starts at +0. With int16 rows
// (row_scale given) row o is multiplied by d[o] row_scale[o], exactly d[o] times the dequantised row.
template <std::size_t IN, std::size_t OUT, class W>
inline void fc_vjp_vector(const W* w, const float* d, float* dx, const float* row_scale = nullptr) {
  constexpr std::size_t lanes = float_lanes, V = IN / lanes;
  constexpr std::size_t C = [] {
    std::size_t c = static_cast<std::size_t>(max_accumulators);
    while (c > 1 && V % c != 0) c /= 2;
    return c;
  }();
  for (std::size_t v0 = 0; v0 + C <= V; v0 += C) {
    float_vector acc[C];
#pragma GCC unroll 16
    for (std::size_t c = 0; c < C; ++c) acc[c] = float_vector{};
    for (std::size_t o = 0; o < OUT; ++o) {
      if (d[o] == 0.0f) continue;
      const float_vector dv = broadcast(row_scale ? d[o] * row_scale[o] : d[o]);
      const W* row = w + o * IN + v0 * lanes;
#pragma GCC unroll 16
      for (std::size_t c = 0; c < C; ++c) acc[c] += load_vector(row + c * lanes) * dv;
    }
#pragma GCC unroll 16
    for (std::size_t c = 0; c < C; ++c) store_vector(dx + (v0 + c) * lanes, acc[c]);
  }
  for (std::size_t i = V * lanes; i < IN; ++i) {
    float s = 0.0f;
    for (std::size_t o = 0; o < OUT; ++o) s += static_cast<float>(w[o * IN + i]) * (row_scale ? d[o] * row_scale[o] : d[o]);
    dx[i] = s;
  }
}
#endif  // vector extensions

}  // namespace maif::kernel::decoder_detail
