// The shipped model's int16 and int8 decoders (mvae128 and mvae128_q8, maif-codegen --quantize
// int16,int8) against its float weights: every layer within its quantisation bound, the integer adjoint
// identity, and the end-to-end error printed (test_quantized_decoder.cpp states the bounds); the fast
// path against the reference.
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "maif/kernel/maif_fixed.hpp"
#include "maif/model/mvae128.hpp"
#include "quantized_decoder_checks.hpp"
#include "quantized_fast_checks.hpp"

using namespace maif::test::quantized;

namespace {
// Both decoders of model M: every layer within its quantisation bound and the integer adjoint
// (seeds s, s + 1), and the fast path against the reference (seeds f .. f + 3).
template <class M>
void check_bounds(const char* visual, const char* proprio, std::uint64_t s) {
  check_decoder<typename M::visual_decoder>(visual, s);
  check_decoder<typename M::proprio_decoder>(proprio, s + 1);
}
template <class M>
void check_fast(const char* visual, const char* proprio, std::uint64_t f) {
  check_fast_layers<typename M::visual_decoder>(visual, f);
  check_fast_layers<typename M::proprio_decoder>(proprio, f + 1);
  check_fast_decoder<typename M::visual_decoder>(f + 2);
  check_fast_decoder<typename M::proprio_decoder>(f + 3);
}
}  // namespace

TEST_CASE("int16 decoders of the shipped mvae128: every layer within its quantisation bound, adjoint in integers") {
  check_bounds<maif::model::mvae128>("dec_v", "dec_q", 41);
}

TEST_CASE("the shipped mvae128's integer fast path gives the reference path's bits") {
  check_fast<maif::model::mvae128>("mvae128 int16 dec_v", "mvae128 int16 dec_q", 61);
}

// The int8 form is a derived struct of the same header: the float arrays are mvae128's own (one copy),
// only the integer members differ, and it is a complete model for the fixed-point MAIF.
static_assert(maif::kernel::QuantizedMaifModel<maif::model::mvae128_q8>);
static_assert(maif::model::mvae128_q8::quantized_weight_bits == 8);

TEST_CASE("mvae128_q8 shares mvae128's float arrays and carries int8 weights") {
  using M8 = maif::model::mvae128_q8;
  using M = maif::model::mvae128;
  CHECK(M8::dec_v_0::weight == M::dec_v_0::weight);
  CHECK(M8::dec_v_1::forward_weights == M::dec_v_1::forward_weights);
  CHECK(M8::sigma_v_sqrt_u16 == M::sigma_v_sqrt_u16);
  CHECK(std::is_same_v<std::remove_cvref_t<decltype(M8::dec_v_0::qweight[0])>, std::int8_t>);
  CHECK(std::is_same_v<std::remove_cvref_t<decltype(M::dec_v_0::qweight[0])>, std::int16_t>);
  CHECK(static_cast<const void*>(M8::dec_q_0::qweight) != static_cast<const void*>(M::dec_q_0::qweight));
}

TEST_CASE("the fixed-point pixel roots of mvae128: 16-bit words within half an LSB of sqrt(Sigma_v), the whole range used") {
  using M = maif::model::mvae128;
  constexpr int f = M::sigma_v_sqrt_fraction_bits;
  CHECK(f == 17);  // the largest root, 0.415, is 54,394 LSB; one bit more would not fit 16 bits
  std::uint16_t largest = 0;
  double worst = 0;
  for (std::size_t p = 0; p < M::image_size; ++p) {
    const double exact = std::ldexp(std::sqrt(static_cast<double>(M::sigma_v[p])), f);
    worst = std::max(worst, std::fabs(static_cast<double>(M::sigma_v_sqrt_u16[p]) - exact));
    largest = std::max(largest, M::sigma_v_sqrt_u16[p]);
  }
  CHECK(worst <= 0.5);
  CHECK(largest >= 32768);  // at f + 1 the largest would need 17 bits
}

TEST_CASE("int8 decoders of the shipped mvae128: every layer within its quantisation bound, adjoint in integers") {
  check_bounds<maif::model::mvae128_q8>("dec_v int8", "dec_q int8", 43);
}

TEST_CASE("the shipped mvae128's int8 fast path gives the reference path's bits") {
  check_fast<maif::model::mvae128_q8>("mvae128 int8 dec_v", "mvae128 int8 dec_q", 65);
}
