#pragma once
// AVX-512 inner loops of the integer transposed convolutions (quantized_layers_fast.hpp calls them on
// x86-64 builds with AVX-512F and VL, unless MAIF_KERNEL_PORTABLE): the 4x4, stride-2, padding-1 layers
// that mvae128 and fixture32 use, rows a multiple of 8 pixels and at most 64 wide. They compute the
// exact 64-bit sums the reference forms (quantized_layers.hpp), so the outputs are the same bits.
//
// The multiply is vpmuldq (_mm512_mul_epi32, in its masked form below): signed 32 x 32 -> 64 bits from the low half of each
// 64-bit lane, 8 products per instruction; a weight (16 or 8 bits) is broadcast, an activation or
// cotangent (32 bits) sits in the low half of a lane. The sums stay in registers across the whole
// fan-in of one output row (2 phases x width / 8 vectors), then are stored once for requantize().
//
// Forward, output row oy: phase 0 (even ox) and phase 1 (odd ox) slots j = 0..iw-1; tap kx adds
//   kx = 0: x[j + 1] to phase 1,  kx = 1: x[j] to phase 0,  kx = 2: x[j] to phase 1,  kx = 3: x[j - 1] to phase 0
// (ox = 2 ix - 1 + kx). The shifted rows are masked loads widened to 64 bits; masked-off lanes are not
// read (the row's neighbours are never touched) and give 0.
// VJP, input row iy: dx[ix] gets, from cotangent row oy = 2 iy - 1 + ky, dy[2 ix - 1 + kx]: a load of 16
// words at offset kx - 1 from 2 ix puts exactly that word in the low half of each 64-bit lane, so the
// stride-2 read needs no shuffle. Words outside the row are masked off.
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

