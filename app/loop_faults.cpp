#include "loop_faults.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace maif::app {
namespace {
bool valid_time(double t) { return std::isfinite(t) && t >= 0.0; }
}  // namespace

const char* loop_faults_error(const LoopFaults& f) {
  if (f.joint_dropout && (!valid_time(f.joint_dropout->start_s) || f.joint_dropout->periods < 1))
    return "joint dropout needs a start time >= 0 s and >= 1 period";
  if (f.missed_periods && (!valid_time(f.missed_periods->start_s) || f.missed_periods->periods < 1))
    return "missed periods need a start time >= 0 s and >= 1 period";
  if (f.camera_freeze_s && !valid_time(*f.camera_freeze_s)) return "the camera freeze time must be >= 0 s";
  if (!(std::isfinite(f.frame_delay_s) && f.frame_delay_s >= 0.0 && f.frame_delay_s <= 1.0))
    return "the frame delay must be in [0, 1] s";
  if (f.torque_saturation) {
    const TorqueSaturation& s = *f.torque_saturation;
    if (!valid_time(s.start_s) || !valid_time(s.duration_s) || s.duration_s == 0.0)
      return "torque saturation needs a start time >= 0 s and a duration > 0 s";
    if (!(std::isfinite(s.scale) && s.scale >= 0.0 && s.scale <= 1.0)) return "the torque saturation scale must be in [0, 1]";
  }
  if (f.payload) {
    if (!valid_time(f.payload->start_s)) return "the payload needs a start time >= 0 s";
    // 20 kg: past the Panda's 3 kg rating by far, still a finite load the plant can carry.
    if (!(std::isfinite(f.payload->mass_kg) && f.payload->mass_kg > 0.0 && f.payload->mass_kg <= 20.0))
      return "the payload mass must be in (0, 20] kg";
  }
  return nullptr;
}

std::string loop_faults_json(const LoopFaults& f) {
  nlohmann::json j = nlohmann::json::object();
  if (f.joint_dropout) j["joint_dropout"] = {{"start_s", f.joint_dropout->start_s}, {"periods", f.joint_dropout->periods}};
  if (f.missed_periods)
    j["missed_periods"] = {{"start_s", f.missed_periods->start_s}, {"periods", f.missed_periods->periods}};
  if (f.camera_freeze_s) j["camera_freeze_s"] = *f.camera_freeze_s;
  if (f.frame_delay_s > 0.0) j["frame_delay_s"] = f.frame_delay_s;
  if (f.torque_saturation)
    j["torque_saturation"] = {{"start_s", f.torque_saturation->start_s},
                              {"duration_s", f.torque_saturation->duration_s},
                              {"scale", f.torque_saturation->scale}};
  if (f.payload) j["payload"] = {{"start_s", f.payload->start_s}, {"mass_kg", f.payload->mass_kg}};
  return j.dump();
}

}  // namespace maif::app
