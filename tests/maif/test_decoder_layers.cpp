// Every decoder layer kind of the MAIF kernel, both paths, in double: the input-VJP against central
// finite differences of <w, y(x)>, the adjoint identity <J v, w> = <v, J^T w> on the linear part, and
// the fast path against the reference.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "maif/kernel/decoder_layers.hpp"
#include "test_layer_fixtures.hpp"

namespace {

using maif::kernel::DecoderPath;
using namespace maif::test::fixtures;

template <class L>
constexpr std::size_t in_size = L::desc.in.size();
template <class L>
constexpr std::size_t out_size = L::desc.out.size();

template <DecoderPath P, class L, class T = double>
std::vector<T> forward(const std::vector<T>& x) {
  std::vector<T> y(out_size<L>), scratch(maif::kernel::fast_scratch_size<L>());
  if constexpr (P == DecoderPath::reference) {
    maif::kernel::layer_forward_reference<T, L>(x.data(), y.data());
  } else {
    maif::kernel::layer_forward_fast<T, L>(x.data(), y.data(), scratch.data());
  }
  return y;
}

template <DecoderPath P, class L, class T = double>
std::vector<T> vjp(const std::vector<T>& y, std::vector<T> dy) {
  std::vector<T> dx(in_size<L>), scratch(maif::kernel::fast_scratch_size<L>());
  if constexpr (P == DecoderPath::reference) {
    maif::kernel::layer_vjp_reference<T, L>(y.data(), dy.data(), dx.data());
  } else {
    maif::kernel::layer_vjp_fast<T, L>(y.data(), dy.data(), dx.data(), scratch.data());
  }
  return dx;
}

std::vector<double> seeded(std::size_t n, std::uint64_t seed) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = maif::test::seeded_uniform(seed, i);
  return v;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

template <DecoderPath P, class L>
void check_vjp_by_finite_differences() {
  const std::vector<double> x = seeded(in_size<L>, 11), w = seeded(out_size<L>, 12);
  const std::vector<double> dx = vjp<P, L>(forward<P, L>(x), w);
  const double h = 1e-6;
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::vector<double> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const double fd = (dot(w, forward<P, L>(xp)) - dot(w, forward<P, L>(xm))) / (2 * h);
    worst = std::fmax(worst, std::fabs(fd - dx[i]) / (1 + std::fabs(dx[i])));
  }
  CHECK(worst < 1e-7);
}

template <DecoderPath P, class L>
void check_adjoint() {
  using Lin = maif::test::Linearised<L>;
  const std::vector<double> v = seeded(in_size<L>, 21), w = seeded(out_size<L>, 22);
  const std::vector<double> zero(in_size<L>, 0.0);
  std::vector<double> jv = forward<P, Lin>(v);
  const std::vector<double> b = forward<P, Lin>(zero);  // the bias alone
  for (std::size_t i = 0; i < jv.size(); ++i) jv[i] -= b[i];
  const double lhs = dot(jv, w);
  const double rhs = dot(v, vjp<P, Lin>(forward<P, Lin>(v), w));
  CHECK(std::fabs(lhs - rhs) <= 1e-12 * (std::fabs(lhs) + 1));
}

template <class L>
void check_fast_equals_reference() {
  const std::vector<double> x = seeded(in_size<L>, 31), w = seeded(out_size<L>, 32);
  const std::vector<double> yr = forward<DecoderPath::reference, L>(x), yf = forward<DecoderPath::fast, L>(x);
  const std::vector<double> dr = vjp<DecoderPath::reference, L>(yr, w), df = vjp<DecoderPath::fast, L>(yf, w);
  for (std::size_t i = 0; i < yr.size(); ++i) CHECK(yf[i] == doctest::Approx(yr[i]).epsilon(1e-12));
  for (std::size_t i = 0; i < dr.size(); ++i) CHECK(df[i] == doctest::Approx(dr[i]).epsilon(1e-12));
}

struct HandConvT {  // one channel in and out, 2x2 input, k2 s2 p0, weights 1..4, identity
  static constexpr maif::nets::LayerDesc desc =
      maif::nets::conv_t({1, 2, 2}, 1, 2, 2, 0, maif::nets::Activation::identity);
  static constexpr std::array<float, 4> weight{1, 2, 3, 4};
  static constexpr std::array<float, 1> bias{0.5f};
  static constexpr auto packed = maif::test::pack<desc>(weight);
  static constexpr const auto& forward_weights = packed.forward;
};

