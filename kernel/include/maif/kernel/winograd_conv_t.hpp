#pragma once
// Winograd F(2x2, 2x2) for the fast path's transposed convolutions (decoder_layers.hpp), in the
// unpinned float builds only (decoder_vector.hpp's unpinned_build: x86-64 with AVX2 or AVX-512 and
// vector extensions; no golden trace pins their bits).
//
// Why: a 4x4 stride-2 transposed convolution splits into 4 output phases, each a 2x2-tap correlation
// of the input (ConvTPlan). The direct shifted GEMM spends 4 multiply-adds per output value, input
// channel and output channel. Winograd's minimal filtering algorithm F(2, 2) computes two outputs of a
// 2-tap correlation with 3 products instead of 4; nested over rows and columns, F(2x2, 2x2) computes a
// 2x2 output tile with 9 instead of 16, 1.78x fewer multiply-adds, for the price of a transform of
// each input tile and each output tile (additions only: every coefficient below is 0 or +-1, so the
// transforms add at most a few roundings per value and need no scaling).
//
// One tile of a phase: outputs o(2m + i, 2n + j), i, j in {0, 1}, from the 3x3 input patch d
// (rows 2m + r, columns 2n + c of the phase's reading window), with g the phase's 2x2 taps
// g[dy][dx] (weight of input (a + dy, b + dx) for output (a, b)):
//   input transform   V = B^T d B,  B^T = [1 -1 0; 0 1 0; 0 -1 1]
//   weight transform  U = G g G^T,  G   = [1 0; 1 1; 0 1]
//   products          M_uv = sum over input channels of U_uv V_uv: 9 GEMMs, one per point (u, v),
//                     over a chunk of tiles at a time (shifted_gemm with one tap, no shift)
//   output transform  o = A^T M A,  A^T = [1 1 0; 0 1 1]
// The input-VJP is the adjoint: for each phase, the correlation of the phase's cotangent plane with
// the flipped taps (whose U is U with its points reversed, U'_uv = U_(2-u)(2-v)), summed over the
// phases in the transformed domain (the 9 GEMMs accumulate across phases), then one output transform.
//
// The weight transform runs per call, from the packed forward weights (layer_desc.hpp: one copy of the
// weights, as every fast-path build): 9 x co x ci values per phase, additions only, ~1 % of a call's
// work on the layers this is chosen for. The sums run in another order than the direct path's, so the
// results agree with it (and with the reference path) to rounding, as the direct fast path does.
//
// This header holds the geometry and the transforms; decoder_layers.hpp's fast path runs the GEMMs
// (conv_t_forward_winograd, conv_t_input_vjp_winograd) on the layers it chooses (winograd_chosen there).
#include <array>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "maif/kernel/decoder_vector.hpp"

namespace maif::kernel::decoder_detail {

template <class L, class G, class P>
struct WinogradConvT {
  // The geometry F(2x2, 2x2) handles: 2x2 taps per phase, every phase the same even size.
  static constexpr bool shape_ok = [] {
    if (G::k != 4 || G::s != 2 || G::p != 1 || P::taps != 4) return false;
    if (G::oh != 2 * G::ih || G::ow != 2 * G::iw || G::ih % 2 != 0 || G::iw % 2 != 0) return false;
    for (const auto& ph : P::plan)
      if (ph.rows != G::ih || ph.cols != G::iw) return false;
    return true;
  }();

  // A phase's taps as (dy, dx) in {0, 1}^2 from its reading window's origin (base_y, base_x) in input
  // coordinates: output (a, b) of phase f reads input (a + base_y + dy, b + base_x + dx).
  struct PhaseTaps {
    int base_y = 0, base_x = 0;
    std::array<int, 4> slot{};  // slot[2 * dy + dx]: the packed weights' slot of that tap
  };
  static constexpr std::array<PhaseTaps, 4> taps = [] {
    std::array<PhaseTaps, 4> out{};
    for (int f = 0; f < 4; ++f) {
      const auto& ph = P::plan[f];
      int by = 1 << 20, bx = 1 << 20;
      for (int t = 0; t < 4; ++t) {
        const int oy = G::tap_offset(ph.py, ph.ky[t]), ox = G::tap_offset(ph.px, ph.kx[t]);
        by = oy < by ? oy : by;
        bx = ox < bx ? ox : bx;
      }
      out[f].base_y = by;
      out[f].base_x = bx;
      for (int t = 0; t < 4; ++t) {
        const int dy = G::tap_offset(ph.py, ph.ky[t]) - by, dx = G::tap_offset(ph.px, ph.kx[t]) - bx;
        out[f].slot[2 * dy + dx] = t;
      }
    }
    return out;
  }();

