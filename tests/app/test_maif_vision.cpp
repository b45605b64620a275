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
  CHECK(largest_difference > 0.001);  // 2.6 mm measured at the default k_v 1e-4 (goal 5: 0.3 seeing, 2.9 covered)
}
