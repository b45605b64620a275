// Instructions per control period of the shipped mvae128 MAIF on the Cortex-M7 under QEMU (opt-in:
// -DMAIF_M7_MVAE128=ON, tests/m7/CMakeLists.txt): the C++ kernel on the fast path, a camera frame and a
// goal image every 100 periods (10 Hz at 1 kHz; deterministic patterns, the arithmetic's cost does not
// depend on the pixel values), joint-only (no images), unsliced, and sliced over 50 and 100 periods; and
// a frame every 1000 periods sliced over 1000. With MAIF_M7_MVAE128_FIXED (the model generated with
// --quantize int16 or int8: -DMAIF_M7_MVAE128_QUANTIZE=int16|int8) also the fixed-point MAIF
// (Maif<Q15_16, mvae128> over those integer decoders, maif_fixed.hpp) joint-only and sliced; with
// MAIF_M7_MVAE128_FIXED_ONLY (-DMAIF_M7_MVAE128_FIXED_ONLY=ON) only that, so that the image links the
// fixed-point firmware alone (its flash: arm-none-eabi-size).
// QEMU's instruction count (tests/mps2/systick.hpp), not a real M7's cycles; a measurement, never a
// pass/fail criterion. The model's controller, state and workspace are static (~0.73 MB of RAM); only the
// decoders' weights are linked (--gc-sections drops the encoders and the int16 arrays).
#include <cstdint>
#include <cstdio>

#include "maif/kernel/maif.hpp"
#ifdef MAIF_M7_MVAE128_FIXED
#include "maif/kernel/maif_fixed.hpp"
#endif
#include "maif/model/mvae128.hpp"
#include "step_report.hpp"
#include "systick.hpp"

namespace {

namespace k = maif::kernel;
using Model = maif::model::mvae128;
std::uint32_t durations[1024];

#ifndef MAIF_M7_MVAE128_FIXED_ONLY
using Kernel = k::Maif<float, Model, k::DecoderPath::fast>;
Kernel::State state;
Kernel::Workspace workspace;
float camera_image[Model::image_size], goal_image[Model::image_size];

void measure(const char* name, int period, int slices, bool images, std::size_t periods, std::uint32_t calibration) {
  k::MaifParameters<float, Model> p = k::tuned_parameters<float, Model>(k::MaifTuning<float>{}, 0.001f);
  p.visual_period = period;
  p.visual_slices = slices;
  if (const char* e = k::parameters_error(p)) {
    std::printf("m7-mvae128: %s: %s\n", name, e);
    return;
  }
  const Kernel maif(p, k::panda_joint_limits<float>());
  float z0[Model::latent_size];
  for (std::size_t i = 0; i < Model::latent_size; ++i) {
    z0[i] = 0.05f * static_cast<float>(static_cast<int>(i % 9) - 4);
    state.z[i] = z0[i];
  }
  k::JointSensors<float, 7> sensors{};
  sensors.q = maif.decode_joints(state, workspace);
  maif.reset(state, z0, sensors);
  k::MaifGoal<float, 7> goal{};
  for (std::size_t j = 0; j < 7; ++j) goal.q[j] = sensors.q[j] + 0.05f;
  goal.image = images ? goal_image : nullptr;
  unsigned updates = 0, faults = 0;
  for (std::size_t s = 0; s < periods; ++s) {
    const std::uint32_t t0 = maif::mps2::now();
    const Kernel::Output out = maif.step(state, workspace, sensors, images ? camera_image : nullptr, goal);
    durations[s] = maif::mps2::now() - t0;
    updates += out.visual_updated ? 1u : 0u;
    faults += out.status.fault() ? 1u : 0u;
  }
  std::printf("m7-mvae128: %s: visual_period %d, visual_slices %d, %u image updates, %u faults\n", name, period,
              slices, updates, faults);
  maif::mps2::report_steps("m7-mvae128", name, durations, periods, calibration);  // one step = one period
}
#endif

#ifdef MAIF_M7_MVAE128_FIXED
using Q = k::Q15_16;
using FixedKernel = k::Maif<Q, Model, k::DecoderPath::fast>;
FixedKernel::State fixed_state;
FixedKernel::Workspace fixed_workspace;
Q fixed_camera[Model::image_size], fixed_goal_image[Model::image_size];

void measure_fixed(const char* name, int period, int slices, bool images, std::size_t periods, std::uint32_t calibration) {
  k::MaifParameters<float, Model> f = k::tuned_parameters<float, Model>(k::MaifTuning<float>{}, 0.001f);
  f.visual_period = period;
  f.visual_slices = slices;
  const k::MaifParameters<Q, Model> p = k::fixed_parameters<Q>(f);
  if (const char* e = k::fixed_parameters_error(p)) {
    std::printf("m7-mvae128: %s: %s\n", name, e);
    return;
  }
  const FixedKernel maif(p, k::panda_joint_limits<Q>());
  Q z0[Model::latent_size];
  for (std::size_t i = 0; i < Model::latent_size; ++i) z0[i] = Q::from_raw(static_cast<std::int32_t>(i % 9) * 3277 - 13107);
  k::JointSensors<Q, 7> sensors{};
  for (std::size_t i = 0; i < Model::latent_size; ++i) fixed_state.z[i] = FixedKernel::Belief(z0[i]);
  sensors.q = maif.decode_joints(fixed_state, fixed_workspace);
  maif.reset(fixed_state, z0, sensors);
  k::MaifGoal<Q, 7> goal{};
  for (std::size_t j = 0; j < 7; ++j) goal.q[j] = sensors.q[j] + Q::from_raw(3277);
  goal.image = images ? fixed_goal_image : nullptr;
  unsigned updates = 0, faults = 0;
  for (std::size_t s = 0; s < periods; ++s) {
    const std::uint32_t t0 = maif::mps2::now();
    const FixedKernel::Output out = maif.step(fixed_state, fixed_workspace, sensors, images ? fixed_camera : nullptr, goal);
    durations[s] = maif::mps2::now() - t0;
    updates += out.visual_updated ? 1u : 0u;
    faults += out.status.fault() ? 1u : 0u;
  }
  std::printf("m7-mvae128: %s: visual_period %d, visual_slices %d, %u image updates, %u faults\n", name, period,
              slices, updates, faults);
  maif::mps2::report_steps("m7-mvae128", name, durations, periods, calibration);
}
#endif

}  // namespace

