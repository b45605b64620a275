#pragma once
// A fully connected decoder layer may also carry its weights as int16 rows (maif-codegen
// --fc-int16-rows N: the layers of at least N weights; off by default):
//
//   static const std::int16_t row_weights[out * in];   row o = round(weight[o][.] / row_scale[o])
//   static const float row_scale[out];                 a power of two per row, the smallest for which
//                                                      the row's largest |weight| fits in 15 bits
//
// Why: flash. mvae128's first visual layer (FC 256 -> 2048) is 2 MiB as float, more than a 2 MB
// Cortex-M7 part holds next to the other layers; as int16 rows it is 1 MiB, and a fast-path firmware
// image links only the rows (the reference path, which keeps reading weight[], is then not linked and
// --gc-sections drops weight[]). Not for speed on the host: though the layer streams its weights from
// L3 there, halving them did not make the step faster (maif-bench, mvae128 fast step, p50 within run
// to run noise, p99 higher; bench/README.md "Int16 rows"); each 16 weights cost two more instructions
// (sign extension, conversion) before their FMA.
//
// What it changes: the fast path then computes exactly the layer whose weights are
// row_weights[k] * row_scale[o] (a float with at most 16 significant bits). Because the scale is a power
// of two, multiplying a product or a sum by it is exact (short of underflow to subnormals, which weights
// and activations of a trained layer are far from): sum_i q_i x_i scaled by row_scale equals, bit for
// bit, sum_i (q_i row_scale) x_i summed in the same order, and q (d row_scale) equals (q row_scale) d.
// Against weight[] each weight is off by at most row_scale / 2, at most 2^-15 of the row's largest |weight|.
#include <concepts>
#include <cstddef>
#include <cstdint>

namespace maif::kernel {

template <class L>
concept Int16RowLayer = requires {
  { L::row_weights[0] } -> std::same_as<const std::int16_t&>;
  { L::row_scale[0] } -> std::same_as<const float&>;
};

// The weights the fast path reads: the int16 rows when the layer has them, else weight[].
template <class L>
constexpr const auto* fast_fc_weights() {
  if constexpr (Int16RowLayer<L>) {
    return &L::row_weights[0];
  } else {
    return &L::weight[0];
  }
}

// v times row o's scale (exact: a power of two), or v itself for a layer of float weights.
template <class T, class L>
constexpr T scale_fc_row(T v, std::size_t o) {
  if constexpr (Int16RowLayer<L>) {
    return v * T(L::row_scale[o]);
  } else {
    (void)o;
    return v;
  }
}

}  // namespace maif::kernel
