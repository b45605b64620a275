#include "int16_rows.hpp"

#include <cmath>
#include <stdexcept>

namespace maif::codegen {

Int16Rows int16_rows(const std::vector<float>& weight, std::size_t rows, std::size_t cols) {
  if (weight.size() != rows * cols) throw std::invalid_argument("int16 rows: weight count is not rows x cols");
  constexpr double q_max = 32767.0;
  constexpr int max_k = 126;  // 2^-126, the smallest normal float
  Int16Rows r;
  r.weights.resize(weight.size());
  r.scale.resize(rows);
  for (std::size_t o = 0; o < rows; ++o) {
    const float* w = &weight[o * cols];
    double m = 0;
    for (std::size_t i = 0; i < cols; ++i) {
      if (!std::isfinite(w[i])) throw std::invalid_argument("int16 rows: a weight is not finite");
      m = std::fmax(m, std::fabs(static_cast<double>(w[i])));
    }
    int k = 0;
    if (m > 0) {
      // The largest k with round(m 2^k) <= q_max, by std::frexp (m = f 2^e, f in [0.5, 1)), then
      // corrected for the rounding at the top of the range.
      int e = 0;
      std::frexp(m, &e);
      k = 15 - e;  // m 2^k in [2^14, 2^15)
      while (std::round(std::ldexp(m, k)) > q_max) --k;
      while (k < max_k && std::round(std::ldexp(m, k + 1)) <= q_max) ++k;
      if (k > max_k) k = max_k;
    }
    r.scale[o] = static_cast<float>(std::ldexp(1.0, -k));
    for (std::size_t i = 0; i < cols; ++i)
      r.weights[o * cols + i] = static_cast<std::int16_t>(std::lround(std::ldexp(static_cast<double>(w[i]), k)));
  }
  return r;
}

}  // namespace maif::codegen