  // The forward transforms a row phase's two column phases together (transform_input's v_right): the
  // phase px = 1 reads the same rows one column right of px = 0.
  static constexpr bool column_phases_pair = [] {
    for (int py = 0; py < 2; ++py)
      if (taps[2 * py + 1].base_y != taps[2 * py].base_y || taps[2 * py + 1].base_x != taps[2 * py].base_x + 1)
        return false;
    return true;
  }();

  static constexpr int tile_rows = G::ih / 2, tile_cols = G::iw / 2;  // per phase (forward) and per dx plane (VJP)
  static constexpr int tiles = tile_rows * tile_cols;
  // Tiles are processed a chunk of tile rows at a time, through transform, GEMMs and output transform,
  // so that the chunk's transformed values stay close to the core: the whole plane's (9/4 of the
  // input's size, per phase) streamed through L2 and made the input transform alone 2.5x slower. A
  // chunk is one GEMM register block of tiles where the rows allow (block_j: 32 tiles with AVX-512;
  // measured on the paper decoder's third layer: 16-tile chunks slow its GEMMs by a third, 64 and 128
  // are no faster).
  static constexpr int chunk_rows = [] {
    int r = tile_cols >= P::block_j ? 1 : P::block_j / tile_cols;
    while (r > 1 && tile_rows % r != 0) --r;
    return r;
  }();
  static constexpr int chunk_tiles = chunk_rows * tile_cols;
  static constexpr int chunks = tile_rows / chunk_rows;
  static constexpr int half_block = P::block_j / 2;
  static constexpr bool chunks_ok = tile_rows % chunk_rows == 0 && chunk_tiles % half_block == 0;
  static constexpr JRange range{1, 0, chunk_tiles};
  // The values between two points of a chunk buffer ([point][channel][chunk tile]): one cache line more
  // than its channels' tiles, so that the 9 points' stores and loads, which the transforms make
  // together, are not a multiple of 4 KB apart (which the core takes for a store-to-load dependence).
  static constexpr std::size_t point_stride(int channels) { return static_cast<std::size_t>(channels) * chunk_tiles + 16; }

  // The forward reads the padded input (ConvTPlan: ci planes of Hp x Wp, input at (lo, lo)).
  static constexpr bool forward_in_bounds = [] {
    for (const auto& t : taps) {
      const int r0 = t.base_y + P::lo, c0 = t.base_x + P::lo;
      if (r0 < 0 || c0 < 0 || r0 + 2 * (tile_rows - 1) + 2 >= P::Hp || c0 + 2 * (tile_cols - 1) + 2 >= P::Wp)
        return false;
    }
    return true;
  }();
  // The VJP reads each phase's cotangent plane with a zero border of one value (rows + 2 x cols + 2).
  static constexpr int dp_h = G::ih + 2, dp_w = G::iw + 2;
  static constexpr bool vjp_in_bounds = [] {
    for (const auto& t : taps) {
      const int r0 = 1 - t.base_y - 1, c0 = 1 - t.base_x - 1;  // flipped taps: window origin -(base + 1), then the border
      if (r0 < 0 || c0 < 0 || r0 + 2 * (tile_rows - 1) + 2 >= dp_h || c0 + 2 * (tile_cols - 1) + 2 >= dp_w) return false;
    }
    return true;
  }();

  static constexpr std::size_t u_size = 4 * 9 * static_cast<std::size_t>(G::co) * G::ci;  // every phase's U
  // The forward stages the s = 2 phases of one row phase (their chunk rows) before writing them out
  // interleaved, with bias and activation: y's rows are then written contiguously.
  static constexpr std::size_t stage_plane = 2 * static_cast<std::size_t>(chunk_rows) * G::iw;  // per channel
  static constexpr std::size_t fwd_size =
      P::fwd_padded + u_size + 9 * (2 * point_stride(G::ci) + point_stride(G::co)) + 2 * G::co * stage_plane;
  // The VJP keeps every phase's bordered cotangent plane (the chunks run over the phases inside).
  static constexpr std::size_t vjp_size =
      4 * static_cast<std::size_t>(G::co) * dp_h * dp_w + 1 + u_size + 9 * (point_stride(G::ci) + point_stride(G::co));
  static constexpr std::size_t scratch_size = fwd_size > vjp_size ? fwd_size : vjp_size;

