// The Cortex-M7 golden check: replays data/golden's PAIF, BPC and fixture32 MAIF traces through the C
// interface built for the M7 (arm-none-eabi, fpv5-d16, hard float) and the Q15.16 PAIF and BPC traces
// through the fixed-point kernels (golden_fixed.hpp), the MAIF-Q16 trace (golden_maif_fixed.hpp), and
// runs the fixed-point MAIF's integer-only run (tests/m3/maif_q16_run.hpp); every output bit must equal the x86-64 recording (and, for the fixed-point
// ones, the Cortex-M3's, tests/m3). Runs under `qemu-system-arm -M mps2-an500 -semihosting -icount shift=0`;
// the files are read from the host through semihosting. All memory is static.
//
// Also reports the instructions each controller step took (worst, p99, mean over the trace), counted
// as tests/mps2/systick.hpp describes: QEMU's instruction count, not a real M7's cycles (no caches,
// no pipeline, no flash wait states), and never a pass/fail criterion. After the golden files, the
// fixture32 MAIF runs through the C++ kernel (the same kernel the C interface wraps) with a camera
// frame and a goal image every 100 steps (a 10 Hz camera at 1 kHz): joint-only steps (no images), the
// unsliced visual step and the visual pathway sliced over 50 and 100 steps, each reported per step
// (one step = one 1 ms control period).
#include <cstdint>
#include <cstdio>

#include "golden_check.hpp"
#include "maif/kernel/maif.hpp"
#include "maif/model/fixture32.h"
#include "maif/model/fixture32.hpp"
#include "step_report.hpp"
#include "systick.hpp"
#ifdef MAIF_M7_HAS_Q16
#include "golden_maif_fixed.hpp"
#include "maif_q16_run.hpp"
#endif

namespace {

alignas(16) unsigned char arena[1u << 20];
std::uint32_t durations[4096];

namespace k = maif::kernel;
using Fixture = maif::model::fixture32;
using FixtureMaif = k::Maif<float, Fixture, k::DecoderPath::fast>;  // the C interface's path
FixtureMaif::State maif_state;
FixtureMaif::Workspace maif_workspace;
float camera_image[Fixture::image_size], goal_image[Fixture::image_size];
#ifdef MAIF_M7_HAS_Q16
maif::m3::MaifQ16Run q16_run;
#endif

// `steps` control periods of the fixture32 MAIF at visual_period `period`, `slices` slices, with or
// without the images (deterministic patterns in [0, 1]); instructions per period into `durations`.
void measure_maif(const char* name, int period, int slices, bool images, std::size_t steps, std::uint32_t calibration) {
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
  maif::mps2::report_steps("m7-icount", name, durations, steps, calibration);
}

}  // namespace

int main() {
  maif::mps2::start_systick();
  const std::uint32_t calibration = maif::mps2::calibration_ticks();
  std::printf("m7-icount: %u SysTick ticks for %u instructions (calibration)\n", static_cast<unsigned>(calibration),
              static_cast<unsigned>(maif::mps2::calibration_instructions));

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
                        {MAIF_GOLDEN_DIR "/maif_fixture32.golden", "MAIF fixture32"},
                        {MAIF_GOLDEN_DIR "/paif_q16.golden", "PAIF-Q16"},
                        {MAIF_GOLDEN_DIR "/bpc_q16.golden", "BPC-Q16"}};
  int failed = 0;
  for (const File& file : files) {
    maif::golden::StepTimer timer{maif::mps2::now, durations, sizeof durations / sizeof durations[0], 0};
    const maif::golden::CheckResult r =
        maif::golden::check_file(file.path, models, 1, arena, sizeof arena, 0.0f, &timer);
    std::printf("m7-golden: %s %s\n", r.ok ? "pass" : "FAIL", r.message);
    failed += r.ok ? 0 : 1;
    if (r.ok) maif::mps2::report_steps("m7-icount", file.name, durations, timer.count, calibration);
  }
  constexpr std::size_t steps = 1000;  // ten camera frames
  measure_maif("MAIF joint-only", 100, 1, false, steps, calibration);
  measure_maif("MAIF unsliced", 100, 1, true, steps, calibration);
  measure_maif("MAIF sliced 50", 100, 50, true, steps, calibration);
  measure_maif("MAIF sliced 100", 100, 100, true, steps, calibration);
#ifdef MAIF_M7_HAS_Q16
  // The fixed-point MAIF (fixture32_q16): the integer-only run of tests/m3/maif_q16_run.hpp, whose
  // hash the x86-64 test and the Cortex-M3 image check too.
  {
    maif::golden::StepTimer timer{maif::mps2::now, durations, sizeof durations / sizeof durations[0], 0};
    const maif::golden::CheckResult r = maif::golden::check_maif_q16_file(MAIF_GOLDEN_DIR "/maif_q16.golden", &timer);
    std::printf("m7-golden: %s %s\n", r.ok ? "pass" : "FAIL", r.message);
    failed += r.ok ? 0 : 1;
    if (r.ok) maif::mps2::report_steps("m7-icount", "MAIF-Q16", durations, timer.count, calibration);
  }
  const std::uint64_t h = maif::m3::run_maif_q16(q16_run, [] {}, [] {});
  const bool q16_ok = h == maif::m3::kMaifQ16Hash;
  std::printf("m7-golden: %s MAIF-Q16 fixture32, %d steps: hash %08lx%08lx %s the x86-64 and Cortex-M3 runs'\n",
              q16_ok ? "pass" : "FAIL", maif::m3::kMaifQ16Steps, static_cast<unsigned long>(h >> 32),
              static_cast<unsigned long>(h & 0xffffffffu), q16_ok ? "equals" : "DIFFERS from");
  failed += q16_ok ? 0 : 1;
  // The same run with the visual pathway sliced over 10 periods (its own hash, x86-64 and M3 alike).
  const std::uint64_t hs = maif::m3::run_maif_q16<maif::m3::kMaifQ16Slices>(q16_run, [] {}, [] {});
  const bool q16_sliced_ok = hs == maif::m3::kMaifQ16SlicedHash;
  std::printf("m7-golden: %s MAIF-Q16 fixture32 sliced over %d, %d steps: hash %08lx%08lx %s the x86-64 and Cortex-M3 runs'\n",
              q16_sliced_ok ? "pass" : "FAIL", maif::m3::kMaifQ16Slices, maif::m3::kMaifQ16Steps,
              static_cast<unsigned long>(hs >> 32), static_cast<unsigned long>(hs & 0xffffffffu),
              q16_sliced_ok ? "equals" : "DIFFERS from");
  failed += q16_sliced_ok ? 0 : 1;
  constexpr int q16_checks = 3;
#else
  constexpr int q16_checks = 0;
#endif
  std::printf("m7-golden: %s (%d of %d checks failed)\n", failed ? "FAILED" : "ALL PASSED", failed,
              static_cast<int>(sizeof files / sizeof files[0]) + q16_checks);
  return failed ? 1 : 0;
}
