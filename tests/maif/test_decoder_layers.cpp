// Every decoder layer kind of the MAIF kernel, both paths, in double: the input-VJP against central
// finite differences of <w, y(x)>, the adjoint identity <J v, w> = <v, J^T w> on the linear part, and
// the fast path against the reference.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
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
// The one-output-channel forward (every phase in one pass) is what the float tests of ConvTRowsCo1 run
// in the AVX2/AVX-512 builds.
static_assert(maif::kernel::decoder_detail::ConvTPlan<ConvTRowsCo1>::fwd_one_channel ==
              maif::kernel::decoder_detail::unpinned_build);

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

// The Winograd layers (float only: double runs the direct GEMM): the fast path against the float
// reference, forward and input-VJP, and the adjoint identity of the fast path's linear part, both in
// float, its sums taken in double.
template <class L>
struct WithoutWinograd : L {  // the override conv_t_bench uses to time the direct path of the same layer
  static constexpr bool winograd = false;
};
template <class L>
struct WithWinograd : L {  // and Winograd on a layer the size rule leaves direct
  static constexpr bool winograd = true;
};

TEST_CASE_TEMPLATE("decoder layer: the Winograd fast path computes the float reference's values", L, ConvTWinograd,
                   ConvTWinogradTanh, WithWinograd<ConvTRowPairs>) {
  static_assert(maif::kernel::decoder_detail::winograd_chosen<float, L>() ==
                maif::kernel::decoder_detail::unpinned_build);  // the builds with AVX2 do run it here
  static_assert(!maif::kernel::decoder_detail::winograd_chosen<float, WithoutWinograd<L>>());
  static_assert(!maif::kernel::decoder_detail::winograd_chosen<double, L>());
  static_assert(!maif::kernel::decoder_detail::winograd_chosen<float, ConvTRowPairs>());  // too narrow for the rule
  check_fast_equals_reference_float<L>();
  using Lin = maif::test::Linearised<L>;
  std::vector<float> v(in_size<L>), w(out_size<L>), zero(in_size<L>, 0.0f);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = maif::test::seeded_uniform(51, i);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = maif::test::seeded_uniform(52, i);
  const auto jv = forward<DecoderPath::fast, Lin, float>(v), b = forward<DecoderPath::fast, Lin, float>(zero);
  const auto jtw = vjp<DecoderPath::fast, Lin, float>(jv, w);
  double lhs = 0, rhs = 0, scale = 0;
  for (std::size_t i = 0; i < jv.size(); ++i) {
    lhs += (double(jv[i]) - b[i]) * w[i];
    scale += std::fabs((double(jv[i]) - b[i]) * w[i]);
  }
  for (std::size_t i = 0; i < v.size(); ++i) rhs += double(v[i]) * jtw[i];
  CHECK(std::fabs(lhs - rhs) <= 1e-5 * scale);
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
