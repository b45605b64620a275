// The camera is in the loop (issue 10): with the shipped model and the tuned defaults, covering the
// camera changes MAIF's result on the paper's sequence while both still reach every goal within 1 cm.
// (That the camera improves the result does not hold with this model: README, "MAIF" and "Claims".)
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <nlohmann/json.hpp>

#include "run_maif.hpp"

namespace {

nlohmann::json sim(const std::string& name, const std::string& args) {
  return maif::test::run_sim("maif_vision_" + name, "--plots off " + args);
}

double final_ee_error(const nlohmann::json& s, int goal = 0) { return s["goals"][goal]["ee_error_final_m"].get<double>(); }

}  // namespace

TEST_CASE("covering the camera changes MAIF's result on the sequence, and both still reach every goal") {
  const auto seeing = sim("seeing", "--controller maif --task sequence");
  const auto covered = sim("covered", "--controller maif --task sequence --occlusion on");
  double largest_difference = 0;
  for (int g = 0; g < 5; ++g) {
    CHECK(final_ee_error(seeing, g) < 0.01);
    CHECK(final_ee_error(covered, g) < 0.01);
    largest_difference = std::max(largest_difference, std::abs(final_ee_error(seeing, g) - final_ee_error(covered, g)));
  }
  CAPTURE(largest_difference);
  CHECK(largest_difference > 0.001);  // 1.7 mm measured at the default k_v 1e-4 (goal 5: 0.3 seeing, 2.0 covered)
}

// The vision issue's encoder-bias experiment on the sequence's first goal (q1 and q2 read 0.1 rad high,
// the camera sees the true arm, the goal is given as joints and as its image): with the visual action
// term MAIF ends closer to the true goal than PAIF (default build, default k_v 1e-4: 85 against 107 mm;
// at k_v 5e-4 64 against 95 mm mean over the sequence, README, "MAIF"). What does not hold is not
// asserted: with the camera covered, the visual action on a black frame ends about as close, and the
// issue's 3x is not reached.
TEST_CASE("encoder bias: MAIF with the visual action ends closer to the true goal than PAIF") {
  const std::string task = "--task goal --q-goal 1.0,0.5,0,-2.0,0,2.5,0 --goal-time 4 --q-bias 0.1,0.1,0,0,0,0,0 ";
  const auto seeing = sim("bias_seeing", task + "--controller maif --maif-k-a-v 30");
  const auto paif = sim("bias_paif", task + "--controller paif");
  const double e_seeing = final_ee_error(seeing), e_paif = final_ee_error(paif);
  CAPTURE(e_seeing);
  CAPTURE(e_paif);
  CHECK(seeing["nan_steps"] == 0);
  CHECK(e_seeing < 0.85 * e_paif);
}
