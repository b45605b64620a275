// The MAIF controller with the shipped model closes the loop on the paper's sequence (issue 6's
// acceptance): every goal reached within 1 cm with no steady-state error, within the torque and rate
// limits, with the camera at 10 Hz; occluded, it still reaches through proprioception; imagined
// (mental simulation), its belief approaches the goals (within 2 cm) and settles faster than the real arm.
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>
#include <nlohmann/json.hpp>

#include "run_maif.hpp"
#include "scratch_dir.hpp"

using maif::test::run_maif;
using maif::test::slurp;
namespace fs = std::filesystem;

namespace {
nlohmann::json sim(const std::string& name, const std::string& args) {
  return maif::test::run_sim("maif_maif_" + name, "--controller maif --task sequence --plots off " + args);
}
}  // namespace

TEST_CASE("MAIF reaches the five goals of the sequence within 1 cm, inside the limits") {
  const auto s = sim("sequence", "");
  REQUIRE(s["goals"].size() == 5);
  for (const auto& g : s["goals"]) {
    CHECK(g["ee_error_final_m"].get<double>() < 0.01);
    CHECK(!g["settle_time_s"].is_null());
    // The belief agrees with the arm at the end, up to the image term's pull (up to 0.011 rad measured).
    CHECK(g["belief_error_final_rad"].get<double>() < 0.02);
  }
  CHECK(s["max_abs_tau_nm"].get<double>() <= 87.0 + 1e-6);
  CHECK(s["max_abs_dtau_nm_per_s"].get<double>() <= 1000.0 * (1 + 1e-6));
  CHECK(s["faults"] == 0);
  CHECK(s["nan_steps"] == 0);
  CHECK(s["camera_frames"] == 201);  // 10 Hz over 20 s, the first at t = 0
}

TEST_CASE("MAIF with the camera occluded still reaches through proprioception") {
  const auto s = sim("occluded", "--occlusion on");
  for (const auto& g : s["goals"]) CHECK(g["ee_error_final_m"].get<double>() < 0.01);
}

// The goal image pulls the imagined belief towards where the decoder draws the arm at the goal: at the
// tuned k_v 5e-4 the imagined joints end 0.8-8.4 mm from the goals (README, "MAIF"), at 1e-3 up to 14.6 mm;
// the bound is 2 cm, and the imagined belief settles (within 1 cm) faster than the robot where it settles.
TEST_CASE("mental simulation: the imagined joints approach the goals, faster than the robot") {
  const auto imagined = sim("imagine", "--mode imagine --goal-time 2");
  const auto real = sim("real_for_imagine", "--goal-time 4");
  int settled = 0;
  for (int i = 0; i < 5; ++i) {
    CHECK(imagined["goals"][i]["ee_error_final_m"].get<double>() < 0.02);
    if (imagined["goals"][i]["settle_time_s"].is_null()) continue;
    ++settled;
    CHECK(imagined["goals"][i]["settle_time_s"].get<double>() < real["goals"][i]["settle_time_s"].get<double>());
  }
  CHECK(settled >= 2);
  CHECK(imagined["max_joint_drift_rad"].get<double>() == 0.0);  // the robot did not move
}

TEST_CASE("MAIF runs from a copied binary in another directory: the model and the URDF are compiled in") {
  // The executable names no weights file of this tree: the generated model's object file holds them.
  const std::string exe = slurp(MAIF_EXE);
  REQUIRE(!exe.empty());
  CHECK(exe.find(std::string(MAIF_SOURCE_DIR) + "/data/weights") == std::string::npos);
  CHECK(exe.find(std::string(MAIF_BINARY_DIR) + "/generated/weights") == std::string::npos);
  // Nor the source tree's URDF: the robot description is compiled in too.
  CHECK(exe.find(std::string(MAIF_SOURCE_DIR) + "/data/panda.urdf") == std::string::npos);
  const fs::path dir = fs::temp_directory_path() / ("maif_installed_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path copy = dir / "maif";
  fs::copy_file(MAIF_EXE, copy, fs::copy_options::overwrite_existing);
  const std::string cmd = "cd \"" + dir.string() + "\" && ./maif sim --controller maif --task hold --duration 0.05 "
                          "--plots off --out run > out.txt 2> err.txt";
  CHECK(std::system(cmd.c_str()) == 0);
  const auto s = nlohmann::json::parse(slurp(dir / "run" / "summary.json"));
  CHECK(s["faults"] == 0);
  CHECK(s["steps"] == 50);
}

TEST_CASE("MAIF gains and variances: a NaN, a negative or a zero variance is an error, not the default") {
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--maif-k-v nan", "--maif-k-v must be finite and >= 0"},
           {"--maif-k-a -1", "--maif-k-a must be finite and >= 0"},
           {"--maif-var-q 0", "--maif-var-q must be finite and > 0"},
           {"--maif-k-mu inf", "--maif-k-mu must be finite and > 0"}}) {
    CAPTURE(args);
    const auto r = run_maif("sim --controller maif --task hold --duration 0.01 --plots off " + args +
                            " --out /tmp/maif_bad_gain");
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(message) != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}

