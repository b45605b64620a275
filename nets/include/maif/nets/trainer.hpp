#pragma once
// Training the MVAE on a babbling dataset: a fixed train/validation split (the last
// validation_fraction of the samples, in recording order, is held out: babbling frames next to each
// other are near-duplicates, so a random split would leak), per-epoch shuffling, mini-batch Adam with
// StepLR, validation loss each epoch, a checkpoint after each epoch (and every N batches) and resume
// from it: a resumed run ends with the same weight bytes as an uninterrupted one with the same settings.
//
// Threads: each mini-batch is cut into `threads` contiguous shares; every thread computes its share's
// gradients into its own buffer and the buffers are summed in thread order. Every random draw is
// keyed by (seed, epoch, sample), so a run is bit-for-bit reproducible for a given seed and thread
// count (the thread count only changes the floating-point summation order).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "maif/nets/adam.hpp"
#include "maif/nets/dataset.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/nets/mvae.hpp"

namespace maif::nets {

struct TrainSettings {
  Architecture architecture = mvae128();  // find_architecture(name, ...) for the named ones
  int epochs = 30;
  int batch_size = 32;
  int threads = 2;
  AdamSettings adam{};
  LossSettings loss{};
  double validation_fraction = 0.1;
  std::uint64_t seed = 1;
  std::string checkpoint_path;  // empty: no checkpoints; else written after every epoch
  // Also a checkpoint after every N batches within an epoch (0: at epoch ends only). Counted in batches
  // rather than epochs because an epoch of the full dataset is minutes long: with epochs the finest
  // setting is the one that exists already. Does not change the results, so a resume may change it.
  int checkpoint_every_batches = 0;
  bool resume = false;          // continue from checkpoint_path if it exists
  // Fine-tuning: start from these weights and their normalisation instead of a fresh He
  // initialisation (same architecture; a fresh Adam state and learning-rate schedule). init_sha256
  // names the file in the settings a checkpoint is checked by. Empty init_path: train from scratch.
  std::string init_path, init_sha256;
  // Fusion calibration (precision fusion): every parameter frozen but the two experts' log-variance
  // outputs (the last layers' logvar_v, logvar_q and logscale_q columns and biases), so that a run on
  // data the encoders never saw fits the fusion weight to how exact each expert is there, not on the
  // samples the visual encoder has learnt (it is more exact on those: mvae128p, README).
  bool fusion_only = false;
};

struct TrainSplit {
  std::vector<std::size_t> train, validation;
};
TrainSplit split_dataset(std::size_t samples, double validation_fraction);

struct EpochReport {
  int epoch = 0;  // 0-based
  double learning_rate = 0;
  LossMeans train, validation;
  double seconds = 0;
};

struct TrainProgress {
  int epoch = 0, epochs = 0;
  std::size_t batch = 0, batches = 0;  // batches done in this epoch, per epoch
  double running_loss = 0;             // mean total loss over this epoch's batches so far
  double samples_per_second = 0;
  double eta_seconds = 0;              // for the whole run
};

struct TrainCallbacks {
  std::function<void(const TrainProgress&)> on_batch;  // may be empty
  std::function<void(const EpochReport&)> on_epoch;    // may be empty
};

struct TrainResult {
  TrainedModel trained;
  std::vector<EpochReport> epochs;  // this run's epochs (after a resume: only the new ones)
};

// Throws std::invalid_argument for bad settings (one-line message), SafetensorsError for a bad
// checkpoint, and DatasetError for a dataset that does not fit the architecture.
TrainResult train(const Dataset& data, const TrainSettings& settings, const TrainCallbacks& callbacks = {});

// The initial model of a fine-tuning run in architecture `arch`: `init` itself if it has that
// architecture, or a precision-fusion model grown to the noise-aware fusion (its joint encoder's last
// layer gets the logscale_q outputs with weights 0 and bias 0, so the sensor noise's variance starts at
// sd^2; every other value kept), or one read as the sensor-only fusion (the same shapes; the second
// output block becomes logscale_q). Anything else throws std::invalid_argument naming `what`.
Mvae<float> fine_tuning_start(Mvae<float> init, const Architecture& arch, const std::string& what);

// Mean losses over the given samples, deterministic z (no noise, no dropout).
LossMeans evaluate_loss(const TrainedModel& m, const Dataset& data, const std::vector<std::size_t>& samples,
                        int threads);

// Builds the network inputs of the given samples with the model's normalisation.
MvaeBatch<float> make_batch(const Dataset& data, const Normalisation& norm, const std::size_t* samples,
                            std::size_t count);
void fill_batch(const Dataset& data, const Normalisation& norm, const std::size_t* samples, std::size_t count,
                MvaeBatch<float>& batch);  // reuses batch's memory

nlohmann::json settings_to_json(const TrainSettings& s);

}  // namespace maif::nets
