#pragma once
// A trained MVAE as a safetensors file (see safetensors.hpp for the container):
//   tensors   "<net>.<layer>.weight" / ".bias" for every parameterised layer of the four networks
//             (net = enc_v, enc_q, dec_v, dec_q; layer = index in architecture.hpp; shapes as
//             LayerDesc::weight_shape() and [bias_count]), "sigma_q" [7] (per-joint variance, rad^2)
//             and "sigma_v" [H, W] (per-pixel intensity variance; sqrt = the loss's precision mask).
//   metadata  format = "maif-mvae-1", architecture = "mvae128" | "paper",
//             q_mean, q_std = JSON arrays of 7 numbers, image_mean, image_std = numbers (as text),
//             image_output = "intensity" (dec_v predicts [0,1] intensities), joint_output =
//             "normalised" (dec_q predicts (q - q_mean) / q_std), dataset_sha256, training = JSON,
//             camera_supersampling = the training images' camera samples per pixel side, a decimal
//             integer 1..8 (plant::CameraConfig::supersampling; absent in files from before it: 1),
//             hand = "on" | "off": whether the training frames' arm carried the Franka hand (absent: off).
// A checkpoint is the same file plus the optimiser state: "adam.m.<tensor>", "adam.v.<tensor>" and
// metadata adam_steps, epochs_done (non-negative decimal integers) and, for a checkpoint written in the
// middle of an epoch, batches_done (batches of epoch epochs_done already trained) and epoch_sums (JSON:
// that epoch's loss sums so far, {"image", "joint", "kl", "samples", "running"}). A checkpoint without
// batches_done is at an epoch boundary (the format before mid-epoch checkpoints).
// Numbers in metadata are printed with 17 significant digits, so the float values round-trip exactly.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "maif/nets/adam.hpp"
#include "maif/nets/mvae.hpp"
#include "maif/nets/normalisation.hpp"
#include "maif/nets/safetensors.hpp"

namespace maif::nets {

inline constexpr const char* model_format = "maif-mvae-1";

struct TensorSpec {
  std::string name;
  std::vector<std::int64_t> shape;
};

// Every tensor a model file of this architecture must hold, in a fixed order.
std::vector<TensorSpec> expected_tensors(const Architecture& arch);

struct TrainedModel {
  Mvae<float> model;
  Normalisation normalisation;
  std::string dataset_sha256;
  nlohmann::json training = nlohmann::json::object();  // settings and results, free-form
  // The camera the training images came from (its samples per pixel side): a controller must feed
  // the model frames of the same camera, so the model carries it (codegen bakes it in).
  int camera_supersampling = 1;
  // Whether the arm in those images carried the Franka hand: the loop's arm must look the same.
  bool hand = false;
};

struct Checkpoint {
  TrainedModel trained;
  AdamState<float> adam;
  int epochs_done = 0;
  std::size_t batches_done = 0;  // of epoch `epochs_done`; 0 at an epoch boundary
  LossSums epoch_sums;           // loss sums of those batches (the epoch's report needs them)
  double running_loss = 0;       // sum of those batches' mean total losses (the progress display's)
};

SafetensorsFile to_safetensors(const TrainedModel& m);
SafetensorsFile to_safetensors(const Checkpoint& c);

// Checks the architecture name, every expected tensor's presence and shape, no unexpected tensors
// (optimiser tensors only when reading a checkpoint) and the metadata; throws SafetensorsError.
// `arch` null: the file's architecture must be one of the named ones (find_architecture); otherwise
// the file must name `arch` (lets tests and experiments use their own architectures).
TrainedModel model_from_safetensors(const SafetensorsFile& f, const std::string& what,
                                    const Architecture* arch = nullptr);
Checkpoint checkpoint_from_safetensors(const SafetensorsFile& f, const std::string& what,
                                       const Architecture* arch = nullptr);

void save_model(const std::string& path, const TrainedModel& m);
TrainedModel load_model(const std::string& path, const Architecture* arch = nullptr);

// The architectures find_architecture knows (architecture_names), comma-separated: for help texts and
// error messages, so that no list of them is kept by hand.
std::string known_architectures();
void save_checkpoint(const std::string& path, const Checkpoint& c);
Checkpoint load_checkpoint(const std::string& path, const Architecture* arch = nullptr);

}  // namespace maif::nets
