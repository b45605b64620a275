// The trainer: a short run on the toy arm lowers the validation loss by a clear factor, modality
// dropout makes each modality alone informative, runs are bit-for-bit reproducible, and a resumed
// run equals an uninterrupted one.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "maif/nets/evaluation.hpp"
#include "maif/nets/safetensors.hpp"
#include "maif/nets/toy_arm.hpp"
#include "maif/nets/trainer.hpp"
#include "tiny_architecture.hpp"

using namespace maif::nets;
namespace fs = std::filesystem;

namespace {

TrainSettings tiny_settings() {
  TrainSettings s;
  s.architecture = test::tiny_architecture();
  s.epochs = 3;
  s.batch_size = 16;
  s.threads = 2;
  s.adam.learning_rate = 3e-3;
  s.validation_fraction = 0.2;
  s.seed = 7;
  return s;
}

const Dataset& toy_data() {
  static const Dataset d = make_toy_arm_dataset(1000, 32, 32, 21);
  return d;
}

// An empty directory of the test's own under the build tree.
fs::path fresh_scratch_dir(const std::string& name) {
  const fs::path dir = fs::path(MAIF_BINARY_DIR) / "test_scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::byte> bytes_of(const TrainedModel& m) { return encode_safetensors(to_safetensors(m)); }

// Mean squared error of normalised joints 1-2 (the ones the image shows) decoded from one modality.
double joint_error_from(const TrainedModel& m, const Dataset& d, const std::vector<std::size_t>& idx, bool image) {
  const MvaeBatch<float> b = make_batch(d, m.normalisation, idx.data(), idx.size());
  const Matrix<float> z = image ? encode(m.model, &b.image_input, static_cast<const Matrix<float>*>(nullptr))
                                : encode(m.model, static_cast<const Matrix<float>*>(nullptr), &b.joints);
  NetworkTape<float> t;
  forward(m.model.dec_q, z, t);
  return (t.output().topRows(2) - b.joints.topRows(2)).squaredNorm() / (2.0 * static_cast<double>(idx.size()));
}

}  // namespace

TEST_CASE("a short training run lowers the validation loss by a clear factor") {
  TrainSettings s = tiny_settings();
  s.epochs = 8;
  const TrainSplit split = split_dataset(toy_data().size(), s.validation_fraction);
  const TrainedModel untrained{make_mvae<float>(s.architecture, s.seed), compute_normalisation(toy_data(), split.train),
                               "", {}};
  const LossMeans before = evaluate_loss(untrained, toy_data(), split.validation, 2);
  std::size_t batch_calls = 0;
  double last_eta = -1;
  TrainCallbacks cb;
  cb.on_batch = [&](const TrainProgress& p) {
    ++batch_calls;
    last_eta = p.eta_seconds;
  };
  const TrainResult r = train(toy_data(), s, cb);
  REQUIRE(r.epochs.size() == 8);
  const LossMeans after = r.epochs.back().validation;
  MESSAGE("validation loss " << before.total << " -> " << after.total << " (image " << before.image << " -> "
                             << after.image << ", joints " << before.joint << " -> " << after.joint << ")");
  CHECK(after.total < before.total / 10);
  CHECK(after.image < before.image / 3);
  CHECK(after.joint < before.joint / 10);
  CHECK(r.epochs.back().validation.total < r.epochs.front().validation.total);
  CHECK(batch_calls == 8 * 50);
  CHECK(last_eta == doctest::Approx(0.0));
  CHECK(r.trained.training["epochs_done"] == 8);

  // Scores on fresh held-out data (another seed): better than the untrained model in every way of
  // forming z that was trained (both modalities), in radians and in dB.
  const Dataset held_out = make_toy_arm_dataset(200, 32, 32, 99);
  const EvaluationReport trained_scores = evaluate_model(r.trained, held_out);
  const EvaluationReport untrained_scores = evaluate_model(untrained, held_out);
  CHECK(trained_scores.samples == 200);
  MESSAGE("held-out joint RMSE q1 " << trained_scores.both.joint_rmse_rad[0] << " rad (untrained "
          << untrained_scores.both.joint_rmse_rad[0] << "), PSNR " << trained_scores.both.image_psnr_db << " dB (untrained "
          << untrained_scores.both.image_psnr_db << ")");
  for (int j = 0; j < 7; ++j) CHECK(trained_scores.both.joint_rmse_rad[j] < untrained_scores.both.joint_rmse_rad[j] / 3);
  CHECK(trained_scores.both.image_psnr_db > untrained_scores.both.image_psnr_db + 6);
  CHECK(trained_scores.both.image_psnr_db == doctest::Approx(10 * std::log10(1 / trained_scores.both.image_mse)));
  const std::vector<std::uint8_t> images = reconstruct_images(r.trained, held_out, {0, 5});
  CHECK(images.size() == 2 * 32 * 32);
}

TEST_CASE("modality dropout: each modality alone gives usable joints, unlike training without it") {
  TrainSettings s = tiny_settings();
  s.epochs = 20;
  const TrainSplit split = split_dataset(toy_data().size(), s.validation_fraction);
  const TrainResult plain = train(toy_data(), s, {});
  s.loss.modality_dropout = 0.5;
  const TrainResult r = train(toy_data(), s, {});
  const double from_image = joint_error_from(r.trained, toy_data(), split.validation, true);
  const double from_joints = joint_error_from(r.trained, toy_data(), split.validation, false);
  const double plain_image = joint_error_from(plain.trained, toy_data(), split.validation, true);
  const double plain_joints = joint_error_from(plain.trained, toy_data(), split.validation, false);
  MESSAGE("normalised MSE of q1,q2 with dropout: image alone " << from_image << ", joints alone " << from_joints
          << "; without dropout: image alone " << plain_image << ", joints alone " << plain_joints);
  CHECK(from_image < 0.1);  // the variance of a normalised joint is 1
  CHECK(from_joints < 0.1);
  CHECK(from_image < plain_image / 4);
  CHECK(from_joints < plain_joints / 4);
}

TEST_CASE("same seed and thread count give the same weight bytes; resume equals an uninterrupted run") {
  const TrainSettings s = tiny_settings();
  const auto a = bytes_of(train(toy_data(), s).trained);
  const auto b = bytes_of(train(toy_data(), s).trained);
  CHECK(a == b);
  TrainSettings other_seed = s;
  other_seed.seed = 8;
  CHECK(bytes_of(train(toy_data(), other_seed).trained) != a);

  const fs::path dir = fresh_scratch_dir("resume");
  TrainSettings first = s;
  first.epochs = 2;
  first.checkpoint_path = (dir / "ckpt.safetensors").string();
  train(toy_data(), first);
  TrainSettings rest = s;
  rest.checkpoint_path = first.checkpoint_path;
  rest.resume = true;
  const TrainResult resumed = train(toy_data(), rest);
  CHECK(resumed.epochs.size() == 1);
  CHECK(resumed.epochs[0].epoch == 2);
  CHECK(bytes_of(resumed.trained) == a);

  TrainSettings changed = rest;
  changed.batch_size = 8;
  CHECK_THROWS_WITH_AS(train(toy_data(), changed),
                       doctest::Contains("setting 'batch_size' was 16, now 8"), std::invalid_argument);
}

TEST_CASE("a run stopped mid-epoch resumes from its batch checkpoint to the same weight bytes") {
  const TrainSettings s = tiny_settings();  // 800 training samples, batch 16: 50 batches per epoch
  const TrainResult whole = train(toy_data(), s);
  const auto uninterrupted = bytes_of(whole.trained);
  const fs::path dir = fresh_scratch_dir("resume_mid_epoch");
  TrainSettings run = s;
  run.checkpoint_path = (dir / "ckpt.safetensors").string();
  run.checkpoint_every_batches = 7;
  // Stops the run (as a kill would) after batch 31 of epoch 2; the last checkpoint is after batch 28.
  struct Stop {};
  TrainCallbacks stop_at;
  stop_at.on_batch = [](const TrainProgress& p) {
    if (p.epoch == 1 && p.batch == 31) throw Stop{};
  };
  CHECK_THROWS_AS(train(toy_data(), run, stop_at), Stop);
  const Checkpoint c = load_checkpoint(run.checkpoint_path, &run.architecture);
  CHECK(c.epochs_done == 1);
  CHECK(c.batches_done == 28);
  CHECK(c.epoch_sums.samples == 28 * 16);
  CHECK(c.adam.steps == 50 + 28);
  CHECK_FALSE(fs::exists(run.checkpoint_path + ".partial"));

  run.resume = true;
  run.checkpoint_every_batches = 20;  // the interval is not a setting of the run: it may change
  const TrainResult resumed = train(toy_data(), run);
  REQUIRE(resumed.epochs.size() == 2);
  CHECK(resumed.epochs[0].epoch == 1);
  CHECK(bytes_of(resumed.trained) == uninterrupted);
  // The resumed epoch's report sums all its batches, those before the stop included.
  CHECK(resumed.epochs[0].train.total == whole.epochs[1].train.total);
  for (const auto& entry : fs::directory_iterator(dir))  // no temporary file left behind
    CHECK(entry.path().filename() == "ckpt.safetensors");
}

TEST_CASE("fine-tuning starts from the given weights and normalisation, and records which file") {
  TrainSettings s = tiny_settings();
  s.epochs = 1;
  const TrainedModel base = train(toy_data(), s).trained;
  const fs::path dir = fresh_scratch_dir("fine_tune");
  const std::string path = (dir / "base.safetensors").string();
  save_model(path, base);
  TrainSettings tune = s;
  tune.init_path = path;
  tune.init_sha256 = "feed";  // what a checkpoint is checked by; the caller hashes the file
  tune.adam.learning_rate = 1e-12;  // one epoch that cannot move the weights measurably
  tune.seed = 99;                    // a fresh initialisation would differ everywhere
  const TrainedModel tuned = train(toy_data(), tune).trained;
  CHECK(tuned.training.at("init_sha256") == "feed");
  CHECK(tuned.normalisation.q_mean == base.normalisation.q_mean);
  for (std::size_t n = 0; n < 4; ++n)
    for (std::size_t l = 0; l < base.model.networks()[n]->layers.size(); ++l) {
      const auto& a = base.model.networks()[n]->layers[l];
      const auto& b = tuned.model.networks()[n]->layers[l];
      if (!a.weight.size()) continue;
      CHECK((a.weight - b.weight).cwiseAbs().maxCoeff() < 1e-6f);
    }
  TrainSettings other = tune;  // the file must hold the architecture being trained
  other.architecture = test::tiny_precision_architecture();
  CHECK_THROWS(train(toy_data(), other));

  // The model records the camera of the data it was trained on (the fine-tune's, not the base's).
  CHECK(base.camera_supersampling == 1);  // toy data: no camera in its meta, i.e. one sample a pixel
  Dataset finer = toy_data();
  finer.meta["camera"] = {{"supersampling", 4}};
  CHECK(train(finer, tune).trained.camera_supersampling == 4);
  finer.meta["camera"]["supersampling"] = 12;
  CHECK_THROWS_WITH_AS(train(finer, tune), "dataset: meta.json camera.supersampling must be an integer 1..8, got 12",
                       DatasetError);

  // And whether its arm carried the hand (toy data: no key, i.e. the bare arm).
  CHECK_FALSE(base.hand);
  Dataset with_hand = toy_data();
  with_hand.meta["hand"] = true;
  CHECK(train(with_hand, tune).trained.hand);
  with_hand.meta["hand"] = "on";
  CHECK_THROWS_WITH_AS(train(with_hand, tune), "dataset: meta.json hand must be true or false, got \"on\"",
                       DatasetError);
}

TEST_CASE("fine-tuning grows a precision-fusion model to the noise-aware fusion, with the same z at sd 0") {
  const Mvae<float> p = make_mvae<float>(test::tiny_precision_architecture(), 3);
  const Mvae<float> pn = fine_tuning_start(p, test::tiny_precision_noise_architecture(), "p");
  const Dataset& d = toy_data();
  const std::vector<std::size_t> idx{0, 1, 2, 3};
  const Normalisation norm = compute_normalisation(d, idx);
  const MvaeBatch<float> b = make_batch(d, norm, idx.data(), idx.size());
  // At sd 0 the noise term is absent: the grown model fuses as the original (to rounding: Eigen
  // blocks the wider product differently).
  CHECK((encode(pn, &b.image_input, &b.joints, 0.0) - encode(p, &b.image_input, &b.joints, 0.0)).cwiseAbs().maxCoeff() < 1e-6f);
  // With noise the grown model trusts the joints less (its variance adds sd^2 exp(0)).
  CHECK((encode(pn, &b.image_input, &b.joints, 0.5) - encode(p, &b.image_input, &b.joints, 0.5)).cwiseAbs().maxCoeff() > 0.0f);
  CHECK_THROWS_WITH_AS(fine_tuning_start(p, test::tiny_architecture(), "p.safetensors"),
                       "train: cannot fine-tune tiny32 from p.safetensors, a model of architecture tiny32p",
                       std::invalid_argument);
}

TEST_CASE("fusion calibration moves only the encoders' log-variance outputs") {
  TrainSettings s = tiny_settings();
  s.architecture = test::tiny_precision_noise_architecture();
  s.epochs = 1;
  s.loss.joint_input_noise_rad = 0.05;
  s.loss.joint_input_noise_rad_max = 0.5;
  s.loss.joint_input_noise_fraction = 0.5;
  const TrainedModel base = train(toy_data(), s).trained;
  const fs::path dir = fresh_scratch_dir("fusion_only");
  const std::string path = (dir / "base.safetensors").string();
  save_model(path, base);
  TrainSettings calibrate = s;
  calibrate.init_path = path;
  calibrate.init_sha256 = "feed";
  calibrate.fusion_only = true;
  calibrate.loss.fusion_weight_from_joints = true;
  calibrate.adam.weight_decay = 0;  // (the default 1e-5 would move the frozen weights: refused below)
  const TrainedModel tuned = train(toy_data(), calibrate).trained;
  const Eigen::Index L = 16;
  for (std::size_t n = 0; n < 4; ++n)
    for (std::size_t l = 0; l < base.model.networks()[n]->layers.size(); ++l) {
      CAPTURE(n);
      CAPTURE(l);
      const auto& a = base.model.networks()[n]->layers[l];
      const auto& b = tuned.model.networks()[n]->layers[l];
      if (!a.weight.size()) continue;
      const bool head = n < 2 && l + 1 == base.model.networks()[n]->layers.size();
      if (!head) {
        CHECK(a.weight == b.weight);
        CHECK(a.bias == b.bias);
        continue;
      }
      CHECK(a.weight.leftCols(L) == b.weight.leftCols(L));  // the means
      CHECK(a.bias.head(L) == b.bias.head(L));
      CHECK(a.weight.rightCols(a.weight.cols() - L) != b.weight.rightCols(b.weight.cols() - L));
    }
  calibrate.adam.weight_decay = 1e-4;
  CHECK_THROWS_WITH_AS(train(toy_data(), calibrate),
                       "train: fusion calibration needs weight decay 0 (it would move the frozen weights)",
                       std::invalid_argument);
}

TEST_CASE("bad settings and mismatched data are rejected") {
  TrainSettings s = tiny_settings();
  s.epochs = 0;
  CHECK_THROWS_WITH_AS(train(toy_data(), s), "train: epochs must be >= 1", std::invalid_argument);
  s = tiny_settings();
  s.loss.modality_dropout = 1.0;
  CHECK_THROWS_AS(train(toy_data(), s), std::invalid_argument);
  s = tiny_settings();
  s.loss.joint_input_noise_rad = 0.01;
  s.loss.joint_input_noise_rad_max = -0.5;
  CHECK_THROWS_WITH_AS(train(toy_data(), s), "train: joint input noise maximum must be a finite value >= 0",
                       std::invalid_argument);
  s.loss.joint_input_noise_rad_max = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH_AS(train(toy_data(), s), "train: joint input noise maximum must be a finite value >= 0",
                       std::invalid_argument);
  s.loss.joint_input_noise_rad = 0.0;  // a maximum without its minimum
  s.loss.joint_input_noise_rad_max = 0.5;
  CHECK_THROWS_WITH_AS(train(toy_data(), s), "train: a joint input noise maximum needs a joint input noise (its minimum) > 0",
                       std::invalid_argument);
  s = tiny_settings();
  s.loss.fusion_weight_from_joints = true;  // the sum fusion has no fusion weight
  CHECK_THROWS_WITH_AS(train(toy_data(), s),
                       "train: a fusion weight from the joints needs a precision-fusion architecture, tiny32 sums",
                       std::invalid_argument);
  s = tiny_settings();
  s.architecture = mvae128();
  CHECK_THROWS_WITH_AS(train(toy_data(), s), "train: dataset images are 32x32, architecture mvae128 needs 128x128",
                       DatasetError);
}

TEST_CASE("the paper's architecture runs through the MVAE loss: pools, odd sizes, every network gets gradient") {
  const Dataset d = make_toy_arm_dataset(2, 128, 128, 5);
  const std::vector<std::size_t> idx = {0, 1};
  const Normalisation norm = compute_normalisation(d, idx);
  const Mvae<float> m = make_mvae<float>(paper(), 3);
  const MvaeBatch<float> b = make_batch(d, norm, idx.data(), idx.size());
  Vector<float> w = Vector<float>::Ones(128 * 128);
  MvaeGradients<float> g = zero_gradients(m);
  const LossMeans loss = loss_means(mvae_loss(m, w, b, LossSettings{0.1, true, 0.0}, 1, 2, &g), paper(), 0.1);
  CHECK(std::isfinite(loss.total));
  CHECK(loss.total > 0);
  for (std::size_t n = 0; n < 4; ++n) {
    CAPTURE(n);
    double norm_sq = 0;
    for (const auto& l : g[n]) norm_sq += static_cast<double>(l.weight.squaredNorm());
    CHECK(norm_sq > 0);
    CHECK(std::isfinite(norm_sq));
  }
}
