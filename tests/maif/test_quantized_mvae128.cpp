// The shipped model's int16 and int8 decoders (mvae128 and mvae128_q8, maif-codegen --quantize
// int16,int8) against its float weights: every layer within its quantisation bound, the integer adjoint
// identity, and the end-to-end error printed (test_quantized_decoder.cpp states the bounds); the fast
// path against the reference.
#include <type_traits>

#include "maif/kernel/maif_fixed.hpp"
#include "maif/model/mvae128.hpp"
#include "quantized_decoder_checks.hpp"
#include "quantized_fast_checks.hpp"

using namespace maif::test::quantized;

TEST_CASE("int16 decoders of the shipped mvae128: every layer within its quantisation bound, adjoint in integers") {
  check_decoder<maif::model::mvae128::visual_decoder>("dec_v", 41);
  check_decoder<maif::model::mvae128::proprio_decoder>("dec_q", 42);
}

TEST_CASE("the shipped mvae128's integer fast path gives the reference path's bits") {
  using M = maif::model::mvae128;
  check_fast_layers<M::visual_decoder>("mvae128 int16 dec_v", 61);
  check_fast_layers<M::proprio_decoder>("mvae128 int16 dec_q", 62);
  check_fast_decoder<M::visual_decoder>(63);
  check_fast_decoder<M::proprio_decoder>(64);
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
  CHECK(M8::sigma_v_sqrt_q30 == M::sigma_v_sqrt_q30);
  CHECK(std::is_same_v<std::remove_cvref_t<decltype(M8::dec_v_0::qweight[0])>, std::int8_t>);
  CHECK(std::is_same_v<std::remove_cvref_t<decltype(M::dec_v_0::qweight[0])>, std::int16_t>);
  CHECK(static_cast<const void*>(M8::dec_q_0::qweight) != static_cast<const void*>(M::dec_q_0::qweight));
}

TEST_CASE("int8 decoders of the shipped mvae128: every layer within its quantisation bound, adjoint in integers") {
  check_decoder<maif::model::mvae128_q8::visual_decoder>("dec_v int8", 43);
  check_decoder<maif::model::mvae128_q8::proprio_decoder>("dec_q int8", 44);
}

TEST_CASE("the shipped mvae128's int8 fast path gives the reference path's bits") {
  using M = maif::model::mvae128_q8;
  check_fast_layers<M::visual_decoder>("mvae128 int8 dec_v", 65);
  check_fast_layers<M::proprio_decoder>("mvae128 int8 dec_q", 66);
  check_fast_decoder<M::visual_decoder>(67);
  check_fast_decoder<M::proprio_decoder>(68);
}
