#pragma once
// Fixed<Storage, F>: a binary fixed-point number, value = raw / 2^F, raw a signed integer of at most 32
// bits (products and quotients are formed in 64 bits, so a core without an FPU needs only its integer
// multiplier: 32 x 32 -> 64 is one SMULL on a Cortex-M3).
//
// Rules, all of them integer arithmetic:
//   - conversions are explicit only (from integers exactly, from float/double and from another format
//     rounded to nearest, ties away from zero); `b * 0.5` does not compile;
//   - every operation rounds to nearest (ties away from zero, so -(a * b) == (-a) * b) and is exact
//     when the exact result is representable;
//   - the representable range is symmetric, +-max with max = 2^(bits-1) - 1 raw. A result outside it
//     gives the overflow marker (raw = the storage's minimum), and every operation with the marker
//     gives the marker again: the overflow flag is sticky through the rest of the computation, the way
//     NaN is in IEEE arithmetic. isfinite() is false for the marker only, so the kernels' safety stage
//     (all_finite() before committing a step, torque_safety.hpp) reads the flag in place of IEEE's
//     isfinite, holds the last safe torque and reports non_finite_command. Conversions of NaN, +-Inf
//     or out-of-range values give the marker too (a bad sensor sample is a fault, as in float);
//   - comparisons with the marker are false (as with NaN), so `!(x > T(0))` rejects it;
//   - sqrt, exp, tanh, abs by integer arithmetic (found by argument-dependent lookup, like std::sqrt
//     for double), to within 1 LSB of the correctly rounded result (tests/kernel/test_fixed_point.cpp).
// The formats each controller quantity uses are in q_formats.hpp; mixed-format products in
// scalar_formats.hpp (multiply_as).
#include <concepts>
#include <cstdint>
#include <limits>

#include "maif/kernel/build_checks.hpp"
#include "maif/kernel/scalar_formats.hpp"

