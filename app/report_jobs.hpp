#pragma once
// One job of `maif report` (report_plan.hpp): builds the plant, the camera and the controller the spec
// describes, runs the episode through the closed loop (closed_loop.hpp) and returns its result as
// JSON, the content of the job's result file:
//   {"key", "fingerprint", "metrics": reach_metrics.hpp's to_json, "nan_steps", "faults",
//    "max_abs_motor_tau_nm", "curves": {"sample_s": 0.01, "columns": [...], "rows": [[...], ...]},
//    "strip": [{"t_s", "width", "height", "camera", "predicted"}...]}   (full_record jobs only)
// Curves are sampled every kCurveSampleS of simulated time (the first sample at t = kCurveSampleS),
// each value rounded to 6 significant digits: t, ee_err (m); with full_record also qerr1..7 = q_d - q
// (imagined runs: q_d - mu), tau1..7 (N m), for controllers with a belief bge1..7 = q_d - mu and
// pe1..7 = mu - q and F, for MAIF img_err (the image reconstruction error; imagined: the goal-image
// error). The strip holds, at the last sample of every goal, the latest camera frame and MAIF's
// predicted image as 8-bit grey levels, base64. Nothing in a result depends on wall time.
#include <nlohmann/json.hpp>
#include <string>

#include "report_plan.hpp"

namespace maif::app {

inline constexpr double kCurveSampleS = 0.01;

// Throws std::runtime_error / std::invalid_argument with a one-line message (e.g. MAIF requested but
// no model compiled in).
nlohmann::ordered_json run_job(const JobSpec& spec, const std::string& fingerprint);

std::string base64_encode(const unsigned char* data, std::size_t size);
std::string base64_decode(const std::string& text);  // throws std::invalid_argument on bad input

}  // namespace maif::app
