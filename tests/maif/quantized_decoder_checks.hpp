#pragma once
// The checks of an integer decoder against its float weights (test_quantized_decoder.cpp has the
// bounds): per layer on the layer's own input, the integer adjoint identity, the whole decoder.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

#include "maif/kernel/decoder.hpp"
#include "maif/kernel/quantized_decoder.hpp"

namespace maif::test::quantized {


using namespace maif::kernel;
__extension__ typedef __int128 Int128;

constexpr int FZ = 24, FA = 16, FC = 24;  // z, activations, cotangents (as the fixed-point MAIF)

inline double dequantize(std::int32_t raw, int f) { return std::ldexp(static_cast<double>(raw), -f); }

inline std::vector<std::int32_t> random_raw(std::mt19937_64& rng, std::size_t n, std::int32_t span) {
  std::vector<std::int32_t> v(n);
  for (auto& x : v) x = static_cast<std::int32_t>(static_cast<std::int64_t>(rng() % (2 * std::uint64_t(span) + 1)) - span);
  return v;
}

// Visits every (output o, input i, weight index k) term of layer L's forward sum.
template <class L, class F>
void for_each_term(F f) {
  constexpr auto d = L::desc;
  if constexpr (d.kind == LayerKind::fully_connected) {
    for (std::size_t o = 0; o < d.out.size(); ++o)
      for (std::size_t i = 0; i < d.in.size(); ++i) f(o, o, i, o * d.in.size() + i);
  } else {
    for (int co = 0; co < d.out.c; ++co)
      for (int oy = 0; oy < d.out.h; ++oy)
        for (int ox = 0; ox < d.out.w; ++ox)
          for (int ci = 0; ci < d.in.c; ++ci)
            for (int ky = 0; ky < d.kernel; ++ky) {
              const int ty = oy + d.padding - ky;
              if (ty < 0 || ty % d.stride != 0 || ty / d.stride >= d.in.h) continue;
              for (int kx = 0; kx < d.kernel; ++kx) {
                const int tx = ox + d.padding - kx;
                if (tx < 0 || tx % d.stride != 0 || tx / d.stride >= d.in.w) continue;
                const std::size_t o = (static_cast<std::size_t>(co) * d.out.h + oy) * d.out.w + ox;
                const std::size_t i = (static_cast<std::size_t>(ci) * d.in.h + ty / d.stride) * d.in.w + tx / d.stride;
                f(o, static_cast<std::size_t>(co), i, conv_t_weight_index(d, ci, co, ky, kx));
              }
            }
  }
}

struct ErrorStats {
  double max = 0, sum_sq = 0, worst_ratio = 0;  // worst_ratio: max error / bound
  std::size_t n = 0;
  void add(double err, double bound) {
    max = std::max(max, err);
    sum_sq += err * err;
    worst_ratio = std::max(worst_ratio, err / bound);
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0; }
};

template <class L, int FI>
void check_layer(const char* name, std::size_t index, const std::int32_t* x, std::mt19937_64& rng) {
  constexpr auto d = L::desc;
  const std::size_t in = d.in.size(), out = d.out.size();
  std::vector<std::int32_t> y(out);
  REQUIRE(quantized_layer_forward<L, FI, FA>(x, y.data()));

  // Forward against double with the float weights, on the same (exact) input.
  std::vector<double> acc(out, 0.0), abs_x(out, 0.0);
  for_each_term<L>([&](std::size_t o, std::size_t, std::size_t i, std::size_t k) {
    acc[o] += static_cast<double>(L::weight[k]) * dequantize(x[i], FI);
    abs_x[o] += std::fabs(dequantize(x[i], FI));
  });
  ErrorStats fwd;
  for (std::size_t o = 0; o < out; ++o) {
    const std::size_t c = d.kind == LayerKind::fully_connected ? o : o / (static_cast<std::size_t>(d.out.h) * d.out.w);
    double ref = acc[o] + static_cast<double>(L::bias[c]);
    if (d.activation == Activation::relu) ref = std::max(ref, 0.0);
    const int s = L::weight_shift[c];
    const double bound = abs_x[o] * std::ldexp(1.0, -(s + 1)) + std::ldexp(1.0, -(L::bias_fraction_bits + 1)) +
                         std::ldexp(1.0, -(s + FI + 1)) + std::ldexp(1.0, -(FA + 1)) + 1e-12;
    const double err = std::fabs(dequantize(y[o], FA) - ref);
    CAPTURE(o);
    CHECK(err <= bound);
    fwd.add(err, bound);
  }

  // VJP against double with the float weights, for a random cotangent.
  std::vector<std::int32_t> dy = random_raw(rng, out, std::int32_t(1) << FC), dx(in);
  std::vector<std::int32_t> d_masked = dy;
  for (std::size_t o = 0; o < out; ++o)
    if (d.activation == Activation::relu && !(y[o] > 0)) d_masked[o] = 0;
  std::vector<std::int32_t> dy_kernel = dy;
  REQUIRE(quantized_layer_vjp<L>(y.data(), dy_kernel.data(), dx.data()));
  CHECK(dy_kernel == d_masked);
  std::vector<double> dx_ref(in, 0.0), dx_bound(in, std::ldexp(1.0, -(FC + 1)) + 1e-12);
  for_each_term<L>([&](std::size_t o, std::size_t c, std::size_t i, std::size_t k) {
    const double dv = dequantize(d_masked[o], FC);
    dx_ref[i] += static_cast<double>(L::weight[k]) * dv;
    dx_bound[i] += std::fabs(dv) * std::ldexp(1.0, -(L::weight_shift[c] + 1));
  });
  ErrorStats vjp;
  for (std::size_t i = 0; i < in; ++i) {
    const double err = std::fabs(dequantize(dx[i], FC) - dx_ref[i]);
    CAPTURE(i);
    CHECK(err <= dx_bound[i]);
    vjp.add(err, dx_bound[i]);
  }

  // <J v, w> = <v, J^T w> in integers: E exact at scale 2^-(S + FI + FC), K = <v, dx> at 2^-(FI + FC).
  const std::vector<std::int32_t> v = random_raw(rng, in, std::int32_t(1) << 20);
  const int S = quantized_detail::Scales<L>::max_shift;
  std::vector<Int128> jv(out, 0);
  for_each_term<L>([&](std::size_t o, std::size_t c, std::size_t i, std::size_t k) {
    (void)c;
    jv[o] += Int128(L::qweight[k]) * v[i];
  });
  Int128 exact = 0;
  for (std::size_t o = 0; o < out; ++o) {
    const std::size_t c = d.kind == LayerKind::fully_connected ? o : o / (static_cast<std::size_t>(d.out.h) * d.out.w);
    exact += jv[o] * d_masked[o] * (Int128(1) << (S - L::weight_shift[c]));
  }
  Int128 kernel = 0, tolerance = 0;
  for (std::size_t i = 0; i < in; ++i) {
    kernel += Int128(v[i]) * dx[i];
    tolerance += Int128(v[i] < 0 ? -v[i] : v[i]);
  }
  const Int128 gap = kernel * (Int128(1) << S) - exact;
  const Int128 limit = tolerance * (Int128(1) << (S > 0 ? S - 1 : 0));
  CHECK((gap < 0 ? -gap : gap) <= limit);
  CHECK(exact != 0);  // the identity was tested on something

  std::printf("quantized %-7s layer %zu (int%d, shifts %d..%d): forward max %.3g rms %.3g (worst %.2f of bound); "
              "vjp max %.3g rms %.3g (worst %.2f of bound)\n",
              name, index, L::weight_bits, quantized_detail::Scales<L>::min_shift, S, fwd.max, fwd.rms(),
              fwd.worst_ratio, vjp.max, vjp.rms(), vjp.worst_ratio);
}

// The decoder as the textbook chain of its layers, every output kept: y[i] = layer i's output at z.
struct NaiveChain {
  std::vector<std::vector<std::int32_t>> y;
  bool ok = true;
};
template <class Layers>
NaiveChain naive_chain(const std::vector<std::int32_t>& z) {
  using Shape = DecoderShape<Layers>;
  NaiveChain c;
  c.y.resize(Shape::count);
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (
        [&] {
          using L = typename Shape::template layer<I>;
          c.y[I].resize(L::desc.out.size());
          c.ok = quantized_layer_forward<L, I == 0 ? FZ : FA, FA>(I == 0 ? z.data() : c.y[I > 0 ? I - 1 : 0].data(),
                                                                  c.y[I].data()) && c.ok;
        }(),
        ...);
  }(std::make_index_sequence<Shape::count>{});
  return c;
}

