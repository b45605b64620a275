// `maif sim --controller zero` end to end: outputs, holding under compensation, determinism.
#include <doctest/doctest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "maif/nets/model_io.hpp"
#include "run_maif.hpp"
#include "scratch_dir.hpp"

using maif::test::run_maif;
using maif::test::slurp;
namespace fs = std::filesystem;

TEST_CASE("zero torque with compensation: trace and summary, arm holds") {
  const fs::path dir = maif::test::scratch_dir("maif_sim_zero");
  fs::remove_all(dir);
  const auto r = run_maif("sim --controller zero --duration 2 --out " + dir.string());
  REQUIRE(r.exit_code == 0);
  const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  CHECK(summary["steps"] == 2000);
  CHECK(summary["duration_s"].get<double>() == doctest::Approx(2.0));
  CHECK(summary["max_joint_drift_rad"].get<double>() < 1e-3);
  CHECK(summary["nan_steps"] == 0);
  CHECK(summary["wall_time_s"].get<double>() > 0.0);
  const std::string trace = slurp(dir / "trace.csv");
  CHECK(std::count(trace.begin(), trace.end(), '\n') == 2001);  // header + one row per control period
  CHECK(trace.rfind("t,q1,", 0) == 0);
  CHECK(trace.find("ee_x,ee_y,ee_z") != std::string::npos);
}

TEST_CASE("without compensation the arm falls, and Jupiter gravity makes it fall faster") {
  const fs::path earth = maif::test::scratch_dir("maif_sim_fall"), jupiter = maif::test::scratch_dir("maif_sim_fallj");
  REQUIRE(run_maif("sim --duration 0.3 --gravity-comp off --q0 0,0.3,0,-1.5,0,1.5,0 --out " + earth.string()).exit_code == 0);
  REQUIRE(run_maif("sim --duration 0.3 --gravity-comp off --gravity 24.79 --q0 0,0.3,0,-1.5,0,1.5,0 --out " +
                   jupiter.string()).exit_code == 0);
  const double drift_earth = nlohmann::json::parse(slurp(earth / "summary.json"))["max_joint_drift_rad"];
  const double drift_jupiter = nlohmann::json::parse(slurp(jupiter / "summary.json"))["max_joint_drift_rad"];
  CHECK(drift_earth > 0.05);
  CHECK(drift_jupiter > 2.0 * drift_earth);
}

TEST_CASE("same seed, same trace bytes - another seed, other noise") {
  const fs::path a = maif::test::scratch_dir("maif_sim_a"), b = maif::test::scratch_dir("maif_sim_b"),
                 c = maif::test::scratch_dir("maif_sim_c");
  const std::string common = "sim --duration 0.5 --noise-q 1e-4 --noise-qdot 1e-3 --friction on --out ";
  REQUIRE(run_maif(common + a.string() + " --seed 3").exit_code == 0);
  REQUIRE(run_maif(common + b.string() + " --seed 3").exit_code == 0);
  REQUIRE(run_maif(common + c.string() + " --seed 4").exit_code == 0);
  const bool same = slurp(a / "trace.csv") == slurp(b / "trace.csv");
  const bool differs = slurp(a / "trace.csv") != slurp(c / "trace.csv");
  CHECK(same);
  CHECK(differs);
}

TEST_CASE("the camera in the loop: frames at their own rate, noise and occlusion from the command line") {
  const fs::path dir = maif::test::scratch_dir("maif_sim_frames");
  fs::remove_all(dir);
  REQUIRE(run_maif("sim --controller bpc --task goal --q-goal 0,0.2,0,-1,0,1.2,0.9 --goal-time 1 --save-frames "
                   "--camera-rate 20 --image-size 64 --plots off --out " + dir.string()).exit_code == 0);
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames"))
    if (e.path().filename().string().rfind("frame_", 0) == 0) ++frames;
  CHECK(frames == 21);  // t = 0, 0.05, ..., 1.0 s
  CHECK(fs::exists(dir / "frames" / "goal_1.png"));
  const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  CHECK(summary["camera_frames"] == 21);
  // Frames differ as the arm moves; the occluded camera delivers black frames.
  CHECK(slurp(dir / "frames" / "frame_000000.png") != slurp(dir / "frames" / "frame_000020.png"));
  const fs::path occluded = maif::test::scratch_dir("maif_sim_occluded");
  fs::remove_all(occluded);
  REQUIRE(run_maif("sim --controller bpc --task goal --q-goal 0,0.2,0,-1,0,1.2,0.9 --goal-time 0.2 --save-frames "
                   "--occlusion on --image-size 64 --plots off --out " + occluded.string()).exit_code == 0);
  CHECK(slurp(occluded / "frames" / "frame_000000.png") != slurp(dir / "frames" / "frame_000000.png"));
  const auto bad = run_maif("sim --save-frames --visual-noise -1 --out /tmp/maif_bad_noise");
  CHECK(bad.exit_code != 0);
  CHECK(bad.err.find("--visual-noise") != std::string::npos);
}

