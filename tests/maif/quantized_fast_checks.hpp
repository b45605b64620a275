#pragma once
// The integer decoders' fast path (quantized_layers_fast.hpp) against the reference path
// (quantized_layers.hpp), bit for bit: per layer on seeded random inputs of both signs (ordinary and
// so large that outputs overflow into the marker), and per decoder forward and VJP at seeded random z
// and cotangents. Same output words, same markers, same return values.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

#include "maif/kernel/quantized_decoder.hpp"
#include "quantized_decoder_checks.hpp"

namespace maif::test::quantized {

// Counts the marker words in v (to show that an overflow case did overflow).
inline std::size_t markers_in(const std::vector<std::int32_t>& v) {
  std::size_t n = 0;
  for (auto x : v) n += x == quantized_detail::marker;
  return n;
}

// One layer, forward and VJP, reference against fast, on inputs and cotangents up to +-span raw.
// Returns how many outputs overflowed into the marker (over forward and VJP).
template <class L>
std::size_t check_fast_layer(std::mt19937_64& rng, std::int32_t span) {
  constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
  const auto x = random_raw(rng, in, span);
  std::vector<std::int32_t> y_ref(out), y_fast(out, 7);
  const bool ok_ref = quantized_layer_forward<L, FA, FA>(x.data(), y_ref.data());
  const bool ok_fast = quantized_layer_forward_fast<L, FA, FA>(x.data(), y_fast.data());
  CHECK(ok_ref == ok_fast);
  CHECK(y_ref == y_fast);

  auto dy_ref = random_raw(rng, out, span);
  auto dy_fast = dy_ref;
  std::vector<std::int32_t> dx_ref(in), dx_fast(in, 7);
  const bool vjp_ok_ref = quantized_layer_vjp<L>(y_ref.data(), dy_ref.data(), dx_ref.data());
  const bool vjp_ok_fast = quantized_layer_vjp_fast<L>(y_ref.data(), dy_fast.data(), dx_fast.data());
  CHECK(vjp_ok_ref == vjp_ok_fast);
  CHECK(dy_ref == dy_fast);  // act'(y) dy, written in place by both
  CHECK(dx_ref == dx_fast);
  return markers_in(y_ref) + markers_in(dx_ref);
}

// Every layer of a decoder at ordinary and at overflowing magnitudes; the overflow case must overflow.
template <class Layers>
void check_fast_layers(const char* name, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  constexpr std::size_t n = std::tuple_size_v<Layers>;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    std::size_t ordinary_markers = 0, large_markers = 0;
    for (int draw = 0; draw < 3; ++draw) {
      ordinary_markers += (check_fast_layer<std::tuple_element_t<I, Layers>>(rng, 1 << 18) + ...);
      large_markers += (check_fast_layer<std::tuple_element_t<I, Layers>>(rng, 2'000'000'000) + ...);
    }
    INFO(name);
    CHECK(ordinary_markers == 0);
    CHECK(large_markers > 0);
  }(std::make_index_sequence<n>{});
}

// The whole decoder: forward at a random z (Q7.24, |z| < 4), VJP of a random cotangent (|c| < 0.5).
template <class Layers>
void check_fast_decoder(std::uint64_t seed) {
  using Shape = DecoderShape<Layers>;
  std::mt19937_64 rng(seed);
  static QuantizedDecoderWorkspace<Layers> ref, fast;
  for (int draw = 0; draw < 4; ++draw) {
    const auto z = random_raw(rng, Shape::input_size, 4 << FZ);
    const bool ok_ref = quantized_decoder_forward<FZ, FA, DecoderPath::reference>(z.data(), ref);
    const bool ok_fast = quantized_decoder_forward<FZ, FA, DecoderPath::fast>(z.data(), fast);
    CHECK(ok_ref);
    CHECK(ok_ref == ok_fast);
    CHECK(ref.buffer0 == fast.buffer0);
    CHECK(ref.buffer1 == fast.buffer1);
    CHECK(ref.relu_bits == fast.relu_bits);
    // The two-buffer schedule (quantized_decoder.hpp) against the textbook chain that keeps every output.
    const NaiveChain chain = naive_chain<Layers>(z);
    CHECK(chain.ok == ok_ref);
    CHECK(std::equal(chain.y.back().begin(), chain.y.back().end(), ref.output()));
    const auto c = random_raw(rng, Shape::output_size, 1 << (FC - 1));
    std::copy(c.begin(), c.end(), ref.output_cotangent());
    std::copy(c.begin(), c.end(), fast.output_cotangent());
    std::vector<std::int32_t> dz_ref(Shape::input_size), dz_fast(Shape::input_size, 7);
    const bool vjp_ref = quantized_decoder_vjp<DecoderPath::reference>(ref, dz_ref.data());
    const bool vjp_fast = quantized_decoder_vjp<DecoderPath::fast>(fast, dz_fast.data());
    CHECK(vjp_ref);
    CHECK(vjp_ref == vjp_fast);
    CHECK(dz_ref == dz_fast);
    bool naive_ok = false;
    CHECK(naive_chain_vjp<Layers>(chain, c, naive_ok) == dz_ref);
    CHECK(naive_ok == vjp_ref);
    std::size_t nonzero = 0;
    for (auto d : dz_ref) nonzero += d != 0;
    CHECK(nonzero > Shape::input_size / 4);  // a cotangent that reached z, not an all-zero comparison
  }
}

}  // namespace maif::test::quantized