namespace maif::kernel::quantized_avx512 {

// vpmuldq, vpmovsxdq and vpsllq in their zero-masked forms with every lane set: the unmasked intrinsics
// pass _mm512_undefined_epi32() through, which GCC 12 reports as an uninitialised read (-Wuninitialized).
inline __m512i multiply_low_halves(__m512i a, __m512i b) { return _mm512_maskz_mul_epi32(0xff, a, b); }
inline __m512i widen(__m256i v) { return _mm512_maskz_cvtepi32_epi64(0xff, v); }
inline __m512i shift_left(__m512i v, int bits) { return _mm512_maskz_sll_epi64(0xff, v, _mm_cvtsi32_si128(bits)); }

// Lanes e of `lanes` with 0 <= first + e < n, as a bit mask.
inline unsigned in_row_mask(int first, int n, int lanes) {
  const int lo = first < 0 ? -first : 0;
  const int hi = n - first < lanes ? n - first : lanes;
  if (hi <= lo) return 0;
  return ((hi >= 32 ? ~0u : (1u << hi) - 1u)) & ~((1u << lo) - 1u);
}

// 8 words of `row` (length n) from index `first`, each in the low half of a 64-bit lane, sign-extended;
// indices outside [0, n) give 0 and are not read.
inline __m512i widened_row(const std::int32_t* row, int first, int n) {
  const unsigned mask = in_row_mask(first, n, 8);
  const auto* at = reinterpret_cast<const std::int32_t*>(reinterpret_cast<std::uintptr_t>(row) +
                                                         static_cast<std::uintptr_t>(static_cast<std::intptr_t>(first) * 4));
  return widen(_mm256_maskz_loadu_epi32(static_cast<__mmask8>(mask), at));
}

// 16 words of `row` (length n) from index `first`, as loaded (no widening: vpmuldq reads the low
// halves, i.e. the words at even offsets from `first`); indices outside [0, n) give 0, unread.
inline __m512i paired_row(const std::int32_t* row, int first, int n) {
  const unsigned mask = in_row_mask(first, n, 16);
  const auto* at = reinterpret_cast<const std::int32_t*>(reinterpret_cast<std::uintptr_t>(row) +
                                                         static_cast<std::uintptr_t>(static_cast<std::intptr_t>(first) * 4));
  return _mm512_maskz_loadu_epi32(static_cast<__mmask16>(mask), at);
}

// Forward of one output row oy of one channel: `even` (ox = 2 j) and `odd` (ox = 2 j + 1), IW sums each,
// from the bias. weight(ci, ky, kx) returns the channel's weight.
template <int CI, int IH, int IW, class Weight>
void conv_t_forward_row(const std::int32_t* x, std::int64_t bias, int oy, Weight weight, std::int64_t* even,
                        std::int64_t* odd) {
  constexpr int chunks = IW / 8;
  __m512i a0[chunks], a1[chunks];
  for (int c = 0; c < chunks; ++c) a0[c] = a1[c] = _mm512_set1_epi64(bias);
  // Taps ky with (oy + 1 - ky) even: iy = (oy + 1 - ky) / 2.
  for (int ky = (oy + 1) % 2; ky < 4; ky += 2) {
    const int iy = (oy + 1 - ky) / 2;
    if (iy < 0 || iy >= IH) continue;
    for (int ci = 0; ci < CI; ++ci) {
      const std::int32_t* row = x + (static_cast<std::size_t>(ci) * IH + iy) * IW;
      const __m512i w0 = _mm512_set1_epi64(weight(ci, ky, 0)), w1 = _mm512_set1_epi64(weight(ci, ky, 1));
      const __m512i w2 = _mm512_set1_epi64(weight(ci, ky, 2)), w3 = _mm512_set1_epi64(weight(ci, ky, 3));
      for (int c = 0; c < chunks; ++c) {
        const __m512i left = widened_row(row, 8 * c - 1, IW), mid = widened_row(row, 8 * c, IW),
                      right = widened_row(row, 8 * c + 1, IW);
        a1[c] = _mm512_add_epi64(a1[c], multiply_low_halves(w0, right));
        a0[c] = _mm512_add_epi64(a0[c], multiply_low_halves(w1, mid));
        a1[c] = _mm512_add_epi64(a1[c], multiply_low_halves(w2, mid));
        a0[c] = _mm512_add_epi64(a0[c], multiply_low_halves(w3, left));
      }
    }
  }
  for (int c = 0; c < chunks; ++c) {
    _mm512_storeu_si512(even + 8 * c, a0[c]);
    _mm512_storeu_si512(odd + 8 * c, a1[c]);
  }
}

// VJP of one input row iy of channel ci: out[ix] = sum_co 2^align(co) sum_{ky,kx} W(ci, co, ky, kx)
// dy[co][2 iy - 1 + ky][2 ix - 1 + kx].
template <int CO, int OH, int OW, int IW, class Weight, class Align>
void conv_t_vjp_row(const std::int32_t* dy, int ci, int iy, Weight weight, Align align, std::int64_t* out) {
  constexpr int chunks = IW / 8;
  __m512i acc[chunks];
  for (int c = 0; c < chunks; ++c) acc[c] = _mm512_setzero_si512();
  for (int co = 0; co < CO; ++co) {
    __m512i part[chunks];
    for (int c = 0; c < chunks; ++c) part[c] = _mm512_setzero_si512();
    for (int ky = 0; ky < 4; ++ky) {
      const int oy = 2 * iy - 1 + ky;
      if (oy < 0 || oy >= OH) continue;
      const std::int32_t* row = dy + (static_cast<std::size_t>(co) * OH + oy) * OW;
      const __m512i w0 = _mm512_set1_epi64(weight(ci, co, ky, 0)), w1 = _mm512_set1_epi64(weight(ci, co, ky, 1));
      const __m512i w2 = _mm512_set1_epi64(weight(ci, co, ky, 2)), w3 = _mm512_set1_epi64(weight(ci, co, ky, 3));
      for (int c = 0; c < chunks; ++c) {
        const int base = 16 * c;  // 2 ix for the chunk's first ix
        part[c] = _mm512_add_epi64(part[c], multiply_low_halves(w0, paired_row(row, base - 1, OW)));
        part[c] = _mm512_add_epi64(part[c], multiply_low_halves(w1, paired_row(row, base, OW)));
        part[c] = _mm512_add_epi64(part[c], multiply_low_halves(w2, paired_row(row, base + 1, OW)));
        part[c] = _mm512_add_epi64(part[c], multiply_low_halves(w3, paired_row(row, base + 2, OW)));
      }
    }
    const int bits = align(co);
    for (int c = 0; c < chunks; ++c) acc[c] = _mm512_add_epi64(acc[c], shift_left(part[c], bits));
  }
  for (int c = 0; c < chunks; ++c) _mm512_storeu_si512(out + 8 * c, acc[c]);
}

}  // namespace maif::kernel::quantized_avx512
