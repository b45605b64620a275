#pragma once
// What maif-bench times, behind a plain interface: the MAIF steps of each model (one translation unit
// per model, maif_timing_mvae128.cpp and maif_timing_paper.cpp, where the kernel's decoder templates are
// instantiated), PAIF and BPC (maif_timing_baselines.cpp), and the kernel's decoders at a given z for
// checking an anchor (libtorch, oneDNN) before it is timed.
// Why the split: maif_bench.cpp keeps the command line, the table and the JSON (CLI11, nlohmann/json and
// Eigen's GEMM peak probe, ~13 s of -O3 compile) and includes no kernel header, so touching a kernel
// header rebuilds only the model files, which also compile in parallel; one file took 35 s.
#include <time.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace maif::bench {

// One timed run: per step, wall time (steady_clock) and thread CPU time (CLOCK_THREAD_CPUTIME_ID).
struct StepTimes {
  std::vector<double> wall_us, cpu_us;  // cpu_us empty for the baselines
  std::uint64_t faults = 0;             // timed steps that faulted (a fault returns early and would flatter)
};

// A timed model's facts (from its generated header).
struct TimedModel {
  std::string name, architecture, weights_sha256, weights_file;
  std::uint64_t multiply_adds = 0;  // per visual step: both decoders forward + input-VJP
  std::size_t latent_size = 0, image_size = 0, joint_count = 0;
  bool has_int16 = false;  // the header carries int16 weights (maif-codegen --quantize): the Q15.16 step
  bool has_int8 = false;   // and an int8 form (the trained model only)
};

enum class TimedPath { fast, reference };
enum class TimedScalar {
  float32,       // the float kernel
  q15_16_int16,  // the fixed-point MAIF (maif_fixed.hpp): the Q15.16 law, the int16 decoders
  q15_16_int8,   // the same law with the int8 decoders (fast path only)
};

// The MAIF step in a closed loop around the decoupled bench plant (decoupled_joints.hpp), the tuned
// defaults, the image terms every visual_period-th step; `checksum` accumulates the torques so that
// nothing is optimised away. mvae128: the trained model when it was built in, else the random fixture.
TimedModel mvae128_model();
StepTimes time_mvae128(TimedScalar scalar, TimedPath path, int steps, int visual_period, double& checksum);
TimedModel paper_model();
StepTimes time_paper(TimedPath path, int steps, int visual_period, double& checksum);

// PAIF and BPC (float) in the same loop.
StepTimes time_paif(int steps, double& checksum);
StepTimes time_bpc(int steps, double& checksum);

// The kernel's fast-path decoders at z: g_v(z), g_q(z) and dz = J_v(z)^T w_v + J_q(z)^T w_q.
struct KernelDecoding {
  std::vector<float> image, joints, dz;
};
KernelDecoding decode_mvae128(const float* z, const float* w_v, const float* w_q);
KernelDecoding decode_paper(const float* z, const float* w_v, const float* w_q);

inline double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace maif::bench
