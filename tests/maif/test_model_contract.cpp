// The model contract (maif/kernel/model.hpp) on a small fixture model: a type with everything a
// model needs satisfies MaifModel and runs the MAIF step (fast path = reference path); a type that
// lacks a member, or a transposed convolution without its packed weights, does not satisfy it (so
// Maif<T, M> rejects it with the concept's name).
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <memory>
#include <tuple>

#include "maif/kernel/maif.hpp"
#include "maif/kernel/model.hpp"
#include "test_layer_fixtures.hpp"
#include "tiny_model.hpp"

namespace {

using maif::kernel::Activation;
using maif::test::TestLayer;

using maif::test::TinyModel;
using maif::test::TinyVisual;
using maif::test::TinyProprio;

struct MissingPixelVariances {  // TinyModel without sigma_v
  static constexpr std::size_t joint_count = 7, latent_size = 4, image_height = 4, image_width = 4, image_size = 16;
  static constexpr float q_mean[7] = {}, q_std[7] = {}, sigma_q[7] = {};
  using visual_decoder = TinyVisual;
  using proprio_decoder = TinyProprio;
};

template <class L>
struct Unpacked {  // a transposed convolution as PyTorch stores it, without the fast path's layouts
  static constexpr maif::kernel::LayerDesc desc = L::desc;
  static constexpr const auto& weight = L::weight;
  static constexpr const auto& bias = L::bias;
};

struct UnpackedVisualDecoder : TinyModel {
  using visual_decoder =
      std::tuple<std::tuple_element_t<0, TinyVisual>, Unpacked<std::tuple_element_t<1, TinyVisual>>>;
};

struct WrongVarianceCount : TinyModel {
  static constexpr float sigma_v[15] = {};
};

static_assert(maif::kernel::MaifModel<TinyModel>);
static_assert(!maif::kernel::MaifStartupModel<TinyModel>);  // no encoders
static_assert(!maif::kernel::MaifModel<MissingPixelVariances>);
static_assert(!maif::kernel::MaifModel<UnpackedVisualDecoder>);
static_assert(!maif::kernel::MaifModel<WrongVarianceCount>);
static_assert(maif::kernel::DecoderLayer<std::tuple_element_t<1, TinyVisual>>);
static_assert(!maif::kernel::DecoderLayer<Unpacked<std::tuple_element_t<1, TinyVisual>>>);
static_assert(maif::kernel::NetworkLayer<Unpacked<std::tuple_element_t<1, TinyVisual>>>);

template <maif::kernel::DecoderPath P>
maif::kernel::MaifOutput<double, TinyModel> run_tiny(int steps) {
  using namespace maif::kernel;
  MaifParameters<double, TinyModel> p;
  p.k_v = 0.5;
  const Maif<double, TinyModel, P> maif(p, panda_joint_limits<double>());
  auto state = std::make_unique<MaifState<double, TinyModel>>();
  auto ws = std::make_unique<MaifWorkspace<double, TinyModel>>();
  std::array<double, 4> z0{0.3, -0.2, 0.5, 0.1};
  std::array<double, 16> image{}, goal_image{};
  for (std::size_t i = 0; i < 16; ++i) {
    image[i] = 0.5 + 0.3 * std::sin(0.7 * static_cast<double>(i));
    goal_image[i] = 0.5 + 0.3 * std::cos(0.7 * static_cast<double>(i));
  }
  const JointSensors<double, 7> sensors{{0.1, -0.2, 0, -1, 0, 1, 0.2}, {}};
  REQUIRE(!maif.reset(*state, z0.data(), sensors).fault());
  const MaifGoal<double, 7> goal{{0.3, 0.1, 0, -1.2, 0, 1.1, 0.1}, goal_image.data()};
  MaifOutput<double, TinyModel> out{};
  for (int k = 0; k < steps; ++k) out = maif.step(*state, *ws, sensors, image.data(), goal);
  return out;
}

}  // namespace

TEST_CASE("a small fixture model satisfies the contract and runs MAIF: fast path = reference path") {
  const auto fast = run_tiny<maif::kernel::DecoderPath::fast>(50);
  const auto reference = run_tiny<maif::kernel::DecoderPath::reference>(50);
  CHECK(!fast.status.fault());
  CHECK(fast.visual_updated);
  CHECK(fast.free_energy > 0);
  CHECK(fast.free_energy == doctest::Approx(reference.free_energy).epsilon(1e-12));
  for (std::size_t j = 0; j < 7; ++j) {
    CHECK(fast.torque[j] == doctest::Approx(reference.torque[j]).epsilon(1e-12));
    CHECK(fast.mu[j] == doctest::Approx(reference.mu[j]).epsilon(1e-12));
  }
}
