// The integer decoders (maif-codegen --quantize, maif/kernel/quantized_{layers,decoder}.hpp) against the
// float weights they came from, on fixture32 quantised to int16 and to int8 (every layer kind MAIF's
// decoders use, both decoders):
//   - per layer, on the layer's own integer input: forward and VJP outputs against double arithmetic with
//     the float weights, each output within the bound that the quantisation steps give it
//       |y - y_ref| <= sum_i |x_i| 2^-(s_o+1) + 2^-(FB+1) + 2^-(s_o+FI+1) + 2^-(FO+1)   (forward)
//       |dx - dx_ref| <= sum_o |d_o| 2^-(s_o+1) + 2^-(FC+1)                               (VJP)
//     (the weight, bias and alignment roundings plus the output's one rounding; ReLU is 1-Lipschitz);
//     max and RMS error per layer printed;
//   - the adjoint identity <J v, w> = <v, J^T w> per layer in exact integers, J the linear part at the
//     forward's ReLU pattern: equal up to the VJP's one rounding per input;
//   - the whole decoder against the float kernel at the same z (printed: the end-to-end error);
//   - a sum that overflows gives the marker and a false return;
//   - the fast path (quantized_layers_fast.hpp) gives the reference path's bits (quantized_fast_checks.hpp).
#include <doctest/doctest.h>

#include <cstdlib>
#include <vector>

#include "maif/model/fixture32_q16.hpp"
#include "maif/model/fixture32_q8.hpp"
#include "quantized_decoder_checks.hpp"
#include "quantized_fast_checks.hpp"

using namespace maif::kernel;
using namespace maif::test::quantized;

TEST_CASE("int16 decoders of fixture32: every layer within its quantisation bound, adjoint in integers") {
  using M = maif::model::fixture32_q16;
  check_decoder<M::visual_decoder>("dec_v", 31);
  check_decoder<M::proprio_decoder>("dec_q", 32);
}

TEST_CASE("int8 decoders of fixture32: every layer within its quantisation bound, adjoint in integers") {
  using M = maif::model::fixture32_q8;
  check_decoder<M::visual_decoder>("dec_v", 33);
  check_decoder<M::proprio_decoder>("dec_q", 34);
}

TEST_CASE("int8 and int16 scales: powers of two per channel that use at least half the integer range") {
  using L16 = std::tuple_element_t<0, maif::model::fixture32_q16::proprio_decoder>;
  using L8 = std::tuple_element_t<0, maif::model::fixture32_q8::proprio_decoder>;
  static_assert(L16::weight_bits == 16 && L8::weight_bits == 8);
  for (std::size_t o = 0; o < L16::desc.bias_count(); ++o) {
    CHECK(L16::weight_shift[o] - L8::weight_shift[o] >= 8);  // 32767 / 127 is just above 2^8
    CHECK(L16::weight_shift[o] - L8::weight_shift[o] <= 9);
  }
  // A power-of-two scale per channel: each channel's largest |q| is in [64, 127] (half the range at least).
  std::vector<int> largest(L8::desc.bias_count(), 0);
  for (std::size_t k = 0; k < L8::desc.weight_count(); ++k) {
    int& m = largest[k / L8::desc.in.size()];
    m = std::max(m, std::abs(int(L8::qweight[k])));
  }
  for (int m : largest) {
    CHECK(m >= 64);
    CHECK(m <= 127);
  }
}

TEST_CASE("an overflowing sum gives the marker and a false return; a marker input is refused") {
  using Layers = maif::model::fixture32_q16::proprio_decoder;
  static QuantizedDecoderWorkspace<Layers> ws;
  std::vector<std::int32_t> z(DecoderShape<Layers>::input_size, 0);
  CHECK(quantized_decoder_forward<FZ, FA>(z.data(), ws));
  z[0] = quantized_detail::marker;
  CHECK_FALSE(quantized_decoder_forward<FZ, FA>(z.data(), ws));
  // Inputs near the largest Q7.24 value, read as if they had 0 fraction bits: outputs far beyond 2^31.
  for (auto& x : z) x = 2'000'000'000;
  using L0 = std::tuple_element_t<0, Layers>;
  std::vector<std::int32_t> y(L0::desc.out.size());
  CHECK_FALSE(quantized_layer_forward<L0, 0, FA>(z.data(), y.data()));
  bool any_marker = false;
  for (auto v : y) any_marker = any_marker || v == quantized_detail::marker;
  CHECK(any_marker);
}

TEST_CASE("the integer fast path gives the reference path's bits: every layer, both decoders, int16 and int8") {
  using M16 = maif::model::fixture32_q16;
  using M8 = maif::model::fixture32_q8;
  check_fast_layers<M16::visual_decoder>("fixture32 int16 dec_v", 51);
  check_fast_layers<M16::proprio_decoder>("fixture32 int16 dec_q", 52);
  check_fast_layers<M8::visual_decoder>("fixture32 int8 dec_v", 53);
  check_fast_layers<M8::proprio_decoder>("fixture32 int8 dec_q", 54);
  check_fast_decoder<M16::visual_decoder>(55);
  check_fast_decoder<M16::proprio_decoder>(56);
  check_fast_decoder<M8::visual_decoder>(57);
  check_fast_decoder<M8::proprio_decoder>(58);
}