namespace maif::kernel {

template <class Storage, int FractionBits>
class Fixed;

template <class T>
inline constexpr bool is_fixed_v = false;
template <class Storage, int FractionBits>
inline constexpr bool is_fixed_v<Fixed<Storage, FractionBits>> = true;

namespace fixed_detail {

using Wide = std::int64_t;
using UWide = std::uint64_t;

// v / 2^shift rounded to nearest, ties away from zero (shift > 0); v * 2^-shift for shift <= 0.
// |v| < 2^62 and, for shift < 0, |v| * 2^-shift < 2^62 (callers check the range first).
constexpr Wide round_shift(Wide v, int shift) {
  if (shift <= 0) return v * (Wide(1) << -shift);
  const Wide half = Wide(1) << (shift - 1);
  return v >= 0 ? (v + half) >> shift : -((-v + half) >> shift);
}

// n / d rounded to nearest, ties away from zero (d != 0).
constexpr Wide round_divide(Wide n, Wide d) {
  const bool negative = (n < 0) != (d < 0);
  const UWide un = n < 0 ? UWide(-n) : UWide(n);
  const UWide ud = d < 0 ? UWide(-d) : UWide(d);
  UWide q = un / ud;
  const UWide r = un % ud;
  if (2 * r >= ud) ++q;
  return negative ? -Wide(q) : Wide(q);
}

// floor(sqrt(n)), bit by bit.
constexpr UWide isqrt(UWide n) {
  UWide root = 0;
  UWide bit = UWide(1) << 62;
  while (bit > n) bit >>= 2;
  while (bit != 0) {
    if (n >= root + bit) {
      n -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return root;
}

// The internal format of the transcendental functions: Q2.30 in 64 bits.
inline constexpr int q30 = 30;
inline constexpr Wide one_q30 = Wide(1) << q30;
inline constexpr Wide ln2_q30 = 744261118;  // round(ln 2 * 2^30)

// exp(x) for x in Q2.30 with |x| <= ln2 / 2 + 1 LSB, in Q2.30: Taylor series to x^10 / 10! by Horner
// (truncation error below 2^-36), each step rounded.
constexpr Wide exp_reduced_q30(Wide x) {
  Wide p = one_q30;
  for (int n = 10; n >= 1; --n) p = one_q30 + round_divide(round_shift(x * p, q30), n);
  return p;
}

}  // namespace fixed_detail

template <class Storage, int FractionBits>
class Fixed {
  static_assert(std::is_integral_v<Storage> && std::is_signed_v<Storage> && sizeof(Storage) <= 4,
                "Fixed: signed storage of at most 32 bits (products are formed in 64 bits)");
  static_assert(FractionBits >= 1 && FractionBits < 8 * int(sizeof(Storage)), "Fixed: 1 <= FractionBits < bits");
  using Wide = fixed_detail::Wide;

 public:
  using storage_type = Storage;
  static constexpr int fraction_bits = FractionBits;
  static constexpr Storage raw_max = std::numeric_limits<Storage>::max();
  static constexpr Storage raw_overflow = std::numeric_limits<Storage>::min();  // the sticky marker

  constexpr Fixed() = default;

  // Exact; a value outside the range gives the overflow marker.
  template <std::integral I>
  constexpr explicit Fixed(I v) : raw_(from_wide_checked(v)) {}

  // Rounded to nearest; NaN, +-Inf and values outside the range give the overflow marker.
  template <std::floating_point R>
  constexpr explicit Fixed(R v) : raw_(from_real(static_cast<double>(v))) {}

  // From another format (same or other storage): rounded to nearest, out of range -> marker.
  template <class S2, int F2>
  constexpr explicit Fixed(Fixed<S2, F2> v) : raw_(raw_overflow) {
    if (!v.overflowed()) raw_ = from_wide(rescale(Wide(v.raw()), F2, FractionBits));
  }

  static constexpr Fixed from_raw(Storage raw) {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  static constexpr Fixed overflow() { return from_raw(raw_overflow); }
  // The smallest positive value (1 LSB) and the largest.
  static constexpr Fixed lsb() { return from_raw(1); }
  static constexpr Fixed max() { return from_raw(raw_max); }

  constexpr Storage raw() const { return raw_; }
  constexpr bool overflowed() const { return raw_ == raw_overflow; }

  // For host code and tests (the marker reads as NaN); the kernels never convert back.
  constexpr explicit operator double() const {
    if (overflowed()) return std::numeric_limits<double>::quiet_NaN();
    return static_cast<double>(raw_) / static_cast<double>(Wide(1) << FractionBits);
  }

  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    if (a.overflowed() || b.overflowed()) return overflow();
    return from_raw(from_wide(Wide(a.raw_) + Wide(b.raw_)));
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    if (a.overflowed() || b.overflowed()) return overflow();
    return from_raw(from_wide(Wide(a.raw_) - Wide(b.raw_)));
  }
  friend constexpr Fixed operator-(Fixed a) { return a.overflowed() ? a : from_raw(Storage(-a.raw_)); }
  friend constexpr Fixed operator*(Fixed a, Fixed b) {
    if (a.overflowed() || b.overflowed()) return overflow();
    return from_raw(from_wide(fixed_detail::round_shift(Wide(a.raw_) * Wide(b.raw_), FractionBits)));
  }
  friend constexpr Fixed operator/(Fixed a, Fixed b) {
    if (a.overflowed() || b.overflowed() || b.raw_ == 0) return overflow();
    return from_raw(from_wide(fixed_detail::round_divide(Wide(a.raw_) * (Wide(1) << FractionBits), Wide(b.raw_))));
  }
  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  // Ordered comparisons and equality are false when either side is the marker (as for NaN).
  friend constexpr bool operator<(Fixed a, Fixed b) { return both_valid(a, b) && a.raw_ < b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return both_valid(a, b) && a.raw_ > b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return both_valid(a, b) && a.raw_ <= b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return both_valid(a, b) && a.raw_ >= b.raw_; }
  friend constexpr bool operator==(Fixed a, Fixed b) { return both_valid(a, b) && a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) { return !(a == b); }

  friend constexpr bool isfinite(Fixed a) { return !a.overflowed(); }
  friend constexpr Fixed abs(Fixed a) { return a.raw_ < 0 ? -a : a; }

  // Rounded square root; the marker for a negative argument.
  friend constexpr Fixed sqrt(Fixed a) {
    if (a.overflowed() || a.raw_ < 0) return overflow();
    // sqrt(raw / 2^F) * 2^F = sqrt(raw * 2^F); round: floor r, +1 when n - r^2 > r.
    const auto n = fixed_detail::UWide(a.raw_) << FractionBits;
    auto r = fixed_detail::isqrt(n);
    if (n - r * r > r) ++r;
    return from_raw(Storage(r));
  }

  // exp(x) = 2^k exp(x - k ln 2), k = round(x / ln 2), the reduced argument's series in Q2.30.
  friend constexpr Fixed exp(Fixed a) {
    if (a.overflowed()) return overflow();
    const Wide x = rescale(Wide(a.raw_), FractionBits, fixed_detail::q30);
    const Wide k = fixed_detail::round_divide(x, fixed_detail::ln2_q30);
    if (k > 8 * int(sizeof(Storage))) return overflow();      // beyond every format's range
    if (k < -(FractionBits + fixed_detail::q30 + 2)) return Fixed();  // below half an LSB
    const Wide p = fixed_detail::exp_reduced_q30(x - k * fixed_detail::ln2_q30);  // in [0.70, 1.42]
    return from_raw(from_wide(fixed_detail::round_shift(p, fixed_detail::q30 - FractionBits - int(k))));
  }

  // tanh(x) = sign(x) (1 - e) / (1 + e), e = exp(-2 |x|) in Q2.30 (no overflow for any x).
  friend constexpr Fixed tanh(Fixed a) {
    if (a.overflowed()) return overflow();
    const bool negative = a.raw_ < 0;
    const Wide x2 = 2 * rescale(Wide(negative ? -a.raw_ : a.raw_), FractionBits, fixed_detail::q30);
    const Wide k = fixed_detail::round_divide(x2, fixed_detail::ln2_q30);
    Wide e = 0;
    if (k <= 40) e = fixed_detail::round_shift(fixed_detail::exp_reduced_q30(k * fixed_detail::ln2_q30 - x2), int(k));
    const Wide t = fixed_detail::round_divide((fixed_detail::one_q30 - e) * (Wide(1) << FractionBits),
                                              fixed_detail::one_q30 + e);
    return from_raw(Storage(negative ? -t : t));
  }

 private:
  static constexpr bool both_valid(Fixed a, Fixed b) { return !a.overflowed() && !b.overflowed(); }

  static constexpr Storage from_wide(Wide r) {
    return r > Wide(raw_max) || r < -Wide(raw_max) ? raw_overflow : Storage(r);
  }
  template <class I>
  static constexpr Storage from_wide_checked(I v) {
    constexpr Wide limit = Wide(raw_max) >> FractionBits;
    if constexpr (std::is_signed_v<I>) {
      if (Wide(v) > limit || Wide(v) < -limit) return raw_overflow;
    } else {
      if (v > static_cast<std::uint64_t>(limit)) return raw_overflow;
    }
    return Storage(Wide(v) * (Wide(1) << FractionBits));
  }
  // A raw value with `from` fraction bits in `to` fraction bits (rounded); |raw| < 2^32, so moving to
  // at most 30 more fraction bits stays below 2^62.
  static constexpr Wide rescale(Wide raw, int from, int to) { return fixed_detail::round_shift(raw, from - to); }

  static constexpr Storage from_real(double v) {
    const double scaled = v * static_cast<double>(Wide(1) << FractionBits);
    const double limit = static_cast<double>(raw_max) + 0.5;
    if (!(scaled > -limit && scaled < limit)) return raw_overflow;  // also NaN
    Wide t = static_cast<Wide>(scaled);  // toward zero, then round the exact remainder
    const double rest = scaled - static_cast<double>(t);
    if (rest >= 0.5) ++t;
    if (rest <= -0.5) --t;
    return from_wide(t);
  }

  Storage raw_ = 0;
};

// Mixed-format product: a * b rounded once into R's format (one 64-bit product, one rounding shift).
template <class R, class S1, int F1, class S2, int F2>
  requires is_fixed_v<R>
constexpr R multiply_as(Fixed<S1, F1> a, Fixed<S2, F2> b) {
  using fixed_detail::Wide;
  if (a.overflowed() || b.overflowed()) return R::overflow();
  const Wide p = Wide(a.raw()) * Wide(b.raw());
  constexpr int shift = F1 + F2 - R::fraction_bits;
  if constexpr (shift < 0) {
    if (p > (Wide(R::raw_max) >> -shift) || p < -(Wide(R::raw_max) >> -shift)) return R::overflow();
  }
  const Wide r = fixed_detail::round_shift(p, shift);
  if (r > Wide(R::raw_max) || r < -Wide(R::raw_max)) return R::overflow();
  return R::from_raw(static_cast<typename R::storage_type>(r));
}

}  // namespace maif::kernel

// The limits of a fixed-point format, with IEEE's meanings where they apply: min() the smallest
// positive value, lowest() = -max(), epsilon() one LSB, quiet_NaN() the overflow marker.
namespace std {
template <class Storage, int F>
struct numeric_limits<maif::kernel::Fixed<Storage, F>> {
  using Q = maif::kernel::Fixed<Storage, F>;
  static constexpr bool is_specialized = true;
  static constexpr bool is_signed = true;
  static constexpr bool is_integer = false;
  static constexpr bool is_exact = true;
  static constexpr bool has_infinity = false;
  static constexpr bool has_quiet_NaN = true;
  static constexpr bool has_signaling_NaN = false;
  static constexpr bool is_iec559 = false;
  static constexpr bool is_bounded = true;
  static constexpr bool is_modulo = false;
  static constexpr bool traps = false;
  static constexpr bool tinyness_before = false;
  static constexpr std::float_round_style round_style = std::round_to_nearest;
  static constexpr int radix = 2;
  static constexpr int digits = std::numeric_limits<Storage>::digits;  // value bits, no sign
  static constexpr int digits10 = digits * 301 / 1000;
  static constexpr int max_digits10 = digits10 + 2;
  static constexpr int min_exponent = 1 - F;
  static constexpr int max_exponent = digits - F;
  static constexpr int min_exponent10 = -(F * 301 / 1000);
  static constexpr int max_exponent10 = (digits - F) * 301 / 1000;
  static constexpr Q min() noexcept { return Q::lsb(); }
  static constexpr Q max() noexcept { return Q::max(); }
  static constexpr Q lowest() noexcept { return -Q::max(); }
  static constexpr Q epsilon() noexcept { return Q::lsb(); }
  static constexpr Q round_error() noexcept { return Q::lsb(); }  // half an LSB, not representable: 1 LSB
  static constexpr Q infinity() noexcept { return Q(); }
  static constexpr Q quiet_NaN() noexcept { return Q::overflow(); }
  static constexpr Q signaling_NaN() noexcept { return Q::overflow(); }
  static constexpr Q denorm_min() noexcept { return Q::lsb(); }
};
}  // namespace std
