// dataset_motion (maif dataset-stats): the step between consecutive samples and the per-joint coverage
// on arrays whose answers are known by construction; q.npy read on its own; bad input refused.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "maif/nets/dataset_motion.hpp"
#include "maif/nets/npy.hpp"
#include "scratch_dir.hpp"

using maif::nets::dataset_motion;

TEST_CASE("dataset motion: a ramp moves the same step every sample, a resting arm does not move") {
  // 101 samples, q1 rising by 0.01 rad per sample, the others still: every step is 0.01.
  std::vector<float> ramp(101 * 7, 0.25f);
  for (std::size_t i = 0; i <= 100; ++i) ramp[7 * i] = static_cast<float>(0.01 * static_cast<double>(i));
  const auto m = dataset_motion(ramp);
  CHECK(m.samples == 101);
  CHECK(m.step_p10 == doctest::Approx(0.01).epsilon(1e-5));
  CHECK(m.step_p90 == doctest::Approx(0.01).epsilon(1e-5));
  CHECK(m.share_below_0005 == 0.0);
  CHECK(m.share_below_002 == 1.0);
  // Nearest rank of 0, 0.01, ..., 1.00: p2 is the ceil(0.02 * 101) = 3rd value, p98 the ceil(98.98) = 99th.
  CHECK(m.q_p2[0] == doctest::Approx(0.02).epsilon(1e-5));
  CHECK(m.q_p98[0] == doctest::Approx(0.98).epsilon(1e-5));
  CHECK(m.q_p50[3] == doctest::Approx(0.25));

  // Half the samples repeat their predecessor (a goal reached and held): half the steps are at rest.
  std::vector<float> held;
  for (int i = 0; i < 50; ++i)
    for (int rep = 0; rep < 2; ++rep)
      for (int j = 0; j < 7; ++j) held.push_back(static_cast<float>(0.1 * i));
  const auto h = dataset_motion(held);
  CHECK(h.share_below_0005 == doctest::Approx(50.0 / 99.0));
}

TEST_CASE("dataset motion: bad arrays are refused") {
  CHECK_THROWS_AS(dataset_motion(std::vector<float>(7, 0.0f)), std::invalid_argument);  // one sample
  CHECK_THROWS_AS(dataset_motion(std::vector<float>(20, 0.0f)), std::invalid_argument);  // not N x 7
  std::vector<float> nan(14, 0.0f);
  nan[9] = std::nanf("");
  CHECK_THROWS_AS(dataset_motion(nan), std::invalid_argument);
}

TEST_CASE("dataset motion: q.npy is read alone, its shape checked") {
  const auto dir = maif::test::scratch_dir("dataset_motion");
  std::filesystem::create_directories(dir);
  std::vector<float> q(3 * 7, 0.5f);
  maif::nets::write_npy((dir / "q.npy").string(), maif::nets::NpyType::float32, {3, 7}, q.data(), q.size() * 4);
  CHECK(maif::nets::read_joint_angles(dir.string()) == q);
  maif::nets::write_npy((dir / "q.npy").string(), maif::nets::NpyType::float32, {7, 3}, q.data(), q.size() * 4);
  CHECK_THROWS_AS(maif::nets::read_joint_angles(dir.string()), std::invalid_argument);
  std::filesystem::remove(dir / "q.npy");
  CHECK_THROWS(maif::nets::read_joint_angles(dir.string()));
}
