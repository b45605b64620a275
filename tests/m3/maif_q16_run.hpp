#pragma once
// A short run of the fixed-point MAIF (Maif<Q15_16, fixture32_q16>: int16 decoders, the law in Q formats)
// on integer-only synthetic inputs, shared by the Cortex-M3 image (m3_maif_main.cpp, no FPU, no float
// helper linked) and the x86-64 test (tests/maif/test_maif_fixed.cpp): both hash every output word of
// every step (FNV-1a over the raw torques, fault bits, F and g_q) and must print the same hash, the
// one recorded here. Everything is formed at compile time (constexpr parameters, limits and
// controller), so no float conversion is left for run time.
// The same run with the visual pathway time-sliced (run_maif_q16<Slices>, Slices > 1: the image term
// spread over Slices periods, maif_fixed.hpp) has its own recorded hash, kMaifQ16SlicedHash (Slices 10),
// and also hashes each step's visual work.
// Re-record after a deliberate change of the fixed-point arithmetic: run maif_fixed_tests, which
// prints the hashes it computed, and update kMaifQ16Hash / kMaifQ16SlicedHash.
#include <array>
#include <cstddef>
#include <cstdint>

#include "maif/kernel/maif_fixed.hpp"
#include "maif/model/fixture32_q16.hpp"

namespace maif::m3 {

using Q = kernel::Q15_16;
using Model = model::fixture32_q16;
using FixedMaif = kernel::Maif<Q, Model>;

inline constexpr int kMaifQ16Steps = 60;
inline constexpr std::uint64_t kMaifQ16Hash = 0xfaf11451e3f7bbc8ULL;
inline constexpr int kMaifQ16Slices = 10;
inline constexpr std::uint64_t kMaifQ16SlicedHash = 0xdccad9cacc270faaULL;

constexpr kernel::MaifParameters<Q, Model> maif_q16_parameters(int slices = 1, int period = 10) {
  kernel::MaifParameters<Q, Model> p;
  p.k_v = kernel::Q4_27(1e-3);
  p.z_rate = Q(8000);
  p.k_a = Q(700);
  p.var_q = kernel::filled<Q, 7>(Q(1));
  p.visual_period = period;
  p.visual_slices = slices;
  return p;
}

struct MaifQ16Run {
  FixedMaif::State state{};
  FixedMaif::Workspace ws{};
  std::array<Q, Model::image_size> goal_image{};
};

inline std::uint64_t fnv1a(std::uint64_t h, std::uint32_t word) {
  for (int b = 0; b < 4; ++b) {
    h ^= (word >> (8 * b)) & 0xffu;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// `before` / `after` are called around every step (a timer on the M3; no-ops on the host). Period and
// steps other than the recorded run's (10, kMaifQ16Steps) are for instruction counts only.
template <int Slices = 1, int Period = 10, class Before, class After>
std::uint64_t run_maif_q16(MaifQ16Run& r, Before before, After after, int steps = kMaifQ16Steps) {
  static constexpr FixedMaif maif(maif_q16_parameters(Slices, Period), kernel::panda_joint_limits<Q>());
  for (std::size_t p = 0; p < Model::image_size; ++p)
    r.goal_image[p] = Q::from_raw(static_cast<std::int32_t>((p * 2654435761u) % 65536u));  // [0, 1)
  std::array<Q, Model::latent_size> z0{};
  for (std::size_t i = 0; i < z0.size(); ++i) z0[i] = Q::from_raw(static_cast<std::int32_t>(i * 977) - 30000);
  kernel::JointSensors<Q, 7> s{};
  kernel::MaifGoal<Q, 7> goal{{}, r.goal_image.data()};
  for (std::size_t j = 0; j < 7; ++j) {
    s.q[j] = Q::from_raw(static_cast<std::int32_t>(j * 4099) - 12000);
    goal.q[j] = Q::from_raw(static_cast<std::int32_t>(j * 3001) + 5000);
  }
  std::uint64_t h = 0xcbf29ce484222325ULL;
  h = fnv1a(h, maif.reset(r.state, z0.data(), s).fault() ? 1u : 0u);
  h = fnv1a(h, maif.warm_up(r.state, r.ws, s, nullptr, 5).fault() ? 1u : 0u);
  for (int k = 0; k < steps; ++k) {
    before();
    const FixedMaif::Output out = maif.step(r.state, r.ws, s, nullptr, goal);
    after();
    for (std::size_t j = 0; j < 7; ++j) {
      h = fnv1a(h, static_cast<std::uint32_t>(out.torque[j].raw()));
      h = fnv1a(h, static_cast<std::uint32_t>(out.mu[j].raw()));
      // A stand-in plant in integers: qdot += tau / 64 per step, q += qdot / 1024.
      s.qdot[j] = s.qdot[j] + Q::from_raw(out.torque[j].raw() / 64);
      s.q[j] = s.q[j] + Q::from_raw(s.qdot[j].raw() / 1024);
    }
    h = fnv1a(h, static_cast<std::uint32_t>(out.free_energy.raw()));
    h = fnv1a(h, (out.status.fault() ? 1u : 0u) | (out.status.saturated ? 2u : 0u) | (out.status.rate_limited ? 4u : 0u) |
                     (out.visual_updated ? 8u : 0u));
    if constexpr (Slices > 1) h = fnv1a(h, out.visual_work);
  }
  return h;
}

}  // namespace maif::m3
