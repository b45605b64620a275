// maif mvae-eval --weights W --data D --json OUT [--samples N] [--strip PNG]: joint RMSE per joint and
// image MSE / PSNR of a trained MVAE on held-out data, with z from both modalities, from the joints
// only and from the image only; optionally a PNG strip of real (top) vs reconstructed (bottom) frames.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "cli_parsing.hpp"
#include "maif/atomic_file.hpp"
#include "maif/nets/dataset.hpp"
#include "maif/nets/evaluation.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/plant/gray_png.hpp"

namespace maif::app {
namespace {

struct EvalOptions {
  std::string weights, data, json, strip;
  std::size_t samples = 0;
  int strip_frames = 8;
  double noise_q = 0.0;
  std::uint64_t seed = 1;
};

void write_strip(const EvalOptions& o, const maif::nets::TrainedModel& m, const maif::nets::Dataset& d,
                 std::size_t evaluated) {
  const int frames = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(o.strip_frames), evaluated));
  std::vector<std::size_t> picks;
  for (int i = 0; i < frames; ++i) picks.push_back(evaluated * static_cast<std::size_t>(i) / static_cast<std::size_t>(frames));
  const std::vector<std::uint8_t> recon = maif::nets::reconstruct_images(m, d, picks);
  const int w = d.width, h = d.height, W = w * frames;
  std::vector<std::uint8_t> strip(static_cast<std::size_t>(W) * 2 * h);
  for (int f = 0; f < frames; ++f)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * w + x;
        strip[static_cast<std::size_t>(y) * W + f * w + x] = d.image(picks[f])[p];
        strip[static_cast<std::size_t>(y + h) * W + f * w + x] = recon[static_cast<std::size_t>(f) * d.image_size() + p];
      }
  maif::AtomicFile file(o.strip);
  maif::plant::write_gray_png(file.temporary().string(), W, 2 * h, strip);
  file.commit();
}

void run_eval(const EvalOptions& o) {
  const maif::nets::TrainedModel m = maif::nets::load_model(o.weights);
  const maif::nets::Dataset d = maif::nets::read_dataset(o.data);
  if (d.sha256 == m.dataset_sha256)
    std::fprintf(stderr, "maif mvae-eval: warning: %s is the dataset the model was trained on (not held out)\n",
                 o.data.c_str());
  const int data_camera = maif::nets::camera_supersampling(d);
  if (data_camera != m.camera_supersampling)
    std::fprintf(stderr,
                 "maif mvae-eval: warning: %s was rendered with camera supersampling %d, the model was trained on "
                 "%d\n",
                 o.data.c_str(), data_camera, m.camera_supersampling);
  const bool data_hand = maif::nets::hand_attached(d);
  if (data_hand != m.hand)
    std::fprintf(stderr, "maif mvae-eval: warning: %s was babbled with the hand %s, the model was trained with it %s\n",
                 o.data.c_str(), on_off_text(data_hand), on_off_text(m.hand));
  const maif::nets::EvaluationReport r = maif::nets::evaluate_model(m, d, {o.samples, o.noise_q, o.seed});
  nlohmann::json j = maif::nets::to_json(r);
  j["weights"] = o.weights;
  j["data"] = o.data;
  j["dataset_sha256"] = d.sha256;
  j["architecture"] = std::string(m.model.arch.name);
  j["noise_seed"] = o.seed;
  j["camera_supersampling"] = {{"data", data_camera}, {"model", m.camera_supersampling}};
  j["hand"] = {{"data", data_hand}, {"model", m.hand}};
  maif::write_file_atomically(o.json, j.dump(2) + '\n');
  auto row = [](const char* name, const maif::nets::ReconstructionScores& s) {
    std::printf("  %-14s", name);
    for (double v : s.joint_rmse_rad) std::printf(" %7.4f", v);
    std::printf("  %9.5f %7.2f %9.2f\n", s.image_mse, s.image_psnr_db, s.arm_image_psnr_db);
  };
  std::printf("maif mvae-eval: %zu samples of %s, joint noise variance %g rad^2\n  %-14s %7s %7s %7s %7s %7s %7s %7s  %9s %7s %9s\n",
              r.samples, o.data.c_str(), o.noise_q, "z from", "q1", "q2", "q3", "q4", "q5", "q6", "q7", "img MSE", "PSNR",
              "arm PSNR");
  row("both", r.both);
  row("joints only", r.joints_only);
  row("image only", r.image_only);
  std::printf("  (joint RMSE in rad; image MSE on [0,1] intensities; PSNR in dB, whole frame and arm pixels)\n");
  if (!o.strip.empty()) write_strip(o, m, d, r.samples);
}

}  // namespace

void add_mvae_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand("mvae-eval", "score a trained MVAE on held-out babbling data");
  cmd->add_option("--weights", o->weights, "weights (.safetensors) written by `maif train`")->required();
  cmd->add_option("--data", o->data, "held-out dataset directory")->required();
  cmd->add_option("--json", o->json, "write the scores to this JSON file")->required();
  cmd->add_option("--samples", o->samples, "evaluate the first N samples (0 = all)")->capture_default_str();
  cmd->add_option("--noise-q", o->noise_q, "joint-sensor noise variance [rad^2] added to the encoder's joint input")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", o->seed, "seed of the joint noise")->capture_default_str();
  cmd->add_option("--strip", o->strip, "write a PNG strip: real frames on top, reconstructions below");
  cmd->add_option("--strip-frames", o->strip_frames, "frames in the strip")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->callback([o] { run_eval(*o); });
}

}  // namespace maif::app
