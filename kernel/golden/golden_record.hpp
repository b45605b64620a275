#pragma once
// Records a golden file (golden_format.hpp): runs a controller through the C interface in closed loop
// with a seeded stand-in plant (seven decoupled joints: inertia, viscous damping, a constant load in
// place of gravity, seeded sensor noise) and writes every step's inputs and the kernel's outputs.
// The stream also carries deliberate bad samples (a NaN angle, an Inf goal, an overflowing velocity,
// for MAIF a NaN pixel), so that the fault path is part of every trace. MAIF frames are synthetic:
// a bright blob whose place in the image follows joints 1 and 2, a new frame every `frame_period`
// steps. Same options -> same file bytes. Host only (it allocates and uses libm for the frames; the
// stored bits are all a check reads).
#include <cstdint>
#include <cstdio>
#include <string>

#include "golden_format.hpp"
#include "maif/maif.h"

namespace maif::golden {

struct RecordOptions {
  Controller controller = Controller::paif;
  const maif_model* model = nullptr;  // MAIF only
  std::uint32_t steps = 1000;
  std::uint32_t frame_period = 20;    // MAIF: steps between camera frames
  std::uint32_t warm_up = 20;         // MAIF: warm-up iterations at reset
  std::uint64_t seed = 1;
  // MAIF: the parameters to record with instead of the standard ones (the fixture's or the tuned
  // set); the file stores them, so a check replays with them. Used to study settings, never for the
  // committed traces.
  const maif_maif_params* maif_params = nullptr;
};

// The options data/golden/ was recorded with, by file stem: paif, bpc, paif_q16, bpc_q16, maif_fixture32,
// maif_mvae128, maif_q16.
bool standard_options(const std::string& name, RecordOptions& out);

// Writes `path` atomically (a temporary name, renamed when complete). Empty string on success, else
// a one-line reason.
std::string record_file(const std::string& path, const RecordOptions& options);

// The header's first words, as every recorder (float and fixed-point) writes them: the magic, the
// version, the controller, the model hash (64 ASCII hex digits as 16 words, 4 characters each, the
// first in the low byte; nullptr writes zeros, for PAIF and BPC), steps, image size and warm-up.
void write_header_start(WordWriter& out, Controller controller, const char* hash_hex, std::uint32_t steps,
                        std::uint32_t image_size, std::uint32_t warm_up);

// The end of every recorder (float and fixed-point): the trailer and CRC after the steps, then close
// and rename `tmp` to `path`; on any failure `tmp` is removed. Empty string on success, else a reason.
std::string finish_golden_file(WordWriter& out, std::FILE* f, const std::string& tmp, const std::string& path);

}  // namespace maif::golden
