#pragma once
// The layer vocabulary: what one layer of the MVAE is (kind, input and output shapes, kernel, stride,
// padding, activation) as plain constexpr data. It is owned here, at the bottom of the dependency
// graph, and depends on nothing: the kernel reads it, the generated model headers (maif-codegen) are
// written in it, and the trainer (nets/architecture.hpp) builds its architectures from it. Never the
// reverse: nothing in kernel/ includes nets/.
//
// Layouts (PyTorch's, shared with the safetensors files):
// - Activations of one sample are CHW, contiguous, channel-major.
// - Fully connected weight [out, in] (row-major), bias [out]; the output may be given a (C,H,W) shape,
//   which is a reshape of the flat output (PyTorch's `view`).
// - Conv2d weight [out_c, in_c, k, k], ConvTranspose2d weight [in_c, out_c, k, k], bias [out_c].
//   Pools (2x2, stride 2) have no parameters.
#include "maif/kernel/build_checks.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace maif::kernel {

enum class LayerKind : std::uint8_t { fully_connected, conv2d, conv_transpose2d, max_pool2, avg_pool2 };

// The nonlinearity applied to a layer's output. tanh_relu is the paper's image output tanh(relu(x)).
enum class Activation : std::uint8_t { identity, relu, sigmoid, tanh_relu };

struct Shape3 {
  int c = 0, h = 1, w = 1;
  constexpr std::size_t size() const { return static_cast<std::size_t>(c) * h * w; }
  constexpr bool operator==(const Shape3&) const = default;
};

struct LayerDesc {
  LayerKind kind = LayerKind::fully_connected;
  Shape3 in{}, out{};
  int kernel = 1, stride = 1, padding = 0;  // convolutions only
  Activation activation = Activation::identity;

  constexpr bool operator==(const LayerDesc&) const = default;

  constexpr bool has_parameters() const {
    return kind == LayerKind::fully_connected || kind == LayerKind::conv2d ||
           kind == LayerKind::conv_transpose2d;
  }
  // Number of weight entries (excluding bias) and bias entries.
  constexpr std::size_t weight_count() const {
    switch (kind) {
      case LayerKind::fully_connected: return in.size() * out.size();
      case LayerKind::conv2d:
      case LayerKind::conv_transpose2d:
        return static_cast<std::size_t>(in.c) * out.c * kernel * kernel;
      default: return 0;
    }
  }
  constexpr std::size_t bias_count() const {
    switch (kind) {
      case LayerKind::fully_connected: return out.size();
      case LayerKind::conv2d:
      case LayerKind::conv_transpose2d: return static_cast<std::size_t>(out.c);
      default: return 0;
    }
  }
  // The weight tensor's shape as stored ([out, in] or [out_c, in_c, k, k] or [in_c, out_c, k, k]).
  constexpr std::array<std::int64_t, 4> weight_shape() const {
    switch (kind) {
      case LayerKind::fully_connected:
        return {static_cast<std::int64_t>(out.size()), static_cast<std::int64_t>(in.size()), 0, 0};
      case LayerKind::conv2d: return {out.c, in.c, kernel, kernel};
      case LayerKind::conv_transpose2d: return {in.c, out.c, kernel, kernel};
      default: return {0, 0, 0, 0};
    }
  }
  constexpr int weight_rank() const { return kind == LayerKind::fully_connected ? 2 : 4; }

  // Multiply-adds of one forward pass for one sample (bias adds and activations not counted).
  // A transposed convolution scatters every input pixel through the whole kernel.
  constexpr std::uint64_t multiply_adds() const {
    switch (kind) {
      case LayerKind::fully_connected: return static_cast<std::uint64_t>(in.size()) * out.size();
      case LayerKind::conv2d:
        return static_cast<std::uint64_t>(out.h) * out.w * out.c * in.c * kernel * kernel;
      case LayerKind::conv_transpose2d:
        return static_cast<std::uint64_t>(in.h) * in.w * in.c * out.c * kernel * kernel;
      default: return 0;
    }
  }
};