  // U = G g G^T of phase f into u ([point][co][ci]).
  template <class T>
  static void transform_weights(int f, T* u) {
    constexpr std::size_t plane = static_cast<std::size_t>(G::co) * G::ci;
    const auto& s = taps[f].slot;
    const float* w = std::data(L::forward_weights) + static_cast<std::size_t>(f) * plane * 4;
    for (std::size_t oi = 0; oi < plane; ++oi) {
      const T g00 = T(w[oi * 4 + s[0]]), g01 = T(w[oi * 4 + s[1]]);
      const T g10 = T(w[oi * 4 + s[2]]), g11 = T(w[oi * 4 + s[3]]);
      const T r0 = g00 + g01, r1 = g10 + g11;
      u[0 * plane + oi] = g00;
      u[1 * plane + oi] = r0;
      u[2 * plane + oi] = g01;
      u[3 * plane + oi] = g00 + g10;
      u[4 * plane + oi] = r0 + r1;
      u[5 * plane + oi] = g01 + g11;
      u[6 * plane + oi] = g10;
      u[7 * plane + oi] = r1;
      u[8 * plane + oi] = g11;
    }
  }

  // V = B^T d B of the tiles of tile rows [m0, m0 + chunk_rows) of `channels` planes (row stride
  // `stride`, plane stride `plane`, tile (m, n)'s patch at src[(r0 + 2m) * stride + c0 + 2n]) into v
  // ([point][channel][chunk tile]); with `v_right`, also the tiles of the patches one column to the
  // right (origin c0 + 1) into it: the forward's two column phases of one row phase read such patches,
  // and share the rows' transform and their split into even and odd columns.
  template <class T>
  static void transform_input(const T* __restrict src, std::ptrdiff_t plane, int stride, int r0, int c0, int channels,
                              int m0, T* __restrict v, T* __restrict v_right) {
    const std::size_t point = point_stride(channels);
    for (int c = 0; c < channels; ++c) {
      const T* __restrict base = src + c * plane + (r0 + 2 * m0) * stride + c0;
      const std::size_t at = static_cast<std::size_t>(c) * chunk_tiles;
      for (int m = 0; m < chunk_rows; ++m) {
        const T* __restrict d0 = base + 2 * m * stride;
        const T* __restrict d1 = d0 + stride;
        const T* __restrict d2 = d1 + stride;
        T* __restrict o = v + at + m * tile_cols;
        T* __restrict o_right = v_right ? v_right + at + m * tile_cols : nullptr;
        int n = 0;
#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
        if constexpr (std::is_same_v<T, float>) n = transform_row_vector(d0, d1, d2, o, o_right, point);
#endif
        for (; n < tile_cols; ++n) {
          transform_patch(d0 + 2 * n, d1 + 2 * n, d2 + 2 * n, o + n, point);
          if (o_right) transform_patch(d0 + 2 * n + 1, d1 + 2 * n + 1, d2 + 2 * n + 1, o_right + n, point);
        }
      }
    }
  }