TEST_CASE("MAIF closed loop is deterministic: same seed, same trace bytes, noise and camera included") {
  const std::string args = "sim --controller maif --task goal --q-goal 0,0.2,0,-1,0,1.2,0.9 --goal-time 1 "
                           "--noise-q 1e-4 --visual-noise 0.01 --seed 9 --plots off --out ";
  const fs::path a = maif::test::scratch_dir("maif_det_a"), b = maif::test::scratch_dir("maif_det_b");
  REQUIRE(run_maif(args + a.string()).exit_code == 0);
  REQUIRE(run_maif(args + b.string()).exit_code == 0);
  const bool same = slurp(a / "trace.csv") == slurp(b / "trace.csv");
  CHECK(same);
}

// The time-sliced visual pathway (kernel/maif.hpp, issue 12): the 10 Hz camera's frame every 100 steps
// (--maif-visual-period 100), one frame's visual work spread over 100 steps, its image term applied once
// on the 100th; the sequence is still reached within 1 cm (README, "Time-sliced visual pathway").
TEST_CASE("MAIF with the visual pathway sliced over 100 steps reaches the five goals within 1 cm") {
  const auto s = sim("sliced", "--maif-visual-period 100 --maif-visual-slices 100");
  REQUIRE(s["goals"].size() == 5);
  for (const auto& g : s["goals"]) CHECK(g["ee_error_final_m"].get<double>() < 0.01);
  CHECK(s["faults"] == 0);
  CHECK(s["nan_steps"] == 0);
  CHECK(s["max_abs_tau_nm"].get<double>() <= 87.0 + 1e-6);
}

// The fixed-point step on the plant (kernel/maif_fixed.hpp, the Q15.16 law): with the shipped model's
// int16 decoders (q16) and its int8 ones (q8) the paper's first goal is reached within 1 cm in 4 s,
// without a fault (the whole sequence and 100 random goals: README, "Fixed point").
TEST_CASE("fixed-point MAIF (q16, q8) reaches the paper's first goal within 1 cm") {
  for (const char* precision : {"q16", "q8"}) {
    CAPTURE(precision);
    const auto s = maif::test::run_sim(std::string("maif_fixed_") + precision,
                                       std::string("--controller maif --task goal --q-goal 1,0.5,0,-2,0,2.5,0 "
                                                   "--duration 4 --plots off --precision ") + precision);
    REQUIRE(s["goals"].size() == 1);
    CHECK(s["goals"][0]["ee_error_final_m"].get<double>() < 0.01);
    CHECK(s["faults"] == 0);
    CHECK(s["nan_steps"] == 0);
    CHECK(s["config"]["precision"] == precision);
  }
  const auto r = run_maif("sim --controller maif --duration 0.01 --plots off --precision q4 --out " +
                          maif::test::scratch_dir("maif_precision_err").string());
  CHECK(r.exit_code != 0);
  CHECK(r.exit_code < 128);
  CHECK(r.err.find("--precision") != std::string::npos);
}

TEST_CASE("--maif-visual-slices: bad values give a one-line error and a non-zero exit") {
  const auto check = [](const std::string& args, const std::string& fragment) {
    CAPTURE(args);
    const auto r = run_maif("sim --controller maif --duration 0.01 --plots off --out " +
                            maif::test::scratch_dir("maif_slices_err").string() + " " + args);
    CAPTURE(r.err);
    CHECK(r.exit_code != 0);
    CHECK(r.exit_code < 128);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.find(fragment) != std::string::npos);
  };
  check("--maif-visual-slices 0", "--maif-visual-slices must be >= 1");
  check("--maif-visual-slices -3", "--maif-visual-slices must be >= 1");
  check("--maif-visual-slices abc", "--maif-visual-slices");
  check("--maif-visual-period 10 --maif-visual-slices 20", "must be <= --maif-visual-period (10)");
  check("--maif-visual-period 100 --maif-visual-slices 50 --maif-k-a-v 1", "k_a_v");
}

// The fixed-point MAIF slices as well (maif_fixed.hpp): a short sliced run in Q15.16 with the int16
// decoders, three frames each spread over 10 periods, runs without a non-finite step or a fault.
TEST_CASE("--precision q16 with --maif-visual-slices: the sliced fixed-point pathway runs in the loop") {
  const auto s = maif::test::run_sim("maif_q16_sliced", "--controller maif --precision q16 --maif-visual-period 10 "
                                                        "--maif-visual-slices 10 --duration 0.03 --plots off");
  CHECK(s["steps"] == 30);
  CHECK(s["nan_steps"] == 0);
  CHECK(s["faults"] == 0);
  CHECK(s["config"]["maif_visual_slices"] == 10);
}
