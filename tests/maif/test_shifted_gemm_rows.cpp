// The transposed convolutions' shifted GEMM (decoder_layers.hpp, decoder_vector.hpp) over row ranges
// (JRange: each row's valid columns of a padded plane) against the flat range over whole padded rows:
// the same bits at every j of the rows, whatever the blocking (rows along, several rows, or two rows of
// half a vector to a register), and nothing written between the rows. The layers that take row ranges
// are in test_decoder_layers.cpp's fixtures.
#include <doctest/doctest.h>

#include <array>
#include <cstring>
#include <vector>

#include "maif/kernel/decoder_layers.hpp"
#include "test_layer_fixtures.hpp"

using namespace maif::test::fixtures;
namespace {

// A shifted GEMM over rows of a padded width (JRange{Rows, Wp, Cols} from column First; ColsOrQuarter
// 0: a quarter of the build's block, the rows that the vector kernels pair) against the same GEMM over
// the flat range: the same bits at every j of the rows, nothing written between them.
template <class T, int NO, int NI, int Rows, int Wp, int ColsOrQuarter, int First>
void check_row_range_matches_flat(bool accumulate) {
  namespace d = maif::kernel::decoder_detail;
  constexpr int J = d::ConvTPlan<ConvTK4S2>::block_j, unit = J / 2, NT = 4;
  constexpr int Cols = ColsOrQuarter > 0 ? ColsOrQuarter : J / 4;
  constexpr int flat_n = (Rows * Wp + unit - 1) / unit * unit;
  constexpr d::JRange flat{1, 0, flat_n}, rows{Rows, Wp, Cols};
  static_assert((Cols % unit == 0 || Cols == J / 4) && First + Cols <= Wp);
  const std::array<int, NT> shift{0, 1, Wp, Wp + 1};
  constexpr std::ptrdiff_t in_stride = flat_n + Wp + 1 + 64, out_stride = flat_n + 16;
  std::vector<T> in(static_cast<std::size_t>(NI * in_stride)), w(static_cast<std::size_t>(NO * NI * NT));
  std::vector<T> out_flat(static_cast<std::size_t>(NO * out_stride));
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = static_cast<T>(maif::test::seeded_uniform(51, i));
  std::vector<float> wf(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) wf[i] = static_cast<float>(maif::test::seeded_uniform(52, i));
  for (std::size_t i = 0; i < out_flat.size(); ++i) out_flat[i] = static_cast<T>(maif::test::seeded_uniform(53, i));
  std::vector<T> out_rows = out_flat;
  const std::vector<T> before = out_flat;
  d::shifted_gemm<T, NO, NI, NT, flat, J>(out_flat.data(), out_stride, in.data(), in_stride, wf.data(), shift,
                                          accumulate);
  d::shifted_gemm<T, NO, NI, NT, rows, J>(out_rows.data() + First, out_stride, in.data() + First, in_stride, wf.data(),
                                          shift, accumulate);
  int differ = 0, stray = 0;
  for (int o = 0; o < NO; ++o)
    for (int j = 0; j < out_stride; ++j) {
      const std::size_t k = static_cast<std::size_t>(o * out_stride + j);
      const int c = (j - First) % Wp;
      const bool in_rows = j >= First && j < First + (Rows - 1) * Wp + Cols && c < Cols;
      if (in_rows)
        differ += std::memcmp(&out_rows[k], &out_flat[k], sizeof(T)) != 0;
      else
        stray += std::memcmp(&out_rows[k], &before[k], sizeof(T)) != 0;
    }
  CHECK(differ == 0);
  CHECK(stray == 0);
}

}  // namespace

TEST_CASE_TEMPLATE("decoder layer: a shifted GEMM over row ranges gives the flat range's bits on the rows", T, float,
                   double) {
  for (const bool accumulate : {false, true}) {
    CAPTURE(accumulate);
    check_row_range_matches_flat<T, 2, 3, 16, 18, 16, 1>(accumulate);  // one vector a row: rows per block
    check_row_range_matches_flat<T, 8, 8, 6, 34, 32, 0>(accumulate);   // blocks along each row
    check_row_range_matches_flat<T, 2, 3, 6, 10, 0, 1>(accumulate);    // quarter-block rows, two to a vector
  }
}
