#pragma once
// maif-codegen --fc-int16-rows N: a large fully connected decoder layer's weights as int16 rows with a
// power-of-two scale per row, which the kernel's float fast path reads instead of the float weights
// (kernel/include/maif/kernel/int16_rows.hpp says why and what it changes).
//
//   row_scale[o] = 2^-k, k the largest integer with round(max_i |weight[o][i]| 2^k) <= 32767 (at most
//                  126, so the scale stays a normal float; an all-zero row gets k = 0)
//   row_weights[o * in + i] = round(weight[o][i] 2^k), ties away from zero
//
// so |row_weights * row_scale - weight| <= row_scale / 2 for every weight.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace maif::codegen {

struct Int16Rows {
  std::vector<std::int16_t> weights;  // [rows][cols], the float layout
  std::vector<float> scale;           // per row, a power of two
};

// `weight` is rows x cols, row-major (an FC layer's PyTorch layout [out, in]); every value finite.
Int16Rows int16_rows(const std::vector<float>& weight, std::size_t rows, std::size_t cols);

}  // namespace maif::codegen
