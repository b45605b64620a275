// Int16 rows of a fully connected decoder layer (maif/kernel/int16_rows.hpp, maif-codegen --fc-int16-rows):
// the fast path over row_weights * row_scale computes exactly what it computes over those dequantised
// weights stored as float (the same bits, forward and VJP, float and double), the sliced units agree with
// the reference over them; and, on fixture32 generated with --fc-int16-rows 1 (maif_model_tests only),
// every row's scale is a power of two, every weight within half a step of the float weight, each row uses
// the int16 range, and the MAIF step over it stays within 1e-4 of the float model's reference step.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <algorithm>
#include <cstring>
#include <vector>

#include "maif/kernel/decoder_layers.hpp"
#include "maif/kernel/sliced_decoder.hpp"
#include "test_layer_fixtures.hpp"

#ifdef MAIF_INT16_ROWS_MODELS
#include <memory>

#include "maif/kernel/maif.hpp"
#include "maif/model/fixture32.hpp"
#include "maif/model/fixture32_rows.hpp"
#endif

namespace {

using maif::kernel::DecoderPath;
using maif::kernel::LayerDesc;

// Seeded int16 rows with scales 2^-(6 + o % 9), one all-zero row, one row with a single non-zero weight,
// and `weight` the same values dequantised (exact in float: at most 16 significant bits).
template <LayerDesc D, std::uint64_t Seed>
struct RowsData {
  static constexpr std::size_t in = D.in.size(), out = D.out.size();
  std::array<std::int16_t, in * out> q{};
  std::array<float, out> scale{};
  std::array<float, in * out> weight{};
  constexpr RowsData() {
    for (std::size_t o = 0; o < out; ++o) {
      float s = 1.0f;
      for (std::size_t k = 0; k < 6 + o % 9; ++k) s *= 0.5f;
      scale[o] = s;
      for (std::size_t i = 0; i < in; ++i) {
        const float u = maif::test::seeded_uniform(Seed, o * in + i);
        std::int16_t v = static_cast<std::int16_t>(u * 32767.0f);
        if (o == 2) v = 0;
        if (o == 3) v = i == 5 ? std::int16_t{-32767} : std::int16_t{0};
        q[o * in + i] = v;
        weight[o * in + i] = static_cast<float>(v) * s;
      }
    }
  }
};

template <LayerDesc D, std::uint64_t Seed>
struct FcWithRows {
  static constexpr LayerDesc desc = D;
  static constexpr RowsData<D, Seed> data{};
  static constexpr const auto& weight = data.weight;
  static constexpr std::array<float, D.bias_count()> bias = maif::test::seeded_values<D.bias_count()>(Seed + 1000, 0.2f);
  static constexpr const auto& row_weights = data.q;
  static constexpr const auto& row_scale = data.scale;
};

// The same layer with the dequantised weights as float and no rows.
template <class L>
struct FloatTwin {
  static constexpr LayerDesc desc = L::desc;
  static constexpr const auto& weight = L::weight;
  static constexpr const auto& bias = L::bias;
};

using maif::nets::Activation;
// 70 inputs: four vectors of 16 and a tail; 24 outputs (whole register blocks); 40 -> 9 (a tail of rows).
using RowsRelu = FcWithRows<maif::nets::fc({70, 1, 1}, {24, 1, 1}, Activation::relu), 51>;
using RowsIdentity = FcWithRows<maif::nets::fc({2, 4, 5}, {9, 1, 1}, Activation::identity), 52>;
static_assert(maif::kernel::Int16RowLayer<RowsRelu> && !maif::kernel::Int16RowLayer<FloatTwin<RowsRelu>>);

template <class T>
std::vector<T> seeded(std::size_t n, std::uint64_t seed) {
  std::vector<T> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = T(maif::test::seeded_uniform(seed, i));
  return v;
}

template <class T, class L>
void fast_pass(const std::vector<T>& x, const std::vector<T>& dy_in, std::vector<T>& y, std::vector<T>& dx) {
  y.assign(L::desc.out.size(), T(0));
  dx.assign(L::desc.in.size(), T(0));
  std::vector<T> scratch(maif::kernel::fast_scratch_size<L>()), dy = dy_in;
  maif::kernel::layer_forward_fast<T, L>(x.data(), y.data(), scratch.data());
  maif::kernel::layer_vjp_fast<T, L>(y.data(), dy.data(), dx.data(), scratch.data());
}

template <class T, class L>
void check_rows_equal_dequantised_floats() {
  const auto x = seeded<T>(L::desc.in.size(), 61), dy = seeded<T>(L::desc.out.size(), 62);
  std::vector<T> y_rows, dx_rows, y_float, dx_float;
  fast_pass<T, L>(x, dy, y_rows, dx_rows);
  fast_pass<T, FloatTwin<L>>(x, dy, y_float, dx_float);
  CHECK(std::memcmp(y_rows.data(), y_float.data(), y_rows.size() * sizeof(T)) == 0);
  CHECK(std::memcmp(dx_rows.data(), dx_float.data(), dx_rows.size() * sizeof(T)) == 0);
  int live = 0;  // the ReLU case must exercise both skipped and used rows
  for (T v : y_rows) live += v > T(0) ? 1 : 0;
  CHECK(live > 0);
  if (L::desc.activation == Activation::relu) CHECK(live < static_cast<int>(y_rows.size()));
}

// The sliced units (sliced_decoder.hpp) over int16 rows against the reference path over the dequantised
// floats: the VJP gathers sum in the reference's order; the forward adds the bias last, so to rounding.
template <class L>
void check_sliced_units() {
  using Twin = FloatTwin<L>;
  constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
  const auto x = seeded<float>(in, 71), dy = seeded<float>(out, 72);
  std::vector<float> y_ref(out), y_sliced(out), dx_ref(in), dx_sliced(in);
  maif::kernel::layer_forward_reference<float, Twin>(x.data(), y_ref.data());
  for (std::uint32_t e = 0; e < out; ++e) maif::kernel::sliced_detail::forward_unit<float, L>(x.data(), y_sliced.data(), e);
  float scale = 0;
  for (float v : y_ref) scale = std::fmax(scale, std::fabs(v));
  for (std::size_t o = 0; o < out; ++o) CHECK(std::fabs(y_sliced[o] - y_ref[o]) <= 1e-6f * scale);
  maif::kernel::layer_input_vjp_reference<float, Twin>(dy.data(), dx_ref.data());
  const auto identity = [](std::size_t, float v) { return v; };
  std::vector<float> dy_scaled(out);  // a sliced FC VJP unit over int16 rows reads d[o] row_scale[o]
  for (std::size_t o = 0; o < out; ++o) dy_scaled[o] = dy[o] * L::row_scale[o];
  for (std::uint32_t e = 0; e < in; ++e)
    maif::kernel::sliced_detail::vjp_unit<float, L>(dy_scaled.data(), dx_sliced.data(), e, identity);
  float dscale = 0;
  for (float v : dx_ref) dscale = std::fmax(dscale, std::fabs(v));
  for (std::size_t i = 0; i < in; ++i) CHECK(std::fabs(dx_sliced[i] - dx_ref[i]) <= 1e-6f * dscale);
}

#ifdef MAIF_INT16_ROWS_MODELS
// A generated layer's rows against its float weights.
template <class L>
void check_generated_rows() {
  constexpr std::size_t in = L::desc.in.size(), out = L::desc.out.size();
  for (std::size_t o = 0; o < out; ++o) {
    const float s = L::row_scale[o];
    int e = 0;
    REQUIRE(std::frexp(s, &e) == 0.5f);  // a power of two
    int largest = 0;
    double worst = 0;
    for (std::size_t i = 0; i < in; ++i) {
      const int q = L::row_weights[o * in + i];
      largest = std::max(largest, std::abs(q));
      worst = std::fmax(worst, std::fabs(static_cast<double>(q) * s - static_cast<double>(L::weight[o * in + i])));
    }
    CHECK(worst <= 0.5 * s);
    CHECK(largest <= 32767);
    CHECK(largest >= 16384);  // the row uses its 15 bits
  }
}
#endif

}  // namespace

