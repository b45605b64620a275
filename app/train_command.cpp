// maif train --data DIR --out W.safetensors [options]: trains the MVAE on a babbling dataset
// (nets/include/maif/nets/trainer.hpp) with a progress bar on stderr, a checkpoint after every epoch
// (--checkpoint, default OUT.checkpoint; --checkpoint-every N batches as well) and --resume from it, to
// the same weight bytes as an uninterrupted run.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <sstream>
#include <string>

#include "maif/atomic_file.hpp"
#include "maif/nets/dataset.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/nets/sha256.hpp"
#include "maif/nets/trainer.hpp"
#include "plots.hpp"

namespace maif::app {
namespace {

struct TrainOptions {
  std::string data, out, arch = "mvae128", checkpoint, log_json, loss_curves;
  maif::nets::TrainSettings settings;
  bool quiet = false;
};

std::string clock_text(double seconds) {
  const long s = seconds > 0 ? static_cast<long>(seconds + 0.5) : 0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

struct LossRow {
  int epoch = 0;
  double train = 0, validation = 0, validation_image = 0, validation_joints = 0, learning_rate = 0;
};

// Every epoch of the run so far as the --log-json file holds it (one JSON object per line; a resumed
// run appends to the same file, so this covers the epochs before the resume too).
std::vector<LossRow> read_loss_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<LossRow> rows;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("epoch"))
      throw std::runtime_error(path + ":" + std::to_string(n) + ": not an epoch record of `maif train --log-json`");
    rows.push_back({j.at("epoch").get<int>(), j.at("train_loss").get<double>(), j.at("validation_loss").get<double>(),
                    j.at("validation_image").get<double>(), j.at("validation_joint").get<double>(),
                    j.at("learning_rate").get<double>()});
  }
  return rows;
}

void write_loss_curves(const std::string& dir, const std::vector<LossRow>& rows) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path csv = fs::path(dir) / "loss.csv";
  std::ostringstream out;
  out << "epoch,train,validation,validation_image,validation_joints,learning_rate\n";
  out.precision(9);
  for (const LossRow& r : rows)
    out << r.epoch << ',' << r.train << ',' << r.validation << ',' << r.validation_image << ','
        << r.validation_joints << ',' << r.learning_rate << '\n';
  maif::write_file_atomically(csv.string(), out.str(), maif::FileSync::rename_only);
  write_line_plot({csv, dir, "loss_curves", "MVAE training loss", "epoch", "loss (mean per element)", "epoch",
                   {"train", "validation", "validation_image", "validation_joints"}, true});
}