// ---- the packed layout of a transposed convolution's weights (the kernel's fast path) ----
//
// The fast path splits a transposed convolution into its s*s output phases (outputs s*a + py,
// s*b + px); in phase (py, px) only the taps ky with (py + p - ky) % s == 0 (and likewise kx) touch
// the output, ceil(k/s)^2 slots per phase (unused slots hold weight 0). maif-codegen stores the
// weights in that order, so that no including translation unit repacks them:
//   [phase][out_c][in_c][slot]
// the forward's GEMM layout; the VJP (the same GEMM with input and output channels swapped) reads the
// same array with the strides swapped, so a model keeps one packed copy.
// conv_t_slot_tap() says which (ky, kx) a slot holds; the kernel's phase plan (decoder_layers.hpp)
// and the generator both use it, and a test repacks the PyTorch-layout weights to check.

struct ConvTTap {
  int ky = -1, kx = -1;  // -1: an unused slot
};

constexpr bool conv_t_tap_hits(const LayerDesc& d, int phase, int tap) {
  return (phase + d.padding - tap) % d.stride == 0;
}
constexpr int conv_t_phase_count(const LayerDesc& d) { return d.stride * d.stride; }
constexpr int conv_t_slots(const LayerDesc& d) {
  const int per_axis = (d.kernel + d.stride - 1) / d.stride;
  return per_axis * per_axis;
}
// Slot `slot` of phase `phase` (= py * s + px): the hitting taps in (ky, kx) row-major order.
constexpr ConvTTap conv_t_slot_tap(const LayerDesc& d, int phase, int slot) {
  const int py = phase / d.stride, px = phase % d.stride;
  int n = 0;
  for (int ky = 0; ky < d.kernel; ++ky) {
    if (!conv_t_tap_hits(d, py, ky)) continue;
    for (int kx = 0; kx < d.kernel; ++kx) {
      if (!conv_t_tap_hits(d, px, kx)) continue;
      if (n == slot) return {ky, kx};
      ++n;
    }
  }
  return {};
}
constexpr std::size_t conv_t_packed_size(const LayerDesc& d) {
  return static_cast<std::size_t>(conv_t_phase_count(d)) * d.out.c * d.in.c * conv_t_slots(d);
}
// Index of W[in_c][out_c][ky][kx] in the PyTorch layout.
constexpr std::size_t conv_t_weight_index(const LayerDesc& d, int in_c, int out_c, int ky, int kx) {
  return ((static_cast<std::size_t>(in_c) * d.out.c + out_c) * d.kernel + ky) * d.kernel + kx;
}
constexpr std::size_t conv_t_forward_index(const LayerDesc& d, int phase, int out_c, int in_c, int slot) {
  return ((static_cast<std::size_t>(phase) * d.out.c + out_c) * d.in.c + in_c) * conv_t_slots(d) + slot;
}

// Repacks PyTorch-layout weights (weight_count() values) into the packed array (conv_t_packed_size()
// values). Used by the generator; constexpr for small test fixtures.
template <class In, class Out>
constexpr void pack_conv_t_weights(const LayerDesc& d, const In& weight, Out& packed) {
  const int slots = conv_t_slots(d);
  for (int f = 0; f < conv_t_phase_count(d); ++f)
    for (int o = 0; o < d.out.c; ++o)
      for (int i = 0; i < d.in.c; ++i)
        for (int t = 0; t < slots; ++t) {
          const ConvTTap tap = conv_t_slot_tap(d, f, t);
          using Value = std::remove_cvref_t<decltype(weight[0])>;
          const Value w = tap.ky >= 0 ? weight[conv_t_weight_index(d, i, o, tap.ky, tap.kx)] : Value{};
          packed[conv_t_forward_index(d, f, o, i, t)] = w;
        }
}

}  // namespace maif::kernel
