#pragma once
// How well a trained MVAE reconstructs held-out data, for each way of forming z:
// from both modalities, from the joints only, from the image only (what the occlusion experiment
// and the controller's start-up rely on). Joint errors in radians per joint; image errors on the
// [0,1] intensities, unweighted, with PSNR = 10 log10(1 / MSE).
#include <array>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "maif/nets/dataset.hpp"
#include "maif/nets/model_io.hpp"

namespace maif::nets {

struct ReconstructionScores {
  std::array<double, 7> joint_rmse_rad{};
  double image_mse = 0;
  double image_psnr_db = 0;
  // The same over the arm's pixels only (those whose true intensity is not 0, the background): a mostly
  // black frame inflates the whole-frame PSNR.
  double arm_image_mse = 0;
  double arm_image_psnr_db = 0;
};

// Joint-sensor noise in the evaluation inputs: N(0, joint_noise_var) [rad^2] added to every joint the
// encoder sees (the scores still compare with the true joints), drawn from `seed` per sample; a
// precision-fusion model's joint encoder is told the std, sqrt(joint_noise_var).
struct EvaluationOptions {
  std::size_t count = 0;         // evaluate samples [0, count) (0 = all)
  double joint_noise_var = 0.0;  // rad^2
  std::uint64_t seed = 1;
};

struct EvaluationReport {
  std::size_t samples = 0;
  double joint_noise_var = 0.0;
  ReconstructionScores both, joints_only, image_only;
};

// Evaluates on samples [0, count) of the dataset (count 0 = all). Throws DatasetError if the
// dataset's image size does not match the model.
EvaluationReport evaluate_model(const TrainedModel& m, const Dataset& data, const EvaluationOptions& options = {});

nlohmann::json to_json(const EvaluationReport& r);

// The model's image (z from both modalities) for each listed sample, as 8-bit pixels. Predictions
// outside [0,1] are clamped here, for display only (the scores above use the raw values).
std::vector<std::uint8_t> reconstruct_images(const TrainedModel& m, const Dataset& data,
                                             const std::vector<std::size_t>& samples);

}  // namespace maif::nets
