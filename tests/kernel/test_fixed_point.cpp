// The fixed-point type (fixed_point.hpp): conversions, correctly rounded arithmetic (against a 128-bit
// integer reference), the sticky overflow marker, numeric_limits, and sqrt / exp / tanh against libm.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/q_formats.hpp"
#include "splitmix64.hpp"

using maif::kernel::Fixed;
using maif::kernel::multiply_as;
using maif::kernel::Q15_16;
using maif::kernel::Q4_27;
using maif::kernel::Q7_24;

namespace {

__extension__ typedef __int128 I128;  // the reference arithmetic (GCC and clang)

using maif::golden::Rng;  // splitmix64, seeded: the same draws on every run

// n / 2^shift or n / d rounded to nearest, ties away from zero, in 128 bits.
I128 reference_round_divide(I128 n, I128 d) {
  const bool negative = (n < 0) != (d < 0);
  const I128 un = n < 0 ? -n : n, ud = d < 0 ? -d : d;
  I128 q = un / ud;
  if (2 * (un % ud) >= ud) ++q;
  return negative ? -q : q;
}

template <class A, class B>
concept Multipliable = requires(A a, B b) { a * b; };
template <class A, class B>
concept Addable = requires(A a, B b) { a + b; };

template <class Q>
double lsb() {
  return std::ldexp(1.0, -Q::fraction_bits);
}

}  // namespace

TEST_CASE("fixed point: conversions are explicit only and round to nearest, ties away from zero") {
  static_assert(!std::is_convertible_v<double, Q15_16>);
  static_assert(!std::is_convertible_v<int, Q15_16>);
  static_assert(!std::is_convertible_v<Q15_16, double>);
  static_assert(!std::is_convertible_v<Q4_27, Q15_16>);
  static_assert(!Multipliable<Q15_16, double>);
  static_assert(!Addable<Q15_16, int>);
  static_assert(Multipliable<Q15_16, Q15_16>);
  CHECK(Q15_16(87).raw() == 87 * 65536);
  CHECK(Q15_16(-3).raw() == -3 * 65536);
  CHECK(Q15_16(0.001).raw() == 66);  // the 0.00100708 that made dt its own format
  CHECK(Q15_16(0.5 / 65536).raw() == 1);
  CHECK(Q15_16(-0.5 / 65536).raw() == -1);
  CHECK(Q15_16(0.49 / 65536).raw() == 0);
  CHECK(Q15_16(1.5 / 65536).raw() == 2);
  CHECK(std::abs(double(Q4_27(0.001)) - 0.001) <= 0.5 * lsb<Q4_27>());
  CHECK(std::abs(double(Q4_27(0.001)) / 0.001 - 1.0) < 4e-6);
  // Between formats: rounded once.
  CHECK(Q15_16(Q4_27::from_raw(1 << 10)).raw() == 1);   // exactly half an LSB of Q15.16: away from zero
  CHECK(Q15_16(Q4_27::from_raw(-(1 << 10))).raw() == -1);
  CHECK(Q15_16(Q4_27::from_raw((1 << 10) - 1)).raw() == 0);
  CHECK(Q7_24(Q15_16(3)).raw() == 3 << 24);
}

TEST_CASE("fixed point: out of range, NaN and Inf give the overflow marker; in range is exact") {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  CHECK(Q15_16(40000).overflowed());
  CHECK(Q15_16(32767).raw() == 32767 * 65536);
  CHECK(Q15_16(32768.0).overflowed());
  CHECK(Q15_16(nan).overflowed());
  CHECK(Q15_16(inf).overflowed());
  CHECK(Q15_16(-inf).overflowed());
  CHECK(Q7_24(Q15_16(200)).overflowed());
  CHECK_FALSE(Q15_16(-32767.99998).overflowed());
  CHECK(Q15_16(-32767.99998).raw() == -Q15_16::raw_max);  // the range is symmetric
}