int main() {
  maif::mps2::start_systick();
  const std::uint32_t calibration = maif::mps2::calibration_ticks();
  std::printf("m7-mvae128: %u SysTick ticks for %u instructions (calibration)\n", static_cast<unsigned>(calibration),
              static_cast<unsigned>(maif::mps2::calibration_instructions));
  constexpr std::size_t periods = 300;  // three camera frames
#ifndef MAIF_M7_MVAE128_FIXED_ONLY
  std::printf("m7-mvae128: controller + state + workspace %u B\n",
              static_cast<unsigned>(sizeof(Kernel) + sizeof state + sizeof workspace));
  for (std::size_t i = 0; i < Model::image_size; ++i) {
    camera_image[i] = static_cast<float>(i % 29) / 28.0f;
    goal_image[i] = static_cast<float>(i % 17) / 16.0f;
  }
  measure("joint-only", 100, 1, false, periods, calibration);
  measure("unsliced", 100, 1, true, periods, calibration);
  measure("sliced 50", 100, 50, true, periods, calibration);
  measure("sliced 100", 100, 100, true, periods, calibration);
  // One frame per second, sliced over its 1000 periods: what fits beside the joint pathway (~278k of the
  // 480k per period; README, "Time-sliced visual pathway").
  measure("sliced 1000", 1000, 1000, true, 1000, calibration);
#endif
#ifdef MAIF_M7_MVAE128_FIXED
  std::printf("m7-mvae128: Q16 (Q15.16 law, int%d decoders) controller + state + workspace %u B\n",
              Model::quantized_weight_bits,
              static_cast<unsigned>(sizeof(FixedKernel) + sizeof fixed_state + sizeof fixed_workspace));
  for (std::size_t i = 0; i < Model::image_size; ++i) {
    fixed_camera[i] = Q::from_raw(static_cast<std::int32_t>((i % 29) * 2259));  // ~ (i % 29) / 29
    fixed_goal_image[i] = Q::from_raw(static_cast<std::int32_t>((i % 17) * 3855));
  }
  measure_fixed("Q16 joint-only", 100, 1, false, periods, calibration);
  measure_fixed("Q16 unsliced", 100, 1, true, periods, calibration);
  measure_fixed("Q16 sliced 100", 100, 100, true, periods, calibration);
  measure_fixed("Q16 sliced 1000", 1000, 1000, true, 1000, calibration);
#endif
  std::printf("m7-mvae128: DONE\n");
  return 0;
}
