#pragma once
// Records a fixed-point golden file (golden_fixed.hpp): the Q15.16 PAIF or BPC in closed loop with
// the recorders' stand-in plant (golden_plant.hpp), seeded sensor noise, and the bad samples of every
// trace: an angle that is the overflow marker (as NaN in float), a goal beyond Q15.16's range, and a
// representable velocity whose square overflows the law. Same options -> same bytes. Host only.
#include <string>

#include "golden_record.hpp"

namespace maif::golden {

// options.controller is Controller::paif_q16 or Controller::bpc_q16. Empty string on success.
std::string record_fixed_file(const std::string& path, const RecordOptions& options);

}  // namespace maif::golden
