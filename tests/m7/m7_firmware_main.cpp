// A Cortex-M7 firmware image of the fixed-point MAIF alone, for its flash footprint (ctest
// m7_firmware_<model>_flash, arm-none-eabi-size): what a robot firmware links to run the controller:
// the kernel, the model's integer decoders and pixel table, the start-up code and the few C library
// functions they call. Not the measurement harness's printf, timing buffer and test images
// (m7_mvae128_main.cpp links those: 729,552 B of text for the int8 mvae128 at -O3, 693,796 B here).
//
// The loop is a firmware's 1 kHz torque callback: the encoders read from memory-mapped registers
// (volatile), a camera frame every 100 periods (10 Hz) in its DMA buffer, one step, the torque
// written to the drives' registers; the visual pathway sliced over the 100 periods between frames,
// the schedule a firmware needs (an unsliced frame does not fit a period). Under QEMU (ctest
// m7_firmware_<model>_qemu) it runs three frames and passes if no step faulted and the image term
// updated z. The model is chosen at compile time: MAIF_FIRMWARE_MODEL (an identifier of
// maif::model) and MAIF_FIRMWARE_MODEL_HEADER.
#include <unistd.h>

#include <cstddef>
#include <cstdint>

#include "maif/kernel/maif_fixed.hpp"
#include MAIF_FIRMWARE_MODEL_HEADER

namespace {

namespace k = maif::kernel;
using Model = maif::model::MAIF_FIRMWARE_MODEL;
using Q = k::Q15_16;
using Controller = k::Maif<Q, Model, k::DecoderPath::fast>;
constexpr int camera_period = 100;  // periods per camera frame: 10 Hz at 1 kHz

Controller::State state;
Controller::Workspace workspace;
Q camera_frame[Model::image_size];  // the camera's DMA target
Q goal_image[Model::image_size];
// The joint encoders and the drives, as memory-mapped registers would be (raw Q15.16 words).
volatile std::int32_t encoder_q[7], encoder_qdot[7], drive_torque[7];

void say(const char* text) {
  std::size_t n = 0;
  while (text[n] != '\0') ++n;
  (void)write(1, text, n);
}

// The tuned parameters in the fixed-point formats, formed at compile time: read-only data, and no
// float conversion code in the image.
constexpr k::MaifParameters<Q, Model> parameters = [] {
  k::MaifParameters<float, Model> tuned = k::tuned_parameters<float, Model>(k::MaifTuning<float>{}, 0.001f);
  tuned.visual_period = camera_period;
  tuned.visual_slices = camera_period;
  return k::fixed_parameters<Q>(tuned);
}();

}  // namespace

int main() {
  if (k::fixed_parameters_error(parameters)) {
    say("m7-firmware: the parameters are refused: FAIL\n");
    return 1;
  }
  const Controller maif(parameters, k::panda_joint_limits<Q>());

  // Start where the belief is: z0 (the host's encoders would give it; any fixed pattern will do), the
  // encoders reading the joints it decodes to, the goal 0.05 rad further on every joint.
  Q z0[Model::latent_size];
  for (std::size_t i = 0; i < Model::latent_size; ++i) z0[i] = Q::from_raw(static_cast<std::int32_t>(i % 9) * 3277 - 13107);
  for (std::size_t i = 0; i < Model::latent_size; ++i) state.z[i] = Controller::Belief(z0[i]);
  k::JointSensors<Q, 7> sensors{};
  sensors.q = maif.decode_joints(state, workspace);
  for (std::size_t j = 0; j < 7; ++j) encoder_q[j] = sensors.q[j].raw();
  maif.reset(state, z0, sensors);
  k::MaifGoal<Q, 7> goal{};
  for (std::size_t j = 0; j < 7; ++j) goal.q[j] = sensors.q[j] + Q::from_raw(3277);
  goal.image = goal_image;
  for (std::size_t p = 0; p < Model::image_size; ++p) {
    goal_image[p] = Q::from_raw(static_cast<std::int32_t>((p % 17) * 3855));
    camera_frame[p] = Q::from_raw(static_cast<std::int32_t>((p % 29) * 2259));
  }

  unsigned faults = 0, image_updates = 0;
  for (int period = 0; period < 3 * camera_period; ++period) {
    for (std::size_t j = 0; j < 7; ++j) {
      sensors.q[j] = Q::from_raw(encoder_q[j]);
      sensors.qdot[j] = Q::from_raw(encoder_qdot[j]);
    }
    const Controller::Output out = maif.step(state, workspace, sensors, camera_frame, goal);
    for (std::size_t j = 0; j < 7; ++j) drive_torque[j] = out.torque[j].raw();
    faults += out.status.fault() ? 1u : 0u;
    image_updates += out.visual_updated ? 1u : 0u;
  }
  const bool pass = faults == 0 && image_updates >= 2;
  say(pass ? "m7-firmware: 300 periods, no fault, the image term ran: PASS\n"
           : "m7-firmware: a step faulted or the image term never ran: FAIL\n");
  return pass ? 0 : 1;
}
