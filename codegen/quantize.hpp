#pragma once
// maif-codegen --quantize int16|int8: the integer form of one decoder layer's parameters, as the
// kernel's integer decoder (maif/kernel/quantized_layers.hpp) reads them.
//
// Scheme: symmetric (zero point 0), a power-of-two scale per output channel (an FC layer's output, a
// transposed convolution's out_c):
//   weight[k] ~= qweight[k] * 2^-weight_shift[o(k)],  |qweight| <= 2^(bits-1) - 1
//   bias[o]   ~= qbias[o]   * 2^-bias_fraction_bits,  |qbias| <= 2^31 - 1 (one shift per layer)
// weight_shift[o] is the largest shift that keeps the channel's largest |weight| representable
// (rounded to nearest, ties away from zero), so each channel uses its whole integer range. The
// transposed (VJP) pass sums over output channels of different shifts, aligning them by
// 2^(max_shift - shift[o]) in its 64-bit accumulator; the shifts are therefore capped at
// min_shift + max_shift_spread(), the spread for which that accumulator cannot overflow (a channel at
// the cap keeps fewer than bits-1 significant bits: its weights are tiny against the layer's largest).
// The same bound is a static_assert in the kernel.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "maif/kernel/layer_desc.hpp"

namespace maif::codegen {

struct QuantizedLayer {
  int bits = 16;
  std::vector<int> weight_shift;      // per output channel
  std::vector<std::int32_t> qweight;  // PyTorch layout, |q| <= 2^(bits-1) - 1
  int bias_fraction_bits = 0;
  std::vector<std::int32_t> qbias;
};

// The number of output channels whose weights one input of the VJP meets (its fan-out): FC: every
// output; transposed convolution: every (out_c, tap), out_c * k * k at most.
std::size_t vjp_fan_out(const kernel::LayerDesc& d);
std::size_t forward_fan_in(const kernel::LayerDesc& d);
// The largest shift spread for which the VJP's 64-bit sum cannot overflow with 32-bit cotangents.
int max_shift_spread(const kernel::LayerDesc& d, int bits);
// The output channel of weight index k (PyTorch layout).
std::size_t output_channel(const kernel::LayerDesc& d, std::size_t k);

QuantizedLayer quantize_layer(const kernel::LayerDesc& d, const std::vector<float>& weight,
                              const std::vector<float>& bias, int bits);

// round(v * 2^fraction_bits) into a signed 32-bit value (ties away from zero); throws when it does not fit.
std::int32_t to_q(double v, int fraction_bits, const char* what);

// The fixed-point kernel's pixel standard deviations sqrt(Sigma_v,p), one 16-bit word a pixel:
//   value[p] = round(sqrt(Sigma_v,p) * 2^fraction_bits)  (sqrt in double, ties away from zero)
// with the largest fraction_bits <= 30 at which the largest root still fits 16 bits unsigned, so the
// table uses its whole range (mvae128: roots up to 0.415, 17 fraction bits, an LSB of 7.6e-6). The
// kernel widens a word to its Q1.30 pixel weight by a left shift (exact). Half the flash of a Q1.30
// table (mvae128: 32 KB instead of 64 KB), which the int8 mvae128 firmware needs to fit 0.7 MB.
// Throws when a variance is outside [0, 1] (the intensities are in [0, 1]) or not finite.
struct PixelRootTable {
  int fraction_bits = 30;
  std::vector<std::uint16_t> value;
};
PixelRootTable pixel_root_table(const std::vector<float>& sigma_v);

}  // namespace maif::codegen
