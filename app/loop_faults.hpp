#pragma once
// Faults injected into the closed loop (`maif sim --fault-*`), to see what a controller does when the
// robot's I/O misbehaves rather than its sensors being noisy. Each is off by default; times are
// simulated seconds from the episode's start, and each fault acts in every episode of a run.
//
//   joint dropout     for `periods` plant periods from `start_s` the controller gets stale joint
//                     sensors: the reading at `start_s`, over and over;
//   missed periods    the controller is not called for `periods` plant periods from `start_s`: the
//                     plant keeps applying the last torque (a firmware overrun);
//   camera freeze     from `start_s` on the camera delivers no new frame: the controller keeps the last;
//   frame delay       each frame reaches the controller `delay_s` after its capture (a slow camera link);
//   torque saturation for `duration_s` from `start_s` the torque reaching the motors is clamped to
//                     `scale` x tau_max (an amplifier limit the controller does not know about);
//   payload           at `start_s` a `mass_kg` payload is welded to the flange at the hand's TCP
//                     (plant.hpp, attach_payload): a load that neither the robot's gravity
//                     compensation nor the controller knows about, until the episode ends.
#include <optional>
#include <string>

namespace maif::app {

struct JointDropout {
  double start_s = 0.0;
  long periods = 0;
};

struct MissedPeriods {
  double start_s = 0.0;
  long periods = 0;
};

struct TorqueSaturation {
  double start_s = 0.0;
  double duration_s = 0.0;
  double scale = 1.0;  // in [0, 1]
};

struct Payload {
  double start_s = 0.0;
  double mass_kg = 0.0;  // > 0
};

struct LoopFaults {
  std::optional<JointDropout> joint_dropout;
  std::optional<MissedPeriods> missed_periods;
  std::optional<double> camera_freeze_s;
  double frame_delay_s = 0.0;
  std::optional<TorqueSaturation> torque_saturation;
  std::optional<Payload> payload;

  bool any() const {
    return joint_dropout || missed_periods || camera_freeze_s || frame_delay_s > 0.0 || torque_saturation || payload;
  }
};

// nullptr when every set fault is valid (finite, non-negative times, periods >= 1, scale in [0, 1],
// delay in [0, 1] s, payload mass in (0, 20] kg), else a one-line reason.
const char* loop_faults_error(const LoopFaults& faults);

// The faults as a JSON object (the run's configuration in summary.json), "{}" when none is set.
std::string loop_faults_json(const LoopFaults& faults);

}  // namespace maif::app
