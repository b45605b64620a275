#pragma once
// Motor babbling: the plant is driven by a baseline controller through uniform random joint goals in a
// joint box, and (q, qdot, camera image) triples are sampled along the way at a fixed interval. This is
// how the MVAE's training data is made (the paper's code: the proprioceptive AIC, a new goal every 6 s,
// every 46th joint sample paired with a camera frame).
//
// Determinism independent of the thread count: the samples are produced in chunks of `chunk_samples`;
// chunk c starts from home with its own seed derived from (seed, c) and fills rows
// [c * chunk_samples, ...) of the dataset, whichever worker thread runs it.
#include <cstdint>
#include <functional>
#include <string>

#include "maif/nets/dataset.hpp"
#include "maif/plant/arm_description.hpp"
#include "reach_tasks.hpp"

namespace maif::app {

struct BabblingConfig {
  int samples = 1000;
  std::uint64_t seed = 1;
  int image_size = 128;
  int supersampling = 1;            // plant::CameraConfig::supersampling
  JointBox box = reach_box();
  std::string controller = "bpc";   // drives the plant between goals
  double goal_time_s = 1.5;         // a new goal this often; BPC needs ~1.5 s, a longer hold only adds resting frames
  double sample_interval_s = 0.046; // one sample per interval
  int chunk_samples = 500;
  int threads = 2;
};

// progress(done, total) is called from the calling thread about every 0.5 s and at the end.
nets::Dataset babble(const plant::ArmDescription& arm, const BabblingConfig& config,
                     const std::function<void(std::size_t, std::size_t)>& progress);

}  // namespace maif::app
