#pragma once
// The golden-trace command line, shared by `maif-golden` and `maif golden`:
//   record NAME --out FILE     NAME: paif, bpc, maif_fixture32, maif_mvae128 (golden_record.hpp)
//   check FILE...              replays each file, bit for bit; one line per file
// Exit status 0 when every file passes, 1 when one fails or cannot be read, 2 on a usage error.
#include <cstddef>

#include "maif/maif.h"

namespace maif::golden {

int golden_main(int argc, const char* const* argv, const maif_model* const* models, std::size_t model_count,
                const char* program);

}  // namespace maif::golden