TEST_CASE("fixed point: the overflow marker is sticky and reads as non-finite") {
  const Q15_16 big = Q15_16::max();
  const Q15_16 over = big + Q15_16::lsb();
  CHECK(over.overflowed());
  CHECK((-big - Q15_16::lsb()).overflowed());
  CHECK((big * Q15_16(2)).overflowed());
  CHECK((Q15_16(1) / Q15_16(0)).overflowed());
  // Every operation with the marker gives it again, whatever the other operand.
  CHECK((over * Q15_16(0)).overflowed());
  CHECK((over - over).overflowed());
  CHECK((-over).overflowed());
  CHECK((Q15_16(0) / over).overflowed());
  CHECK(sqrt(over).overflowed());
  CHECK(exp(over).overflowed());
  CHECK(tanh(over).overflowed());
  CHECK(Q7_24(over).overflowed());
  CHECK(multiply_as<Q4_27>(over, Q15_16(0)).overflowed());
  // Comparisons are false (as NaN's), so `!(x > 0)` rejects it, and isfinite() is false.
  CHECK_FALSE(over < Q15_16(0));
  CHECK_FALSE(over > Q15_16(0));
  CHECK_FALSE(over == over);
  CHECK(over != over);
  CHECK_FALSE(isfinite(over));
  CHECK(isfinite(big));
  maif::kernel::JointVector<Q15_16, 3> v = {Q15_16(1), over, Q15_16(2)};
  CHECK_FALSE(maif::kernel::all_finite(v));
  v[1] = Q15_16(0);
  CHECK(maif::kernel::all_finite(v));
}

TEST_CASE("fixed point: + - * / are correctly rounded (against a 128-bit reference, 200000 seeded draws)") {
  Rng rng{7};
  int wrong = 0, overflows_checked = 0;
  for (int k = 0; k < 200000; ++k) {
    const std::int32_t ra = rng.raw(k % 2 ? Q15_16::raw_max : 1 << 22), rb = rng.raw(k % 3 ? 1 << 20 : Q15_16::raw_max);
    const Q15_16 a = Q15_16::from_raw(ra), b = Q15_16::from_raw(rb);
    const I128 max = Q15_16::raw_max;
    auto expect = [&](Q15_16 got, I128 exact) {
      if (exact > max || exact < -max) {
        ++overflows_checked;
        wrong += got.overflowed() ? 0 : 1;
      } else {
        wrong += got.raw() == exact ? 0 : 1;
      }
    };
    expect(a + b, I128(ra) + rb);
    expect(a - b, I128(ra) - rb);
    expect(a * b, reference_round_divide(I128(ra) * rb, I128(1) << 16));
    if (rb != 0) expect(a / b, reference_round_divide(I128(ra) << 16, rb));
    // Mixed: Q4.27 x Q15.16 into Q7.24 and into Q15.16.
    const std::int32_t rc = rng.raw(Q4_27::raw_max);
    const Q4_27 c = Q4_27::from_raw(rc);
    const auto got24 = multiply_as<Q7_24>(c, b);
    const I128 exact24 = reference_round_divide(I128(rc) * rb, I128(1) << 19);
    if (exact24 > max || exact24 < -max) {
      wrong += got24.overflowed() ? 0 : 1;
    } else {
      wrong += got24.raw() == exact24 ? 0 : 1;
    }
    expect(multiply_as<Q15_16>(b, c), reference_round_divide(I128(rc) * rb, I128(1) << 27));
  }
  CHECK(wrong == 0);
  CHECK(overflows_checked > 1000);  // the draws did reach the overflow path
  // Symmetric rounding: negation commutes with the product.
  CHECK((-Q15_16::from_raw(3) * Q15_16::from_raw(1 << 15)).raw() == -(Q15_16::from_raw(3) * Q15_16::from_raw(1 << 15)).raw());
}

TEST_CASE("fixed point: the step constants are formed from dt in its own format, rounded once") {
  const Q4_27 dt(0.001);
  CHECK(multiply_as<Q15_16>(Q15_16(1000), dt) == Q15_16(1));  // dtau_max dt: exactly 1 N m per step
  CHECK(std::abs(double(multiply_as<Q4_27>(dt, Q15_16(700))) - 0.7) < 2 * lsb<Q4_27>() + 700 * 0.5 * lsb<Q4_27>());
  // Formed from a rounded Q15.16 dt instead, the same constant is 0.7 % off.
  CHECK(std::abs(double(Q15_16(1000) * Q15_16(0.001)) - 1.0) > 7e-3);
}