// dz of the textbook chain for output cotangent dy: each layer's VJP applies its own act' from its kept
// output (OwnActivation) and writes a plain input cotangent into a fresh buffer.
template <class Layers>
std::vector<std::int32_t> naive_chain_vjp(const NaiveChain& c, std::vector<std::int32_t> dy, bool& ok) {
  using Shape = DecoderShape<Layers>;
  ok = true;
  [&]<std::size_t... R>(std::index_sequence<R...>) {
    (
        [&] {
          constexpr std::size_t I = Shape::count - 1 - R;
          using L = typename Shape::template layer<I>;
          std::vector<std::int32_t> dx(L::desc.in.size());
          ok = quantized_layer_vjp<L>(c.y[I].data(), dy.data(), dx.data()) && ok;
          dy = std::move(dx);
        }(),
        ...);
  }(std::make_index_sequence<Shape::count>{});
  return dy;
}

// Runs the quantised decoder at a random z, checks every layer on its own input, and compares the
// whole decoder with the float kernel.
template <class Layers>
void check_decoder(const char* name, std::uint64_t seed) {
  using Shape = DecoderShape<Layers>;
  std::mt19937_64 rng(seed);
  std::vector<float> z_float(Shape::input_size);
  std::vector<std::int32_t> z(Shape::input_size);
  for (std::size_t i = 0; i < z.size(); ++i) {
    z[i] = static_cast<std::int32_t>(static_cast<std::int64_t>(rng() % (2u << FZ)) - (1 << FZ));  // |z| <= 1
    z_float[i] = static_cast<float>(dequantize(z[i], FZ));
  }
  static QuantizedDecoderWorkspace<Layers> ws;
  REQUIRE(quantized_decoder_forward<FZ, FA>(z.data(), ws));
  // Every layer on its own input: the chain's outputs (naive_chain keeps them all, the workspace does not).
  const NaiveChain chain = naive_chain<Layers>(z);
  REQUIRE(chain.ok);
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (check_layer<typename Shape::template layer<I>, I == 0 ? FZ : FA>(name, I, I == 0 ? z.data() : chain.y[I - 1].data(),
                                                                    rng),
     ...);
  }(std::make_index_sequence<Shape::count>{});

  static DecoderWorkspace<float, Layers> fws;
  decoder_forward<DecoderPath::reference>(z_float.data(), fws);
  ErrorStats total;
  double largest = 0;
  for (std::size_t o = 0; o < Shape::output_size; ++o) {
    total.add(std::fabs(dequantize(ws.output()[o], FA) - fws.output()[o]), 1);
    largest = std::max(largest, std::fabs(static_cast<double>(fws.output()[o])));
  }
  // The end-to-end VJP for one cotangent (as MAIF forms it: one VJP of the output error).
  std::vector<float> dy_float(Shape::output_size);
  for (std::size_t o = 0; o < Shape::output_size; ++o) {
    ws.output_cotangent()[o] = static_cast<std::int32_t>(static_cast<std::int64_t>(rng() % (2u << FC)) - (1 << FC));
    dy_float[o] = static_cast<float>(dequantize(ws.output_cotangent()[o], FC));
  }
  std::vector<std::int32_t> dz(Shape::input_size);
  REQUIRE(quantized_decoder_vjp(ws, dz.data()));
  for (std::size_t o = 0; o < Shape::output_size; ++o) fws.output_cotangent()[o] = dy_float[o];
  std::vector<float> dz_float(Shape::input_size);
  decoder_vjp<DecoderPath::reference>(fws, dz_float.data());
  ErrorStats total_vjp;
  double largest_dz = 0;
  for (std::size_t i = 0; i < Shape::input_size; ++i) {
    total_vjp.add(std::fabs(dequantize(dz[i], FC) - dz_float[i]), 1);
    largest_dz = std::max(largest_dz, std::fabs(static_cast<double>(dz_float[i])));
  }
  std::printf("quantized %-7s whole decoder: output max err %.3g rms %.3g (max |output| %.3g); "
              "vjp max err %.3g rms %.3g (max |dz| %.3g)\n",
              name, total.max, total.rms(), largest, total_vjp.max, total_vjp.rms(), largest_dz);
}

}  // namespace maif::test::quantized
