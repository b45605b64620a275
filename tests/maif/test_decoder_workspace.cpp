// The decoder workspace's memory schedule (maif/kernel/decoder.hpp): two ping-pong buffers, the output
// and what each layer's VJP needs of its output (one bit per ReLU value, the values of sigmoid and
// tanh_relu layers) in place of every layer's output and two cotangent buffers. Checked against the
// textbook chain that keeps every layer's output, built from the same layer functions: the same output
// and the same dz, bit for bit, on both paths, in float and double, on a decoder whose layers take
// every kept form; the VJP run twice with different cotangents (MAIF's visual action does) gives what a
// fresh chain gives; the workspace's size is the schedule's, not the sum of the layers' outputs; and the
// sliced sequence (sliced_decoder.hpp), which keeps the bits unit by unit and reads the packed
// transposed-convolution weights, gives the unsliced reference passes' bits however it is cut.
#include <doctest/doctest.h>

#include <array>
#include <cstring>
#include <memory>
#include <tuple>
#include <vector>

#include "maif/kernel/decoder.hpp"
#include "maif/kernel/sliced_decoder.hpp"
#include "test_layer_fixtures.hpp"

namespace {

using namespace maif::kernel;
using maif::nets::Activation;
using maif::test::TestLayer;

// Four layers: a sigmoid (its values kept), a tanh_relu (values kept), a ReLU (bits kept) and a sigmoid
// output (its act' from the output array), with shapes that chain and plane sizes that are not
// multiples of 32 (the bit words' boundaries fall inside rows).
using L0 = TestLayer<maif::nets::fc({5, 1, 1}, {3, 4, 4}, Activation::sigmoid), 21>;
using L1 = TestLayer<maif::nets::conv_t({3, 4, 4}, 2, 3, 2, 1, Activation::tanh_relu), 22>;  // 2 x 7 x 7
using L2 = TestLayer<maif::nets::conv_t({2, 7, 7}, 3, 4, 2, 1, Activation::relu), 23>;       // 3 x 14 x 14
using L3 = TestLayer<maif::nets::fc({3, 14, 14}, {1, 5, 7}, Activation::sigmoid), 24>;
using Mixed = std::tuple<L0, L1, L2, L3>;
// The ReLU-only shape of the real decoders (mvae128's visual decoder in miniature: FC then
// transposed convolutions, an identity output).
using R0 = TestLayer<maif::nets::fc({6, 1, 1}, {4, 3, 3}, Activation::relu), 31>;
using R1 = TestLayer<maif::nets::conv_t({4, 3, 3}, 3, 4, 2, 1, Activation::relu), 32>;      // 3 x 6 x 6
using R2 = TestLayer<maif::nets::conv_t({3, 6, 6}, 1, 4, 2, 1, Activation::identity), 33>;  // 1 x 12 x 12
using ReluOnly = std::tuple<R0, R1, R2>;

// Odd transposed convolutions (k5 s3 p2: phases with different tap counts; k4 s2 p0) around a kept
// sigmoid, for the sliced units' reading of the packed weights.
using O0 = TestLayer<maif::nets::fc({4, 1, 1}, {2, 3, 3}, Activation::relu), 41>;
using O1 = TestLayer<maif::nets::conv_t({2, 3, 3}, 2, 5, 3, 2, Activation::sigmoid), 42>;  // 2 x 7 x 7
using O2 = TestLayer<maif::nets::conv_t({2, 7, 7}, 1, 4, 2, 0, Activation::identity), 43>;  // 1 x 16 x 16
using Odd = std::tuple<O0, O1, O2>;

// Every layer's output kept, cotangents in their own vectors: the chain the schedule replaces.
template <DecoderPath P, class T, class Layers>
struct TextbookChain {
  static constexpr std::size_t count = std::tuple_size_v<Layers>;
  std::array<std::vector<T>, count> y;
  std::vector<T> scratch = std::vector<T>(DecoderShape<Layers>::max_scratch);

  void forward(const T* z) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (
          [&] {
            using L = std::tuple_element_t<I, Layers>;
            y[I].assign(L::desc.out.size(), T(0));
            const T* x = I == 0 ? z : y[I > 0 ? I - 1 : 0].data();
            if constexpr (P == DecoderPath::reference) {
              layer_forward_reference<T, L>(x, y[I].data());
            } else {
              layer_forward_fast<T, L>(x, y[I].data(), scratch.data());
            }
          }(),
          ...);
    }(std::make_index_sequence<count>{});
  }
  // dz = J^T dy, layer by layer from the last, each with its own stored output.
  template <std::size_t I>
  void vjp_from(std::vector<T> dy, T* dz) {
    using L = std::tuple_element_t<I, Layers>;
    std::vector<T> dx(L::desc.in.size());
    if constexpr (P == DecoderPath::reference) {
      layer_vjp_reference<T, L>(y[I].data(), dy.data(), dx.data());
    } else {
      layer_vjp_fast<T, L>(y[I].data(), dy.data(), dx.data(), scratch.data());
    }
    if constexpr (I == 0) {
      std::copy(dx.begin(), dx.end(), dz);
    } else {
      vjp_from<I - 1>(std::move(dx), dz);
    }
  }
};

