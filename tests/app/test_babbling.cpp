// Motor babbling (app/babbling.hpp): the dataset depends on the seed only, not on how many worker
// threads fill it, and what it records is the arm the camera saw. Also built under ThreadSanitizer
// (label tsan), where the two-worker case checks the pool itself: chunks claimed through an atomic,
// each worker with its own plant, camera (OSMesa context) and controller, rows written disjointly.
#include <doctest/doctest.h>

#include <algorithm>
#include <stdexcept>

#include "babbling.hpp"
#include "maif/plant/arm_description.hpp"

namespace {

const maif::plant::ArmDescription& panda_with_hand() {
  static const maif::plant::ArmDescription arm = maif::plant::load_shipped_arm({.with_hand = true});
  return arm;
}

maif::app::BabblingConfig small_run(int threads) {
  maif::app::BabblingConfig c;
  c.samples = 50;          // three chunks, the last one short
  c.chunk_samples = 20;
  c.image_size = 32;
  c.goal_time_s = 0.25;
  c.sample_interval_s = 0.01;
  c.seed = 5;
  c.threads = threads;
  return c;
}

maif::nets::Dataset run(const maif::app::BabblingConfig& c, std::size_t& last_done) {
  return maif::app::babble(panda_with_hand(), c, [&](std::size_t done, std::size_t total) {
    CHECK(done <= total);
    last_done = done;
  });
}

}  // namespace

TEST_CASE("babbling: one and two worker threads give the same dataset, and it records the arm") {
  std::size_t done1 = 0, done2 = 0;
  const maif::nets::Dataset one = run(small_run(1), done1);
  const maif::nets::Dataset two = run(small_run(2), done2);
  CHECK(done1 == 50);
  CHECK(done2 == 50);
  REQUIRE(one.size() == 50);
  REQUIRE(two.size() == 50);
  CHECK(one.q == two.q);
  CHECK(one.qdot == two.qdot);
  CHECK(one.images == two.images);

  // Every frame shows the arm (a lit, non-empty region on the black background), and the frames move:
  // the arm is driven towards a new goal every 0.25 s.
  for (std::size_t i = 0; i < one.size(); ++i) {
    const auto* img = one.image(i);
    const auto lit = std::count_if(img, img + one.image_size(), [](std::uint8_t v) { return v > 0; });
    CHECK(lit > 20);
  }
  CHECK(!std::equal(one.image(0), one.image(0) + one.image_size(), one.image(19)));
  // Each chunk starts from home (q4 = -0.0698) with its own goals: after the first sample (10 ms) the arm
  // is still near home, and chunks 0 and 1 end in different poses.
  for (std::size_t chunk_start : {0u, 20u, 40u}) CHECK(one.joints(chunk_start)[3] == doctest::Approx(-0.0698).epsilon(0.05));
  bool differ = false;
  for (int j = 0; j < 7; ++j) differ = differ || one.joints(19)[j] != one.joints(39)[j];
  CHECK(differ);
}

TEST_CASE("babbling: the dataset records whether the hand was on the arm, and the camera sees it") {
  maif::app::BabblingConfig c = small_run(1);
  c.samples = 20;
  const auto no_progress = [](std::size_t, std::size_t) {};
  const maif::plant::ArmDescription bare = maif::plant::load_shipped_arm({.with_hand = false});
  const maif::nets::Dataset without = maif::app::babble(bare, c, no_progress);
  const maif::nets::Dataset with = maif::app::babble(panda_with_hand(), c, no_progress);
  CHECK(without.meta.at("hand") == false);
  CHECK(with.meta.at("hand") == true);
  // The first frame (10 ms after home, both arms still there): the hand adds lit pixels at the flange.
  const auto lit = [](const maif::nets::Dataset& d) {
    return std::count_if(d.image(0), d.image(0) + d.image_size(), [](std::uint8_t v) { return v > 0; });
  };
  CAPTURE(lit(without));
  CAPTURE(lit(with));
  CHECK(lit(with) > lit(without));  // measured: 67 against 60 of 1,024
}

TEST_CASE("babbling: only a baseline controller can drive it, and bad sizes are refused") {
  std::size_t done = 0;
  auto c = small_run(1);
  c.controller = "maif";
  CHECK_THROWS_AS(run(c, done), std::invalid_argument);
  c = small_run(1);
  c.threads = 0;
  CHECK_THROWS_AS(run(c, done), std::invalid_argument);
}
