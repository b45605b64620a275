// The shipped model's int16 decoders (mvae128, maif-codegen --quantize int16) against its float
// weights: every layer within its quantisation bound, the integer adjoint identity, and the
// end-to-end error printed (test_quantized_decoder.cpp states the bounds).
#include "maif/model/mvae128.hpp"
#include "quantized_decoder_checks.hpp"

using namespace maif::test::quantized;

TEST_CASE("int16 decoders of the shipped mvae128: every layer within its quantisation bound, adjoint in integers") {
  check_decoder<maif::model::mvae128::visual_decoder>("dec_v", 41);
  check_decoder<maif::model::mvae128::proprio_decoder>("dec_q", 42);
}