TEST_CASE("int16 rows: the fast path equals the fast path over the dequantised float weights, bit for bit") {
  check_rows_equal_dequantised_floats<float, RowsRelu>();
  check_rows_equal_dequantised_floats<float, RowsIdentity>();
  check_rows_equal_dequantised_floats<double, RowsRelu>();
  check_rows_equal_dequantised_floats<double, RowsIdentity>();
}

TEST_CASE("int16 rows: the sliced units agree with the reference over the dequantised weights") {
  check_sliced_units<RowsRelu>();
  check_sliced_units<RowsIdentity>();
}

#ifdef MAIF_INT16_ROWS_MODELS
TEST_CASE("int16 rows of a generated model: power-of-two scales, half a step from the float weights, whole range") {
  using Rows = maif::model::fixture32_rows;
  using First = std::tuple_element_t<0, Rows::visual_decoder>;
  static_assert(maif::kernel::Int16RowLayer<First>, "--fc-int16-rows 1: every decoder FC layer has rows");
  static_assert(maif::kernel::Int16RowLayer<std::tuple_element_t<0, Rows::proprio_decoder>>);
  static_assert(!maif::kernel::Int16RowLayer<std::tuple_element_t<0, maif::model::fixture32::visual_decoder>>,
                "off by default");
  check_generated_rows<First>();
  check_generated_rows<std::tuple_element_t<0, Rows::proprio_decoder>>();
}

