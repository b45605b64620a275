// The camera is in the loop (issue 10): with the shipped model and the tuned defaults, covering the
// camera makes MAIF's final errors on the paper's sequence larger while both still reach every goal
// within 1 cm, and under an encoder bias the camera, not the visual action term on a black frame, is
// what pulls the arm towards the true goal. (What does not hold with this model, the camera lowering
// the EE RMSE under joint noise 0.5 and the bias's 3x: README, "MAIF" and "Claims".)
#include <doctest/doctest.h>

#include <string>
#include <nlohmann/json.hpp>

#include "run_maif.hpp"

namespace {

nlohmann::json vision_sim(const std::string& name, const std::string& args) {
  return maif::test::run_sim("maif_vision_" + name, "--plots off " + args);
}

double final_ee_error(const nlohmann::json& s, int goal = 0) { return s["goals"][goal]["ee_error_final_m"].get<double>(); }

}  // namespace

TEST_CASE("covering the camera makes MAIF's sequence less exact, and both still reach every goal") {
  const auto seeing = vision_sim("seeing", "--controller maif --task sequence");
  const auto covered = vision_sim("covered", "--controller maif --task sequence --occlusion on");
  double mean_seeing = 0, mean_covered = 0;
  for (int g = 0; g < 5; ++g) {
    CHECK(final_ee_error(seeing, g) < 0.01);
    CHECK(final_ee_error(covered, g) < 0.01);
    mean_seeing += final_ee_error(seeing, g) / 5;
    mean_covered += final_ee_error(covered, g) / 5;
  }
  CAPTURE(mean_seeing);
  CAPTURE(mean_covered);
  // Measured at the default k_v 1e-4 with the shipped model: 1.4 mm seeing, 2.2 mm covered (0.8 2.8 0.7
  // 1.4 1.4 against 2.7 2.3 2.3 1.8 1.7 mm); the first model's were 1.4 and 2.5 mm.
  CHECK(mean_covered > 1.4 * mean_seeing);
}

// The vision issue's encoder-bias experiment (q1 and q2 read 0.1 rad high, the camera sees the true arm,
// the goal is given as joints and as its image), on the sequence's second goal reached from home: with
// the visual action term MAIF ends closer to the true goal than PAIF and than MAIF with the same term and
// the camera covered (default build, default k_v 1e-4, the shipped model: 65.1 against 88.3 and 107.9
// mm; from home to the third goal 70.6 against 92.4 and 117.0). Not on every goal: from home to the first
// goal the camera run ends farther off than the covered one, and over the whole sequence (README, "MAIF")
// the camera is 1.1x closer than covered and 1.25x than PAIF (75.6 against 83.5 and 94.5 mm). The vision
// issue asks 3x, which is not reached and not asserted.
TEST_CASE("encoder bias: MAIF with the visual action ends closer to the true goal than PAIF and than occluded MAIF") {
  const std::string task = "--task goal --q-goal 0,0.2,0,-1,0,1.2,0.9 --goal-time 4 --q-bias 0.1,0.1,0,0,0,0,0 ";
  const auto seeing = vision_sim("bias_seeing", task + "--controller maif --maif-k-a-v 30");
  const auto covered = vision_sim("bias_covered", task + "--controller maif --maif-k-a-v 30 --occlusion on");
  const auto paif = vision_sim("bias_paif", task + "--controller paif");
  const double e_seeing = final_ee_error(seeing), e_covered = final_ee_error(covered), e_paif = final_ee_error(paif);
  CAPTURE(e_seeing);
  CAPTURE(e_covered);
  CAPTURE(e_paif);
  CHECK(seeing["nan_steps"] == 0);
  CHECK(e_seeing < 0.85 * e_paif);
  CHECK(e_seeing < 0.95 * e_covered);
}
