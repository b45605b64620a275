#pragma once
// Small decoder layers with seeded constexpr weights, shaped like the codegen's layer structs, for
// the layer-level checks (finite differences, adjoint, reference vs fast path) in double. The shapes
// are chosen to break the easy cases: non-square planes, odd kernels, a stride that gives phases with
// different tap counts (k5 s3), no padding, 1x1, fully connected inputs that are not a multiple of the
// fast path's 16 lanes.
#include <array>
#include <cstddef>
#include <cstdint>

#include "maif/kernel/layer_desc.hpp"
#include "maif/nets/architecture.hpp"  // the layer builders (fc, conv_t)

namespace maif::test {

constexpr float seeded_uniform(std::uint64_t seed, std::size_t i) {  // in [-1, 1)
  std::uint64_t x = seed * 0x9e3779b97f4a7c15ULL + i + 1;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return static_cast<float>(static_cast<double>(x >> 11) * 0x1.0p-52 - 1.0);
}

template <std::size_t N>
constexpr std::array<float, N> seeded_values(std::uint64_t seed, float scale) {
  std::array<float, N> v{};
  for (std::size_t i = 0; i < N; ++i) v[i] = scale * seeded_uniform(seed, i);
  return v;
}

// A transposed convolution's weights packed per output phase (maif/kernel/layer_desc.hpp), as
// maif-codegen emits them for the kernel's fast path; empty for other kinds.
template <maif::kernel::LayerDesc D>
struct PackedWeights {
  static constexpr std::size_t size =
      D.kind == maif::kernel::LayerKind::conv_transpose2d ? maif::kernel::conv_t_packed_size(D) : 0;
  std::array<float, size> forward{};
};
template <maif::kernel::LayerDesc D, std::size_t N>
constexpr PackedWeights<D> pack(const std::array<float, N>& weight) {
  PackedWeights<D> p;
  if constexpr (PackedWeights<D>::size > 0) maif::kernel::pack_conv_t_weights(D, weight, p.forward);
  return p;
}

template <maif::kernel::LayerDesc D, std::uint64_t Seed>
struct TestLayer {
  static constexpr maif::kernel::LayerDesc desc = D;
  static constexpr std::array<float, D.weight_count()> weight = seeded_values<D.weight_count()>(Seed, 0.5f);
  static constexpr std::array<float, D.bias_count()> bias = seeded_values<D.bias_count()>(Seed + 1000, 0.2f);
  static constexpr PackedWeights<D> packed = pack<D>(weight);
  static constexpr const auto& forward_weights = packed.forward;
};

// The same layer with an identity activation: a linear map plus bias, for the adjoint test.
template <class L>
struct Linearised {
  static constexpr maif::kernel::LayerDesc desc = [] {
    maif::kernel::LayerDesc d = L::desc;
    d.activation = maif::kernel::Activation::identity;
    return d;
  }();
  static constexpr const auto& weight = L::weight;
  static constexpr const auto& bias = L::bias;
  static constexpr const auto& forward_weights = L::forward_weights;
};

namespace fixtures {
using maif::nets::Activation;
using maif::nets::Shape3;
using FcRelu = TestLayer<maif::nets::fc({13, 1, 1}, {9, 1, 1}, Activation::relu), 1>;
using FcTanhRelu = TestLayer<maif::nets::fc({2, 4, 5}, {2, 3, 1}, Activation::tanh_relu), 2>;
using FcIdentity = TestLayer<maif::nets::fc({37, 1, 1}, {3, 1, 1}, Activation::identity), 3>;
using ConvTK4S2 = TestLayer<maif::nets::conv_t({2, 3, 5}, 3, 4, 2, 1, Activation::relu), 4>;
using ConvTK3S2Sigmoid = TestLayer<maif::nets::conv_t({3, 4, 4}, 2, 3, 2, 1, Activation::sigmoid), 5>;
using ConvT1x1 = TestLayer<maif::nets::conv_t({1, 4, 4}, 4, 1, 1, 0, Activation::relu), 6>;
using ConvTK5S3 = TestLayer<maif::nets::conv_t({2, 3, 3}, 2, 5, 3, 2, Activation::identity), 7>;
using ConvTK4S2NoPad = TestLayer<maif::nets::conv_t({2, 3, 2}, 5, 4, 2, 0, Activation::tanh_relu), 8>;
// Phase planes whose rows are whole vectors (16 or 32 columns, padded width 18 or 34), so that the fast
// path computes each row's valid columns (ConvTPlan::j_range): one vector per row with two output
// channels (several rows per register block; the VJP with all phases in one GEMM), two per row with
// eight (blocks along the row; the VJP phase by phase, accumulating), one output channel (wide blocks
// of rows, five rows leaving a remainder). Few input channels: the finite-difference test runs two
// forward passes per input value (under ASan too).
using ConvTRowsCo2 = TestLayer<maif::nets::conv_t({1, 16, 16}, 2, 4, 2, 1, Activation::relu), 9>;
using ConvTRowsCo8 = TestLayer<maif::nets::conv_t({2, 3, 32}, 8, 4, 2, 1, Activation::identity), 10>;
using ConvTRowsCo1 = TestLayer<maif::nets::conv_t({2, 5, 16}, 1, 4, 2, 1, Activation::tanh_relu), 11>;
// 8x8 phases (padded width 10): on AVX-512 rows of half a vector, two rows to a vector (phase by phase,
// and with all phases in one GEMM for the two-channel VJP).
using ConvTRowPairs = TestLayer<maif::nets::conv_t({2, 8, 8}, 8, 4, 2, 1, Activation::relu), 12>;
using ConvTRowPairsCo2 = TestLayer<maif::nets::conv_t({1, 8, 8}, 2, 4, 2, 1, Activation::identity), 13>;
// The fast path's Winograd F(2x2, 2x2) (winograd_conv_t.hpp) takes this shape in the AVX2/AVX-512
// float builds: 32 -> 16 channels, 32x32 -> 64x64 (the paper decoder's widest layer).
using ConvTWinograd = TestLayer<maif::nets::conv_t({32, 32, 32}, 16, 4, 2, 1, Activation::relu), 14>;
using ConvTWinogradTanh = TestLayer<maif::nets::conv_t({16, 32, 32}, 16, 4, 2, 1, Activation::tanh_relu), 15>;
}  // namespace fixtures

}  // namespace maif::test
