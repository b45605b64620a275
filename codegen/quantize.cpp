#include "quantize.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace maif::codegen {

namespace {

int ceil_log2(std::size_t n) {
  int b = 0;
  while ((std::size_t{1} << b) < n) ++b;
  return b;
}

// The largest s with m * 2^s <= limit (m > 0): exact, through frexp (m = f 2^e, f in [0.5, 1)).
int largest_shift(double m, double limit) {
  int e = 0;
  std::frexp(m, &e);
  int s = static_cast<int>(std::floor(std::log2(limit))) - e;  // a first guess, then exact steps
  while (std::ldexp(m, s + 1) <= limit) ++s;
  while (std::ldexp(m, s) > limit) --s;
  return s;
}

}  // namespace

std::size_t vjp_fan_out(const kernel::LayerDesc& d) {
  if (d.kind == kernel::LayerKind::fully_connected) return d.out.size();
  return static_cast<std::size_t>(d.out.c) * d.kernel * d.kernel;
}

std::size_t forward_fan_in(const kernel::LayerDesc& d) {
  if (d.kind == kernel::LayerKind::fully_connected) return d.in.size();
  return static_cast<std::size_t>(d.in.c) * d.kernel * d.kernel;
}

int max_shift_spread(const kernel::LayerDesc& d, int bits) {
  // |sum| < 2^(bits-1) * 2^31 * fan_out * 2^spread <= 2^62
  return 62 - (bits - 1) - 31 - ceil_log2(vjp_fan_out(d));
}

std::size_t output_channel(const kernel::LayerDesc& d, std::size_t k) {
  if (d.kind == kernel::LayerKind::fully_connected) return k / d.in.size();
  const std::size_t taps = static_cast<std::size_t>(d.kernel) * d.kernel;
  return (k / taps) % static_cast<std::size_t>(d.out.c);
}

std::int32_t to_q(double v, int fraction_bits, const char* what) {
  const double scaled = std::ldexp(v, fraction_bits);
  if (!(std::fabs(scaled) <= 2147483647.0)) throw std::runtime_error(std::string(what) + " does not fit its Q format");
  return static_cast<std::int32_t>(std::lround(scaled));
}

PixelRootTable pixel_root_table(const std::vector<float>& sigma_v) {
  std::vector<double> root(sigma_v.size());
  double largest = 0;
  for (std::size_t p = 0; p < sigma_v.size(); ++p) {
    if (!(sigma_v[p] >= 0 && sigma_v[p] <= 1)) throw std::runtime_error("--quantize: a pixel variance outside [0, 1]");
    root[p] = std::sqrt(static_cast<double>(sigma_v[p]));
    largest = std::max(largest, root[p]);
  }
  PixelRootTable t;
  while (t.fraction_bits > 0 && std::lround(std::ldexp(largest, t.fraction_bits)) > 65535) --t.fraction_bits;
  t.value.resize(root.size());
  for (std::size_t p = 0; p < root.size(); ++p)
    t.value[p] = static_cast<std::uint16_t>(std::lround(std::ldexp(root[p], t.fraction_bits)));
  return t;
}

QuantizedLayer quantize_layer(const kernel::LayerDesc& d, const std::vector<float>& weight,
                              const std::vector<float>& bias, int bits) {
  if (d.activation != kernel::Activation::identity && d.activation != kernel::Activation::relu)
    throw std::runtime_error("--quantize supports identity and ReLU layers only (this architecture has a "
                             "sigmoid or tanh output)");
  QuantizedLayer q;
  q.bits = bits;
  const double qmax = std::ldexp(1.0, bits - 1) - 1;
  const std::size_t channels = d.bias_count();
  std::vector<double> channel_max(channels, 0.0);
  for (std::size_t k = 0; k < weight.size(); ++k) {
    double& m = channel_max[output_channel(d, k)];
    m = std::max(m, std::fabs(static_cast<double>(weight[k])));
  }
  std::vector<int> shift(channels, 0);
  int min_shift = 0;
  bool any = false;
  for (std::size_t o = 0; o < channels; ++o) {
    if (channel_max[o] == 0) continue;
    shift[o] = largest_shift(channel_max[o], qmax);
    min_shift = any ? std::min(min_shift, shift[o]) : shift[o];
    any = true;
  }
  const int cap = min_shift + max_shift_spread(d, bits);
  for (std::size_t o = 0; o < channels; ++o) shift[o] = channel_max[o] == 0 ? min_shift : std::min(shift[o], cap);
  for (int s : shift)
    if (s < -128 || s > 127) throw std::runtime_error("a weight scale outside 2^-127 .. 2^128");
  q.weight_shift = shift;
  q.qweight.resize(weight.size());
  for (std::size_t k = 0; k < weight.size(); ++k)
    q.qweight[k] = static_cast<std::int32_t>(std::lround(std::ldexp(static_cast<double>(weight[k]), shift[output_channel(d, k)])));
  double bias_max = 0;
  for (float b : bias) bias_max = std::max(bias_max, std::fabs(static_cast<double>(b)));
  q.bias_fraction_bits = bias_max == 0 ? 30 : std::min(30, largest_shift(bias_max, 2147483647.0));
  q.qbias.resize(bias.size());
  for (std::size_t o = 0; o < bias.size(); ++o) q.qbias[o] = to_q(bias[o], q.bias_fraction_bits, "a bias");
  return q;
}

}  // namespace maif::codegen
