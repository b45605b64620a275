#pragma once
// Records a MAIF-Q16 golden file (golden_maif_fixed.hpp): Maif<Q15_16, fixture32_q16> in closed loop
// with the recorders' stand-in plant (golden_plant.hpp), seeded sensor noise, the synthetic frames of
// the float MAIF traces converted to Q15.16 (a new frame every frame_period steps, a goal image from
// the first step), the visual term every second step, and the bad samples of every trace: an angle
// that is the overflow marker, a goal beyond Q15.16's range, a representable velocity whose square
// overflows the law, and a frame with a marker pixel. z0 comes from the model's float encoders (host).
// Same options -> same bytes. Host only.
#include <string>

#include "golden_record.hpp"

namespace maif::golden {

// options.controller is Controller::maif_q16 (options.model is not used: the model is compiled in).
// Empty string on success, else a one-line reason.
std::string record_maif_q16_file(const std::string& path, const RecordOptions& options);

}  // namespace maif::golden
