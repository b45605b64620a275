// `maif babble`: the MVAE's training data by motor babbling (see babbling.hpp).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "babbling.hpp"
#include "cli_parsing.hpp"
#include "commands.hpp"
#include "maif_controller.hpp"
#include "maif/nets/dataset.hpp"

namespace maif::app {
namespace {

struct BabbleFlags {
  BabblingConfig config;
  std::string ranges = "reach";
  std::string hand = on_off_text(model_hand());  // the arm the compiled-in model was trained on
  std::string out_dir;
};

void run(BabbleFlags& f) {
  f.config.box = joint_box(f.ranges);
  // llvmpipe starts rasteriser threads per context; the workers already use every core.
  setenv("LP_NUM_THREADS", "0", 0);
  plant::ArmLoadOptions load;
  load.with_hand = parse_on_off("--hand", f.hand);
  const auto arm = plant::load_shipped_arm(load);
  const auto start = std::chrono::steady_clock::now();
  auto progress = [&](std::size_t done, std::size_t total) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = s > 0 ? static_cast<double>(done) / s : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    std::fprintf(stderr, "\rbabble: %zu/%zu samples  %.0f/s  ETA %.0f s   ", done, total, rate, eta);
    if (done == total) std::fprintf(stderr, "\n");
  };
  nets::Dataset d = babble(arm, f.config, progress);
  nets::write_dataset(f.out_dir, d);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("maif babble: %zu samples (%dx%d, ranges %s) in %.1f s -> %s (sha256 %s)\n", d.size(), d.width,
              d.height, f.ranges.c_str(), s, f.out_dir.c_str(), d.sha256.c_str());
}

}  // namespace

void add_babble_command(CLI::App& app) {
  auto f = std::make_shared<BabbleFlags>();
  CLI::App* c = app.add_subcommand("babble", "Make the MVAE's dataset by motor babbling with the plant and camera");
  c->add_option("--samples", f->config.samples, "Number of (q, qdot, image) samples")->capture_default_str();
  c->add_option("--seed", f->config.seed, "Seed of the random goals")->capture_default_str();
  c->add_option("--out", f->out_dir, "Output directory (q.npy, qdot.npy, images.npy, meta.json)")->required();
  c->add_option("--size", f->config.image_size, "Image width = height [px]")->capture_default_str();
  f->config.supersampling = model_camera_supersampling();
  c->add_option("--supersampling", f->config.supersampling,
                "Camera samples per pixel side, averaged (1: one sample per pixel; default: the camera the "
                "compiled-in model was trained on)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  c->add_option("--ranges", f->ranges,
                "Joint box of the goals: paper (the paper code's ranges; they exclude its own goals) or reach "
                "(covers the paper's goals and home: what the shipped model is trained on)")
      ->capture_default_str();
  c->add_option("--hand", f->hand,
                "Draw and simulate the Franka hand on the flange: on|off (default: as the compiled-in model was trained; "
                "a model trained on it expects the same `maif sim --hand`)")
      ->capture_default_str();
  c->add_option("--controller", f->config.controller, "Baseline that drives the arm: bpc or paif")->capture_default_str();
  c->add_option("--goal-time", f->config.goal_time_s, "A new random goal every [s]")->capture_default_str();
  c->add_option("--interval", f->config.sample_interval_s, "Time between samples [s] (the paper: 0.046)")
      ->capture_default_str();
  c->add_option("--threads", f->config.threads, "Worker threads (the result does not depend on it)")->capture_default_str();
  c->callback([f] { run(*f); });
}

}  // namespace maif::app