void run_train(const TrainOptions& o) {
  namespace nets = maif::nets;
  nets::TrainSettings s = o.settings;
  if (!nets::find_architecture(o.arch, s.architecture))
    throw std::invalid_argument("unknown architecture '" + o.arch + "' (" + nets::known_architectures() + ")");
  s.checkpoint_path = o.checkpoint.empty() ? o.out + ".checkpoint" : o.checkpoint;
  if (!s.init_path.empty()) s.init_sha256 = nets::sha256_file_hex(s.init_path);
  const nets::Dataset data = nets::read_dataset(o.data);
  std::fprintf(stderr, "maif train: %zu samples %dx%d from %s, architecture %s, %d epochs, %d threads\n", data.size(),
               data.width, data.height, o.data.c_str(), o.arch.c_str(), s.epochs, s.threads);
  nets::TrainCallbacks cb;
  if (!o.quiet)
    cb.on_batch = [](const nets::TrainProgress& p) {
      if (p.batch % 10 != 0 && p.batch != p.batches) return;
      const int width = 30;
      const int filled = static_cast<int>(width * p.batch / std::max<std::size_t>(p.batches, 1));
      std::fprintf(stderr, "\repoch %d/%d [%s%s] loss %.5f  %.0f samples/s  ETA %s ", p.epoch + 1, p.epochs,
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(), p.running_loss,
                   p.samples_per_second, clock_text(p.eta_seconds).c_str());
      std::fflush(stderr);
    };
  // The log is appended to, one line per epoch; the whole file is rewritten through a temporary name
  // each time, so a kill never leaves a half line in it.
  std::string log;
  if (!o.log_json.empty()) {
    std::ifstream in(o.log_json);
    log.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (!log.empty() && log.back() != '\n') log += '\n';
    maif::write_file_atomically(o.log_json, log, maif::FileSync::rename_only);  // fails now, not after an epoch
  }
  // The loss curves are redrawn after every epoch from all epochs so far (this run's; after a resume
  // the earlier epochs come from the --log-json file if it is given, else they are missing).
  std::vector<LossRow> epochs;
  const auto draw_curves = [&] {
    if (o.loss_curves.empty()) return;
    write_loss_curves(o.loss_curves, o.log_json.empty() ? epochs : read_loss_log(o.log_json));
  };
  cb.on_epoch = [&](const nets::EpochReport& r) {
    epochs.push_back({r.epoch + 1, r.train.total, r.validation.total, r.validation.image, r.validation.joint,
                      r.learning_rate});
    std::fprintf(stderr,
                 "\repoch %d: train loss %.5f, validation loss %.5f (image %.5f, joints %.5f), lr %.3g, %.1f s\n",
                 r.epoch + 1, r.train.total, r.validation.total, r.validation.image, r.validation.joint,
                 r.learning_rate, r.seconds);

    if (!o.log_json.empty()) {
      log += nlohmann::json{{"epoch", r.epoch + 1},           {"train_loss", r.train.total},
                            {"validation_loss", r.validation.total}, {"validation_image", r.validation.image},
                            {"validation_joint", r.validation.joint}, {"learning_rate", r.learning_rate},
                            {"seconds", r.seconds}}
                 .dump() +
             '\n';
      maif::write_file_atomically(o.log_json, log, maif::FileSync::rename_only);
    }
    draw_curves();
  };
  const nets::TrainResult result = nets::train(data, s, cb);
  nets::save_model(o.out, result.trained);
  if (result.epochs.empty()) draw_curves();  // nothing left to train (a finished checkpoint): still draw
  std::fprintf(stderr, "maif train: wrote %s\n", o.out.c_str());
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  auto& s = o->settings;
  CLI::App* cmd = app.add_subcommand("train", "train the multimodal VAE on a babbling dataset (C++, no Python)");
  cmd->add_option("--data", o->data, "dataset directory written by `maif babble`")->required();
  cmd->add_option("--out", o->out, "output weights (.safetensors)")->required();
  cmd->add_option("--arch", o->arch, "architecture: " + maif::nets::known_architectures() + " (mvae128 is the shipped one)")
      ->capture_default_str();
  cmd->add_option("--epochs", s.epochs, "epochs")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--batch", s.batch_size, "mini-batch size")->capture_default_str()->check(CLI::Range(1, 65536));
  cmd->add_option("--threads", s.threads, "threads (results are reproducible for a given count)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--lr", s.adam.learning_rate, "Adam learning rate")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--weight-decay", s.adam.weight_decay, "Adam L2 weight decay")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--lr-step", s.adam.lr_step_epochs, "StepLR step (epochs)")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--lr-gamma", s.adam.lr_gamma, "StepLR factor")->capture_default_str()->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--kl-weight", s.loss.kl_weight, "weight of the KL term (0 = the paper's code)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--reparameterise", s.loss.reparameterise, "sample z with the visual encoder's variance");
  cmd->add_option("--joint-noise", s.loss.joint_input_noise_rad,
                  "std [rad] of Gaussian noise added to the joint encoder's input of a share of the samples")
      ->capture_default_str();
  cmd->add_option("--joint-noise-max", s.loss.joint_input_noise_rad_max,
                  "if above --joint-noise: each noisy sample's std [rad] is drawn log-uniformly between the two "
                  "(the precision fusion's joint encoder is told it)")
      ->capture_default_str();
  cmd->add_option("--joint-noise-fraction", s.loss.joint_input_noise_fraction,
                  "share of the samples that get --joint-noise")
      ->capture_default_str();
  cmd->add_option("--modality-dropout", s.loss.modality_dropout, "probability a sample loses one modality")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.99));
  cmd->add_flag("--fusion-weight-from-joints", s.loss.fusion_weight_from_joints,
                "precision fusion: only the joint reconstruction trains the fusion weight (the means still learn "
                "from the image too), so that the fused z is the best joint estimate");
  cmd->add_flag("--fusion-only", s.fusion_only,
                "fusion calibration: only the encoders' log-variance outputs learn (with --init, on data the "
                "model was not trained on), so the fusion weight fits how exact each expert is on new data");
  cmd->add_option("--init", s.init_path,
                  "fine-tune: start from these weights (.safetensors of the same architecture) and their "
                  "normalisation, with a fresh optimiser and learning-rate schedule")
      ->check(CLI::ExistingFile);
  cmd->add_option("--validation", s.validation_fraction, "held-out fraction (the last samples)")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 0.9));
  cmd->add_option("--seed", s.seed, "seed of initialisation, shuffling and noise")->capture_default_str();
  cmd->add_option("--checkpoint", o->checkpoint, "checkpoint path (default OUT.checkpoint)");
  cmd->add_option("--loss-curves", o->loss_curves,
                  "directory for loss.csv and the loss curves (loss_curves.png/.svg), redrawn after every epoch");
  cmd->add_option("--checkpoint-every", s.checkpoint_every_batches,
                  "also write the checkpoint every N batches within an epoch (0: at epoch ends only)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000000));
  cmd->add_flag("--resume", s.resume, "continue from the checkpoint if it exists (a killed run ends with the "
                                      "same weights as an uninterrupted one)");
  cmd->add_option("--log-json", o->log_json, "append one JSON line per epoch to this file");
  cmd->add_flag("--quiet", o->quiet, "no progress bar");
  cmd->callback([o] { run_train(*o); });
}

}  // namespace maif::app