TEST_CASE("int16 rows: a sliced visual sequence gives the unsliced fast path's dz to rounding (fixture32 with rows)") {
  using namespace maif::kernel;
  using Layers = maif::model::fixture32_rows::visual_decoder;
  using Shape = DecoderShape<Layers>;
  auto ws = std::make_unique<DecoderWorkspace<float, Layers>>();
  std::array<float, Shape::input_size> z{};
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = 0.5f * std::sin(0.37f * static_cast<float>(i) + 0.1f);
  const auto pixel_cotangent = [](std::size_t p, float g) { return g - 0.3f - 0.1f * std::sin(0.05f * static_cast<float>(p)); };
  decoder_forward<DecoderPath::fast>(z.data(), *ws);
  float* dy = ws->output_cotangent();
  const float* g = ws->output();
  std::vector<float> cot(Shape::output_size);
  for (std::size_t p = 0; p < cot.size(); ++p) cot[p] = pixel_cotangent(p, g[p]);
  std::copy(cot.begin(), cot.end(), dy);
  std::array<float, Shape::input_size> dz_unsliced{}, dz_sliced{};
  decoder_vjp<DecoderPath::fast>(*ws, dz_unsliced.data());
  constexpr std::uint32_t slices = 7;
  using Plan = SlicedDecoderPlan<Layers, 1>;
  SlicedDecoderCursor cursor{};
  bool done = false;
  for (std::uint32_t k = 0; k < slices; ++k)
    done = run_sliced_decoder<float, Layers, 1>(cursor, sliced_decoder_target(Plan::total_work, k, slices), false, z.data(),
                                                *ws, dz_sliced.data(), pixel_cotangent);
  REQUIRE(done);
  float scale = 0;
  for (float v : dz_unsliced) scale = std::fmax(scale, std::fabs(v));
  REQUIRE(scale > 0);
  for (std::size_t i = 0; i < z.size(); ++i) CHECK(std::fabs(dz_sliced[i] - dz_unsliced[i]) <= 1e-5f * scale);
}

TEST_CASE("int16 rows: the MAIF step over them stays within 1e-4 of the float model's reference step (fixture32)") {
  using namespace maif::kernel;
  using Rows = maif::model::fixture32_rows;
  using Float = maif::model::fixture32;
  struct Pair {
    Maif<float, Rows, DecoderPath::fast> rows;
    MaifState<float, Rows> rows_state{};
    MaifWorkspace<float, Rows> rows_ws{};
    Maif<float, Float, DecoderPath::reference> ref;
    MaifState<float, Float> ref_state{};
    MaifWorkspace<float, Float> ref_ws{};
    Pair() : rows(MaifParameters<float, Rows>{}, panda_joint_limits<float>()), ref(MaifParameters<float, Float>{}, panda_joint_limits<float>()) {}
  };
  auto p = std::make_unique<Pair>();
  std::array<float, Float::latent_size> z0{};
  for (std::size_t i = 0; i < z0.size(); ++i) z0[i] = 0.5f * std::sin(0.41f * static_cast<float>(i) + 0.3f);
  std::vector<float> image(Float::image_size), goal_image(Float::image_size);
  for (std::size_t i = 0; i < image.size(); ++i) {
    image[i] = 0.3f + 0.2f * std::sin(0.01f * static_cast<float>(i));
    goal_image[i] = 0.25f + 0.2f * std::cos(0.02f * static_cast<float>(i));
  }
  const JointSensors<float, 7> sensors{{0.2f, -0.1f, 0, -1.2f, 0, 1, 0}, {}};
  p->rows.reset(p->rows_state, z0.data(), sensors);
  p->ref.reset(p->ref_state, z0.data(), sensors);
  const MaifGoal<float, 7> goal{filled<float, 7>(0.3f), goal_image.data()};
  for (int k = 0; k < 5; ++k) {
    const auto a = p->rows.step(p->rows_state, p->rows_ws, sensors, image.data(), goal);
    const auto b = p->ref.step(p->ref_state, p->ref_ws, sensors, image.data(), goal);
    REQUIRE_FALSE(a.status.fault());
    for (std::size_t j = 0; j < 7; ++j) CHECK(a.torque[j] == doctest::Approx(b.torque[j]).epsilon(1e-4));
    CHECK(a.free_energy == doctest::Approx(b.free_energy).epsilon(1e-4));
  }
  double worst = 0;
  for (std::size_t i = 0; i < Float::latent_size; ++i)
    worst = std::fmax(worst, std::fabs(double(p->rows_state.z[i]) - double(p->ref_state.z[i])));
  CAPTURE(worst);
  CHECK(worst < 1e-4);
}
#endif