TEST_CASE("--supersampling: the loop's camera averages sub-pixel samples, and says which in the summary") {
  const fs::path one = maif::test::scratch_dir("maif_sim_ss1"), four = maif::test::scratch_dir("maif_sim_ss4");
  fs::remove_all(one);
  fs::remove_all(four);
  const std::string common = "sim --controller bpc --task goal --q-goal 0,0.2,0,-1,0,1.2,0.9 --goal-time 0.2 "
                             "--save-frames --image-size 64 --plots off --out ";
  const fs::path model_default = maif::test::scratch_dir("maif_sim_ss_default");
  fs::remove_all(model_default);
  REQUIRE(run_maif(common + one.string() + " --supersampling 1").exit_code == 0);
  REQUIRE(run_maif(common + four.string() + " --supersampling 4").exit_code == 0);
  REQUIRE(run_maif(common + model_default.string()).exit_code == 0);
  CHECK(nlohmann::json::parse(slurp(one / "summary.json"))["config"]["supersampling"] == 1);
  CHECK(nlohmann::json::parse(slurp(four / "summary.json"))["config"]["supersampling"] == 4);
  // Without the flag: the camera the compiled-in model was trained on (its metadata, baked in by
  // codegen), the shipped model's being 4 x 4 samples a pixel; one sample a pixel without a model.
#if defined(MAIF_MODEL_WEIGHTS_FILE)
  const maif::nets::TrainedModel compiled_in = maif::nets::load_model(MAIF_MODEL_WEIGHTS_FILE);
  const int trained_on = compiled_in.camera_supersampling;
  const bool trained_with_hand = compiled_in.hand;
#else
  const int trained_on = 1;
  const bool trained_with_hand = false;
#endif
  const auto default_config = nlohmann::json::parse(slurp(model_default / "summary.json"))["config"];
  CHECK(default_config["supersampling"] == trained_on);
  // Likewise the arm: with the hand if the model's frames had it.
  CHECK(default_config["hand"] == trained_with_hand);
  // `maif render` too: a goal image drawn without the flag shows the model's arm, not the other one.
  const fs::path picture = maif::test::scratch_dir("maif_render_hand");
  fs::create_directories(picture);
  const std::string render = "render --q 1,0.5,0,-2,0,2.5,0 --size 64 --out " + picture.string();
  REQUIRE(run_maif(render + "/default.png").exit_code == 0);
  REQUIRE(run_maif(render + "/on.png --hand on").exit_code == 0);
  REQUIRE(run_maif(render + "/off.png --hand off").exit_code == 0);
  CHECK(slurp(picture / "on.png") != slurp(picture / "off.png"));
  CHECK(slurp(picture / "default.png") == slurp(picture / (trained_with_hand ? "on.png" : "off.png")));
  // The same pose, other grey levels along the silhouette's edges.
  CHECK(slurp(one / "frames" / "frame_000000.png") != slurp(four / "frames" / "frame_000000.png"));
  for (const std::string command : {"sim --controller bpc --supersampling 0 --out /tmp/maif_bad_ss",
                                    "babble --samples 10 --supersampling 9 --out /tmp/maif_bad_ss",
                                    "render --q 0,0,0,-1,0,1,0 --supersampling -2 --out /tmp/maif_bad_ss.png"}) {
    const auto bad = run_maif(command);
    CAPTURE(command);
    CHECK(bad.exit_code != 0);
    CHECK(bad.err.find("--supersampling") != std::string::npos);
    CHECK(!fs::exists("/tmp/maif_bad_ss"));
    CHECK(!fs::exists("/tmp/maif_bad_ss.png"));
  }
}
