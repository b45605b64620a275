// The shipped model's int16 decoders (mvae128, maif-codegen --quantize int16) against its float
// weights: every layer within its quantisation bound, the integer adjoint identity, and the
// end-to-end error printed (test_quantized_decoder.cpp states the bounds); the fast path against the reference.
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
