// The Cortex-M7 golden check: replays data/golden's PAIF, BPC and fixture32 MAIF traces through the C
// interface built for the M7 (arm-none-eabi, fpv5-d16, hard float) and requires every output bit to
// equal the x86-64 recording. Runs under `qemu-system-arm -M mps2-an500 -semihosting -icount shift=0`;
// the files are read from the host through semihosting. All memory is static.
//
// Also reports the instructions each controller step took (worst, p99, mean over the trace), counted
// as tests/mps2/systick.hpp describes: QEMU's instruction count, not a real M7's cycles (no caches,
// no pipeline, no flash wait states), and never a pass/fail criterion. After the golden files, the
// fixture32 MAIF runs through the C++ kernel (the C interface has no visual_slices yet) with a camera
// frame and a goal image every 100 steps (a 10 Hz camera at 1 kHz): joint-only steps (no images), the
// unsliced visual step and the visual pathway sliced over 50 and 100 steps, each reported per step
// (one step = one 1 ms control period).
#include <cstdint>
#include <cstdio>

#include "golden_check.hpp"
#include "maif/kernel/maif.hpp"
#include "maif/model/fixture32.h"
#include "maif/model/fixture32.hpp"
#include "systick.hpp"

namespace {

alignas(16) unsigned char arena[1u << 20];
std::uint32_t durations[4096];

// Instructions per SysTick tick (tests/mps2/systick.hpp).
double calibrate() {
  return static_cast<double>(maif::mps2::calibration_instructions) / static_cast<double>(maif::mps2::calibration_ticks());
}

void report(const char* name, std::size_t count, double per_tick) {
  if (count == 0) return;
  // Insertion sort: a few thousand values, no library call.
  for (std::size_t i = 1; i < count; ++i) {
    const std::uint32_t v = durations[i];
    std::size_t j = i;
    for (; j > 0 && durations[j - 1] > v; --j) durations[j] = durations[j - 1];
    durations[j] = v;
  }
  double sum = 0;
  for (std::size_t i = 0; i < count; ++i) sum += durations[i];
  const std::size_t p99 = (count * 99 + 99) / 100 - 1;
  std::printf("m7-icount: %-16s %5u steps: instructions per step worst %8.0f  p99 %8.0f  mean %8.0f\n", name,
              static_cast<unsigned>(count), durations[count - 1] * per_tick, durations[p99] * per_tick,
              sum / static_cast<double>(count) * per_tick);
}

namespace k = maif::kernel;
using Fixture = maif::model::fixture32;
using FixtureMaif = k::Maif<float, Fixture, k::DecoderPath::fast>;  // the C interface's path
FixtureMaif::State maif_state;
FixtureMaif::Workspace maif_workspace;
float camera_image[Fixture::image_size], goal_image[Fixture::image_size];

// `steps` control periods of the fixture32 MAIF at visual_period `period`, `slices` slices, with or
// without the images (deterministic patterns in [0, 1]); instructions per period into `durations`.
void measure_maif(const char* name, int period, int slices, bool images, std::size_t steps, double per_tick) {
  k::MaifParameters<float, Fixture> p = k::tuned_parameters<float, Fixture>(k::MaifTuning<float>{}, 0.001f);
  p.visual_period = period;
  p.visual_slices = slices;
  if (const char* e = k::parameters_error(p)) {
    std::printf("m7-icount: %s: %s\n", name, e);
    return;
  }
  const FixtureMaif maif(p, k::panda_joint_limits<float>());
  for (std::size_t i = 0; i < Fixture::image_size; ++i) {
    camera_image[i] = static_cast<float>(i % 29) / 28.0f;
    goal_image[i] = static_cast<float>(i % 17) / 16.0f;
  }
  float z0[Fixture::latent_size];
  for (std::size_t i = 0; i < Fixture::latent_size; ++i) z0[i] = 0.05f * static_cast<float>(static_cast<int>(i % 9) - 4);
  k::JointSensors<float, 7> sensors{};
  for (std::size_t i = 0; i < Fixture::latent_size; ++i) maif_state.z[i] = z0[i];
  sensors.q = maif.decode_joints(maif_state, maif_workspace);
  maif.reset(maif_state, z0, sensors);
  k::MaifGoal<float, 7> goal{};
  for (std::size_t j = 0; j < 7; ++j) goal.q[j] = sensors.q[j] + 0.05f;
  goal.image = images ? goal_image : nullptr;
  std::uint32_t faults = 0, updates = 0;
  for (std::size_t s = 0; s < steps; ++s) {
    const std::uint32_t t0 = maif::mps2::now();
    const FixtureMaif::Output out = maif.step(maif_state, maif_workspace, sensors, images ? camera_image : nullptr, goal);
    durations[s] = maif::mps2::now() - t0;
    faults += out.status.fault() ? 1u : 0u;
    updates += out.visual_updated ? 1u : 0u;
  }
  std::printf("m7-icount: %s: visual_period %d, visual_slices %d, %u image updates, %u faults\n", name, period, slices,
              static_cast<unsigned>(updates), static_cast<unsigned>(faults));
  report(name, steps, per_tick);
}

}  // namespace

int main() {
  maif::mps2::start_systick();
  const double per_tick = calibrate();
  std::printf("m7-icount: %.3f instructions per SysTick tick (calibrated)\n", per_tick);

  const maif_model* models[] = {&maif_model_fixture32};
  std::printf("m7-icount: controller blocks (RAM): PAIF %u B, BPC %u B, MAIF fixture32 %u B\n",
              static_cast<unsigned>(maif_paif_size()), static_cast<unsigned>(maif_bpc_size()),
              static_cast<unsigned>(maif_maif_size(&maif_model_fixture32)));
  struct File {
    const char* path;
    const char* name;
  };
  const File files[] = {{MAIF_GOLDEN_DIR "/paif.golden", "PAIF"},
                        {MAIF_GOLDEN_DIR "/bpc.golden", "BPC"},
                        {MAIF_GOLDEN_DIR "/maif_fixture32.golden", "MAIF fixture32"}};
  int failed = 0;
  for (const File& file : files) {
    maif::golden::StepTimer timer{maif::mps2::now, durations, sizeof durations / sizeof durations[0], 0};
    const maif::golden::CheckResult r =
        maif::golden::check_file(file.path, models, 1, arena, sizeof arena, 0.0f, &timer);
    std::printf("m7-golden: %s %s\n", r.ok ? "pass" : "FAIL", r.message);
    failed += r.ok ? 0 : 1;
    if (r.ok) report(file.name, timer.count, per_tick);
  }
  constexpr std::size_t steps = 1000;  // ten camera frames
  measure_maif("MAIF joint-only", 100, 1, false, steps, per_tick);
  measure_maif("MAIF unsliced", 100, 1, true, steps, per_tick);
  measure_maif("MAIF sliced 50", 100, 50, true, steps, per_tick);
  measure_maif("MAIF sliced 100", 100, 100, true, steps, per_tick);
  std::printf("m7-golden: %s (%d of %d files failed)\n", failed ? "FAILED" : "ALL PASSED", failed,
              static_cast<int>(sizeof files / sizeof files[0]));
  return failed ? 1 : 0;
}