TEST_CASE("fixed point: numeric_limits has IEEE's meanings where they apply") {
  using L = std::numeric_limits<Q15_16>;
  static_assert(L::is_specialized && L::is_signed && !L::is_integer && L::is_exact && L::is_bounded);
  static_assert(!L::has_infinity && L::has_quiet_NaN && !L::is_modulo && L::radix == 2);
  static_assert(L::digits == 31 && L::round_style == std::round_to_nearest);
  CHECK(L::min().raw() == 1);
  CHECK(L::epsilon().raw() == 1);
  CHECK(L::max().raw() == 0x7fffffff);
  CHECK(L::lowest().raw() == -0x7fffffff);
  CHECK(L::quiet_NaN().overflowed());
  CHECK(std::numeric_limits<Q4_27>::max_exponent == 4);
}

TEST_CASE("fixed point: sqrt, exp and tanh within 1 LSB of the correctly rounded value") {
  Rng rng{11};
  double worst_sqrt = 0, worst_exp = 0, worst_tanh = 0, worst_exp27 = 0, worst_tanh27 = 0;
  for (int k = 0; k < 20000; ++k) {
    const Q15_16 x = Q15_16::from_raw(rng.raw(Q15_16::raw_max));
    const double xd = double(x);
    worst_sqrt = std::max(worst_sqrt, std::abs(double(sqrt(abs(x))) - std::sqrt(std::abs(xd))) / lsb<Q15_16>());
    const Q15_16 e = Q15_16::from_raw(rng.raw(10 << 16));  // exp's argument: |x| < 10 (exp(10) = 22026)
    // exp's series runs in Q2.30 and is scaled by 2^k: 1 LSB, or 2^-28 of the value when that is more.
    worst_exp = std::max(worst_exp, std::abs(double(exp(e)) - std::exp(double(e))) /
                                        std::max(lsb<Q15_16>(), std::ldexp(std::exp(double(e)), -28)));
    const Q15_16 t = Q15_16::from_raw(rng.raw(k % 2 ? Q15_16::raw_max : 8 << 16));
    worst_tanh = std::max(worst_tanh, std::abs(double(tanh(t)) - std::tanh(double(t))) / lsb<Q15_16>());
    const Q4_27 s = Q4_27::from_raw(rng.raw(2 << 27));
    worst_exp27 = std::max(worst_exp27, std::abs(double(exp(s)) - std::exp(double(s))) /
                                            std::max(lsb<Q4_27>(), std::ldexp(std::exp(double(s)), -28)));
    worst_tanh27 = std::max(worst_tanh27, std::abs(double(tanh(s)) - std::tanh(double(s))) / lsb<Q4_27>());
  }
  MESSAGE("worst error in LSB (exp: in max(LSB, 2^-28 e^x)): sqrt " << worst_sqrt << ", exp " << worst_exp << ", tanh " << worst_tanh
                                      << "; Q4.27 exp " << worst_exp27 << ", tanh " << worst_tanh27);
  CHECK(worst_sqrt <= 0.5);  // sqrt is correctly rounded
  CHECK(worst_exp <= 1.0);
  CHECK(worst_tanh <= 1.0);
  CHECK(worst_exp27 <= 1.0);
  CHECK(worst_tanh27 <= 1.0);
  CHECK(exp(Q15_16(11)).overflowed());  // e^11 = 59874 > 32767
  CHECK(exp(Q15_16(-20)).raw() == 0);
  CHECK(sqrt(Q15_16(-1)).overflowed());
  CHECK(sqrt(Q15_16(2)).raw() == 92682);  // round(sqrt(2) 65536) = 92681.9
  CHECK(tanh(Q15_16(0)).raw() == 0);
}