template <class T, std::size_t N>
std::array<T, N> seeded(std::uint64_t seed, double scale) {
  std::array<T, N> v{};
  for (std::size_t i = 0; i < N; ++i) v[i] = T(scale * maif::test::seeded_uniform(seed, i));
  return v;
}

template <DecoderPath P, class T, class Layers>
void check_against_textbook_chain() {
  using Shape = DecoderShape<Layers>;
  auto ws = std::make_unique<DecoderWorkspace<T, Layers>>();
  TextbookChain<P, T, Layers> chain;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    CAPTURE(seed);
    const auto z = seeded<T, Shape::input_size>(seed, 1.5);
    decoder_forward<P>(z.data(), *ws);
    chain.forward(z.data());
    const std::vector<T>& g = chain.y[Shape::count - 1];
    REQUIRE(std::memcmp(ws->output(), g.data(), sizeof(T) * Shape::output_size) == 0);
    // The ReLU layers have both signs (the bits mean something) and the tanh_relu layer its zeros.
    const auto activations = []<std::size_t... I>(std::index_sequence<I...>) {
      return std::array<Activation, Shape::count>{Shape::template layer<I>::desc.activation...};
    }(std::make_index_sequence<Shape::count>{});
    for (std::size_t l = 0; l < Shape::count; ++l) {
      if (activations[l] != Activation::relu && activations[l] != Activation::tanh_relu) continue;
      int positive = 0, zero = 0;
      for (T v : chain.y[l]) (v > T(0) ? positive : zero) += 1;
      CHECK(positive > 0);
      CHECK(zero > 0);
    }
    // Two cotangents through the same forward pass (the second VJP reuses what the first did not overwrite).
    for (std::uint64_t c = 0; c < 2; ++c) {
      CAPTURE(c);
      const auto dy = seeded<T, Shape::output_size>(100 * seed + c, 1.0);
      std::copy(dy.begin(), dy.end(), ws->output_cotangent());
      std::array<T, Shape::input_size> dz{}, dz_chain{};
      decoder_vjp<P>(*ws, dz.data());
      chain.template vjp_from<Shape::count - 1>(std::vector<T>(dy.begin(), dy.end()), dz_chain.data());
      CHECK(std::memcmp(dz.data(), dz_chain.data(), sizeof dz) == 0);
      // The output survives the VJP (MAIF reports it as the predicted image).
      CHECK(std::memcmp(ws->output(), g.data(), sizeof(T) * Shape::output_size) == 0);
    }
  }
}

}  // namespace

TEST_CASE("decoder workspace: the ping-pong schedule gives the keep-everything chain's output and dz, bit for bit") {
  SUBCASE("sigmoid, tanh_relu, relu, sigmoid: reference path, double") {
    check_against_textbook_chain<DecoderPath::reference, double, Mixed>();
  }
  SUBCASE("the same, fast path, double") { check_against_textbook_chain<DecoderPath::fast, double, Mixed>(); }
  SUBCASE("the same, reference path, float") { check_against_textbook_chain<DecoderPath::reference, float, Mixed>(); }
  SUBCASE("the same, fast path, float") { check_against_textbook_chain<DecoderPath::fast, float, Mixed>(); }
  SUBCASE("relu layers and an identity output, both paths, float") {
    check_against_textbook_chain<DecoderPath::reference, float, ReluOnly>();
    check_against_textbook_chain<DecoderPath::fast, float, ReluOnly>();
  }
}

TEST_CASE("decoder workspace: what it holds is the schedule's, not every layer's output") {
  using S = DecoderSchedule<Mixed>;
  // Buffer b: the largest output among the layers of parity b (the last layer's cotangent counted).
  CHECK(S::buffer_size[0] == L2::desc.out.size());     // layers 0 and 2: 588 > 48
  CHECK(S::buffer_size[1] == L1::desc.out.size());     // layers 1 and 3: 98 > 35
  CHECK(S::kept_offset[S::count] == 48 + 98);          // the sigmoid and tanh_relu layers' values
  CHECK(S::bits_offset[S::count] == 32);  // one bit per ReLU output, in whole blocks of 512 (16 words)
  auto ws = std::make_unique<DecoderWorkspace<float, Mixed>>();
  CHECK(ws->output_values.size() == 35);
  CHECK(ws->output_cotangent() == ws->buffer1.data());  // the last layer is odd
  // The relu-only decoder keeps bits and nothing else; the sum of its outputs is what the old layout held.
  using R = DecoderSchedule<ReluOnly>;
  CHECK(R::kept_offset[R::count] == 0);
  CHECK(R::bits_offset[R::count] == 16 + 16);
  CHECK(R::buffer_size[0] == 144);  // R0's 36 and R2's 144 (its cotangent)
  CHECK(R::buffer_size[1] == 108);
}