// The float fast path (vector-typed accumulators where the compiler has them) against the float
// reference: the same sums in another order, so equal to float rounding.
template <class L>
void check_fast_equals_reference_float() {
  std::vector<float> x(in_size<L>), w(out_size<L>);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = maif::test::seeded_uniform(41, i);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = maif::test::seeded_uniform(42, i);
  const auto yr = forward<DecoderPath::reference, L, float>(x), yf = forward<DecoderPath::fast, L, float>(x);
  const auto dr = vjp<DecoderPath::reference, L, float>(yr, w), df = vjp<DecoderPath::fast, L, float>(yf, w);
  float scale_y = 0, scale_d = 0;
  for (float v : yr) scale_y = std::fmax(scale_y, std::fabs(v));
  for (float v : dr) scale_d = std::fmax(scale_d, std::fabs(v));
  for (std::size_t i = 0; i < yr.size(); ++i) CHECK(std::fabs(yf[i] - yr[i]) <= 1e-5f * scale_y);
  for (std::size_t i = 0; i < dr.size(); ++i) CHECK(std::fabs(df[i] - dr[i]) <= 1e-5f * scale_d);
}

}  // namespace

#define MAIF_LAYER_TYPES                                                                                            \
  FcRelu, FcTanhRelu, FcIdentity, ConvTK4S2, ConvTK3S2Sigmoid, ConvT1x1, ConvTK5S3, ConvTK4S2NoPad, ConvTRowsCo2, \
      ConvTRowsCo8, ConvTRowsCo1, ConvTRowPairs, ConvTRowPairsCo2

// The row-range fixtures do exercise the row ranges, forward and VJP, on every build's block size.
template <class L>
constexpr bool by_rows = maif::kernel::decoder_detail::ConvTPlan<L>::fwd_range.rows > 1 &&
                         maif::kernel::decoder_detail::ConvTPlan<L>::vjp_range.rows > 1;
static_assert(by_rows<ConvTRowsCo2> && by_rows<ConvTRowsCo8> && by_rows<ConvTRowsCo1> && by_rows<ConvTRowPairs> &&
              by_rows<ConvTRowPairsCo2>);
static_assert(!by_rows<ConvTK4S2>);  // 3 x 5 input: rows of 3 columns stay flat

TEST_CASE_TEMPLATE("decoder layer: input-VJP matches central finite differences (double, both paths)", L,
                   MAIF_LAYER_TYPES) {
  check_vjp_by_finite_differences<DecoderPath::reference, L>();
  check_vjp_by_finite_differences<DecoderPath::fast, L>();
}

TEST_CASE_TEMPLATE("decoder layer: adjoint identity <J v, w> = <v, J^T w> (double, both paths)", L,
                   MAIF_LAYER_TYPES) {
  check_adjoint<DecoderPath::reference, L>();
  check_adjoint<DecoderPath::fast, L>();
}

TEST_CASE_TEMPLATE("decoder layer: the fast path computes the reference's values", L, MAIF_LAYER_TYPES) {
  check_fast_equals_reference<L>();
}

TEST_CASE_TEMPLATE("decoder layer: the float fast path computes the float reference's values", L, MAIF_LAYER_TYPES) {
  check_fast_equals_reference_float<L>();
}

TEST_CASE("decoder layer: a transposed convolution scatters each input through the kernel (hand case)") {
  // Each input pixel becomes a 2x2 block scaled by it: the definition of a stride-k transposed convolution.
  const std::vector<double> x{1, 10, 100, 1000};
  const std::vector<double> expected{1.5,   2.5,   10.5,   20.5,   3.5,   4.5,   30.5,   40.5,
                                     100.5, 200.5, 1000.5, 2000.5, 300.5, 400.5, 3000.5, 4000.5};
  CHECK(forward<DecoderPath::reference, HandConvT>(x) == expected);
  CHECK(forward<DecoderPath::fast, HandConvT>(x) == expected);
}

#if defined(__GNUC__) && !defined(MAIF_KERNEL_PORTABLE) && defined(__AVX2__)
TEST_CASE("decoder layer: the fast path's own tanh agrees with tanh to 2e-7 on [-2, 20]") {
  double worst = 0;
  for (int i = -20000; i <= 200000; ++i) {
    const float x = static_cast<float>(i) * 1e-4f;
    const double expected = x > 0 ? std::tanh(static_cast<double>(x)) : 0.0;
    worst = std::fmax(worst, std::fabs(maif::kernel::decoder_detail::tanh_of_positive_part(x) - expected));
  }
  CHECK(worst < 2e-7);
}
#endif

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
    check_row_range_matches_flat<T, 1, 4, 5, 18, 16, 1>(accumulate);   // one output: wide blocks of rows
    check_row_range_matches_flat<T, 8, 4, 8, 10, 0, 1>(accumulate);    // quarter-block rows, two to a vector
    check_row_range_matches_flat<T, 2, 3, 6, 10, 0, 0>(accumulate);    // the same with fewer pairs than a block
  }
}
