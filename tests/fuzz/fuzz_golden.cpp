// libFuzzer target: golden-trace files (kernel/golden/golden_check.cpp, golden_fixed_check.cpp and
// golden_maif_fixed_check.cpp: the header, the parameters, the model hash, the step records, the
// trailer and CRC), replayed with the fixture32 model (float and int16) linked (the shipped model's traces name a model this target does not have, which
// must be refused as such). Promises of the reader: a file is accepted only when every step's outputs
// match the replay; a refusal is one line; a file accepted bit for bit is also accepted within a
// tolerance (the host fast path's comparison).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_check.hpp"
#include "golden_check.hpp"
#include "golden_maif_fixed.hpp"
#include "maif/model/fixture32.h"

namespace {

const std::string& scratch_path() {
  static const std::string path = "/tmp/maif_fuzz_golden_" + std::to_string(::getpid()) + ".golden";
  return path;
}

bool one_line(const maif::golden::CheckResult& r) {
  const std::size_t n = ::strnlen(r.message, sizeof r.message);
  return n > 0 && n < sizeof r.message && std::memchr(r.message, '\n', n) == nullptr;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(scratch_path().c_str(), "wb");
  FUZZ_REQUIRE(f != nullptr);
  FUZZ_REQUIRE(size == 0 || std::fwrite(data, 1, size, f) == size);
  FUZZ_REQUIRE(std::fclose(f) == 0);

  // The fixed-point MAIF's traces have their own reader (which maif-golden check picks by this word).
  if (maif::golden::peek_controller(scratch_path().c_str()) ==
      static_cast<std::uint32_t>(maif::golden::Controller::maif_q16)) {
    const maif::golden::CheckResult r = maif::golden::check_maif_q16_file(scratch_path().c_str());
    FUZZ_REQUIRE(one_line(r));
    FUZZ_REQUIRE(!r.ok || r.steps > 0);
    return 0;
  }
  static std::vector<unsigned char> arena(16u << 20);
  const maif_model* models[] = {&maif_model_fixture32};
  const maif::golden::CheckResult exact =
      maif::golden::check_file(scratch_path().c_str(), models, 1, arena.data(), arena.size());
  FUZZ_REQUIRE(one_line(exact));
  if (exact.ok) {
    FUZZ_REQUIRE(exact.steps > 0);
    const maif::golden::CheckResult close =
        maif::golden::check_file(scratch_path().c_str(), models, 1, arena.data(), arena.size(), 1e-4f);
    FUZZ_REQUIRE(close.ok && close.steps == exact.steps);
  }
  return 0;
}