TEST_CASE("decoder workspace: the ReLU bits' whole-layer loops and the sliced units' per-value access agree") {
  // 1500 values: two whole 512-value blocks and a partial one (29 rows of 16 and 12 values); the joint
  // decoder's 128 and 64 (whole rows of a partial block); 100 and 7 (a partial row). Signs from a
  // seeded draw, some exact zeros.
  for (const std::size_t n : {std::size_t{1500}, std::size_t{128}, std::size_t{64}, std::size_t{100}, std::size_t{7}}) {
    CAPTURE(n);
    std::vector<float> y(n);
    for (std::size_t i = 0; i < n; ++i) y[i] = i % 7 == 3 ? 0.0f : maif::test::seeded_uniform(41, i);
    std::vector<std::uint32_t> whole(relu_bit_words(n), 0xdeadbeefu), single(relu_bit_words(n), 0u);
    REQUIRE(whole.size() == (n + 511) / 512 * 16);
    decoder_detail::store_relu_bits(y.data(), n, whole.data());
    for (std::size_t i = 0; i < n; ++i) decoder_detail::set_relu_bit(single.data(), i, y[i] > 0.0f);
    CHECK(whole == single);  // every word, the tail block's unused bits cleared
    std::size_t set = 0;
    for (std::size_t i = 0; i < n; ++i) {
      CHECK(decoder_detail::relu_bit(whole.data(), i) == (y[i] > 0.0f));
      set += decoder_detail::relu_bit(whole.data(), i) ? 1 : 0;
    }
    CHECK(set > 0);
    CHECK(set < n);
    std::vector<float> dy(n), expected(n);
    for (std::size_t i = 0; i < n; ++i) dy[i] = 1.0f + static_cast<float>(i);
    for (std::size_t i = 0; i < n; ++i) expected[i] = y[i] > 0.0f ? dy[i] : 0.0f;
    decoder_detail::apply_relu_bits(whole.data(), n, dy.data());
    CHECK(dy == expected);
  }
}

// The sliced sequence (sliced_decoder.hpp) runs its units over the same workspace, keeping each unit's
// bits or values as it goes and reading the transposed convolutions' packed weights: its output and dz
// are the unsliced reference passes', bit for bit, however the sequence is cut.
template <class Layers>
void check_sliced_against_reference(std::uint32_t slices) {
  using Shape = DecoderShape<Layers>;
  using Plan = SlicedDecoderPlan<Layers, 1>;
  CAPTURE(slices);
  auto whole = std::make_unique<DecoderWorkspace<float, Layers>>();
  auto sliced = std::make_unique<DecoderWorkspace<float, Layers>>();
  const auto z = seeded<float, Shape::input_size>(7, 1.5);
  const auto dy = seeded<float, Shape::output_size>(8, 1.0);
  decoder_forward<DecoderPath::reference>(z.data(), *whole);
  std::copy(dy.begin(), dy.end(), whole->output_cotangent());
  std::array<float, Shape::input_size> dz_whole{}, dz_sliced{};
  std::vector<float> g(Shape::output_size);
  std::copy(whole->output(), whole->output() + Shape::output_size, g.begin());
  decoder_vjp<DecoderPath::reference>(*whole, dz_whole.data());

  SlicedDecoderCursor cursor{};
  const auto pixel = [&](std::size_t p, float g_p) {
    CHECK(std::memcmp(&g_p, &g[p], sizeof g_p) == 0);
    return dy[p];
  };
  for (std::uint32_t k = 0; k < slices; ++k)
    run_sliced_decoder<float, Layers, 1>(cursor, sliced_decoder_target(Plan::total_work, k, slices), k + 1 == slices,
                                         z.data(), *sliced, dz_sliced.data(), pixel);
  CHECK(cursor.stage == Plan::done_stage);
  CHECK(std::memcmp(sliced->output(), g.data(), sizeof(float) * Shape::output_size) == 0);
  CHECK(std::memcmp(dz_sliced.data(), dz_whole.data(), sizeof dz_whole) == 0);
}

TEST_CASE("decoder workspace: the sliced units give the unsliced reference passes' output and dz, bit for bit") {
  for (std::uint32_t slices : {1u, 3u, 17u, 200u}) {
    check_sliced_against_reference<Mixed>(slices);
    check_sliced_against_reference<ReluOnly>(slices);
    check_sliced_against_reference<Odd>(slices);
  }
}
