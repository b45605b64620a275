// The paper's sequential reaching task closed with the baseline kernels on the ODE plant (issue 4's
// acceptance): both reach every goal in ideal conditions within the torque and rate limits; under
// Jupiter gravity the built-in controller, whose compensation still assumes Earth, keeps a
// steady-state error while PAIF's integrating action converges.
#include <doctest/doctest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "run_maif.hpp"
#include "scratch_dir.hpp"

using maif::test::run_maif;
using maif::test::slurp;
namespace fs = std::filesystem;

namespace {
nlohmann::json sim(const std::string& name, const std::string& args) {
  return maif::test::run_sim("maif_reach_" + name, args);
}
}  // namespace

TEST_CASE("ideal conditions: BPC and PAIF reach all five goals within 1 cm, inside the limits") {
  const auto bpc = sim("bpc", "--controller bpc --task sequence --plots off");
  const auto paif = sim("paif", "--controller paif --task sequence --goal-time 6 --plots off");
  for (const auto* s : {&bpc, &paif}) {
    REQUIRE((*s)["goals"].size() == 5);
    for (const auto& g : (*s)["goals"]) {
      CHECK(g["ee_error_final_m"].get<double>() < 0.01);
      CHECK(!g["settle_time_s"].is_null());
    }
    CHECK((*s)["max_abs_tau_nm"].get<double>() <= 87.0 + 1e-9);
    CHECK((*s)["max_abs_dtau_nm_per_s"].get<double>() <= 1000.0 * (1 + 1e-9));
    CHECK((*s)["nan_steps"] == 0);
    CHECK((*s)["faults"] == 0);
  }
  // The paper: PAIF is much slower than the built-in controller.
  for (int i = 0; i < 5; ++i)
    CHECK(paif["goals"][i]["settle_time_s"].get<double>() > 2.0 * bpc["goals"][i]["settle_time_s"].get<double>());
}

TEST_CASE("Jupiter gravity: BPC keeps a steady-state error, PAIF converges") {
  const std::string jupiter = "--task sequence --goal-time 6 --gravity 24.79 --tau-max-scale 2 --plots off";
  const auto bpc = sim("bpc_jupiter", "--controller bpc " + jupiter);
  const auto paif = sim("paif_jupiter", "--controller paif " + jupiter);
  for (int i = 0; i < 5; ++i) {
    CHECK(bpc["goals"][i]["ee_error_final_m"].get<double>() > 0.03);
    CHECK(paif["goals"][i]["ee_error_final_m"].get<double>() < 0.01);
  }
}

TEST_CASE("the sequence run writes trace columns and the figures") {
  const fs::path dir = maif::test::scratch_dir("maif_reach_plots");
  fs::remove_all(dir);
  REQUIRE(run_maif("sim --controller paif --task sequence --goal-time 1 --out " + dir.string()).exit_code == 0);
  const std::string header = slurp(dir / "trace.csv").substr(0, 400);
  for (const char* col : {"qd1", "mu7", ",F,", "ee_err"}) CHECK(header.find(col) != std::string::npos);
  for (const char* fig : {"joint_errors", "ee_error", "torques", "perception_errors", "belief_goal_errors"}) {
    CHECK(fs::file_size(dir / (std::string(fig) + ".png")) > 1000);
    CHECK(fs::file_size(dir / (std::string(fig) + ".svg")) > 1000);
  }
}

TEST_CASE("random goals: per-episode statistics and the mean EE error over time") {
  const auto s = sim("random", "--controller bpc --task random --goals 3 --seed 5 --goal-time 3 --plots off");
  CHECK(s["episodes"] == 3);
  CHECK(s["goals_total"] == 3);
  CHECK(s["ee_error_final_m"]["max"].get<double>() < 0.01);
  CHECK(fs::exists(maif::test::scratch_dir("maif_reach_random") / "ee_error_stats.csv"));
}

TEST_CASE("controller rate: a divisor of the plant rate runs, others are rejected") {
  const auto s = sim("rate", "--controller bpc --task goal --q-goal 0,0.2,0,-1,0,1.2,0.9 --rate 500 --plots off");
  CHECK(s["goals"][0]["ee_error_final_m"].get<double>() < 0.01);
  const auto bad = run_maif("sim --controller bpc --task sequence --rate 300 --out /tmp/maif_rate_bad");
  CHECK(bad.exit_code != 0);
  CHECK(bad.err.find("--rate") != std::string::npos);
  const auto far = run_maif("sim --controller bpc --task goal --q-goal 0,0,0,-4,0,0,0 --out /tmp/maif_goal_bad");
  CHECK(far.exit_code != 0);
  CHECK(far.err.find("outside the joint limits") != std::string::npos);
}