  // B^T d B of the 3x3 patch whose rows start at d0, d1, d2, into o[k * point] for the points k.
  template <class T>
  static void transform_patch(const T* d0, const T* d1, const T* d2, T* o, std::size_t point) {
    // rows: t0 = d0 - d1, t1 = d1, t2 = d2 - d1 (per column of the patch); then the columns
    const T t00 = d0[0] - d1[0], t01 = d0[1] - d1[1], t02 = d0[2] - d1[2];
    const T t10 = d1[0], t11 = d1[1], t12 = d1[2];
    const T t20 = d2[0] - d1[0], t21 = d2[1] - d1[1], t22 = d2[2] - d1[2];
    o[0 * point] = t00 - t01;
    o[1 * point] = t01;
    o[2 * point] = t02 - t01;
    o[3 * point] = t10 - t11;
    o[4 * point] = t11;
    o[5 * point] = t12 - t11;
    o[6 * point] = t20 - t21;
    o[7 * point] = t21;
    o[8 * point] = t22 - t21;
  }

#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE)
  // The input transform of one row of tiles, float_lanes tiles at a time (transform_patch's operations
  // on each value, so the same results): the rows' transform on whole vectors, then the patch columns
  // 2n, 2n + 1, 2n + 2 (and 2n + 3 for o_right) of float_lanes tiles are the even and odd lanes of two
  // vectors and of the two one float on, split by shuffles. Reads columns up to 2 tile_cols + 1 from the
  // origin, one more than the patches without o_right need (in an odd lane, dropped): the callers' planes
  // are followed by more of the scratch. Returns the tiles done.
  static int transform_row_vector(const float* d0, const float* d1, const float* d2, float* o, float* o_right,
                                  std::size_t point) {
    constexpr int lanes = float_lanes;
    int n = 0;
    for (; n + lanes <= tile_cols; n += lanes) {
      const float* p0 = d0 + 2 * n;
      const float* p1 = d1 + 2 * n;
      const float* p2 = d2 + 2 * n;
      // Rows first (t0 = d0 - d1, t1 = d1, t2 = d2 - d1), on the four vectors each row's patches read.
      float_vector t[3][4];
      for (int h = 0; h < 4; ++h) {
        const int x = (h & 1) * lanes + (h >> 1) * 2;  // lo, hi, lo + 2, hi + 2
        const float_vector r1 = load_vector(p1 + x);
        t[0][h] = load_vector(p0 + x) - r1;
        t[1][h] = r1;
        t[2][h] = load_vector(p2 + x) - r1;
      }
      for (int u = 0; u < 3; ++u) {
        const float_vector even = even_lanes(t[u][0], t[u][1]), odd = odd_lanes(t[u][0], t[u][1]);
        const float_vector next = even_lanes(t[u][2], t[u][3]);
        store_vector(o + (3 * u + 0) * point + n, even - odd);
        store_vector(o + (3 * u + 1) * point + n, odd);
        store_vector(o + (3 * u + 2) * point + n, next - odd);
        if (o_right) {
          const float_vector next_odd = odd_lanes(t[u][2], t[u][3]);
          store_vector(o_right + (3 * u + 0) * point + n, odd - next);
          store_vector(o_right + (3 * u + 1) * point + n, next);
          store_vector(o_right + (3 * u + 2) * point + n, next_odd - next);
        }
      }
    }
    return n;
  }
#endif

  // o = A^T M A of every tile of the chunk, for `channels` channels of m ([point][channel][chunk tile],
  // `point` values per point): tile (tm, tn)'s 2x2 outputs at out[c * channel_stride + (2 tm + i) *
  // row_stride + 2 tn + j]. Rows of tiles at a time, so that the loads run along the tiles and the
  // stores along the output rows (the compiler vectorises both, pairing each row's two columns).
  template <class T>
  static void transform_output(const T* __restrict m, std::size_t point, int channels, T* __restrict out,
                               std::size_t channel_stride, int row_stride) {
    for (int c = 0; c < channels; ++c)
      for (int tm = 0; tm < chunk_rows; ++tm) {
        const T* __restrict p = m + static_cast<std::size_t>(c) * chunk_tiles + tm * tile_cols;
        T* __restrict r0 = out + c * channel_stride + 2 * tm * row_stride;
        T* __restrict r1 = r0 + row_stride;
        for (int tn = 0; tn < tile_cols; ++tn) {
          const T m00 = p[0 * point + tn], m01 = p[1 * point + tn], m02 = p[2 * point + tn];
          const T m10 = p[3 * point + tn], m11 = p[4 * point + tn], m12 = p[5 * point + tn];
          const T m20 = p[6 * point + tn], m21 = p[7 * point + tn], m22 = p[8 * point + tn];
          const T c0 = m00 + m10, c1 = m01 + m11, c2 = m02 + m12;  // rows 0 + 1
          const T e0 = m10 + m20, e1 = m11 + m21, e2 = m12 + m22;  // rows 1 + 2
          r0[2 * tn] = c0 + c1;
          r0[2 * tn + 1] = c1 + c2;
          r1[2 * tn] = e0 + e1;
          r1[2 * tn + 1] = e1 + e2;
        }
      }
  }
};

}  // namespace maif::kernel::decoder_detail
