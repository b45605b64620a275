// libFuzzer target: the `maif` command line's value parsers (app/cli_parsing.cpp). Byte 0 picks the
// parser and its expected count, the rest is the flag's text. Whatever is accepted must be finite, of
// the promised count and above the promised bound; everything else is an std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "cli_parsing.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int selector = data[0];
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (selector % 3) {
      case 0: {
        const int expected = (selector / 3) % 9 - 1;  // -1 (any count) .. 7
        const Eigen::VectorXd v = maif::app::parse_vector("--fuzz", text, expected);
        FUZZ_REQUIRE(v.size() >= 1 && v.allFinite());
        if (expected >= 0) FUZZ_REQUIRE(v.size() == expected);
        break;
      }
      case 1: {
        const int dof = (selector / 3) % 8 + 1;
        const double lower = (selector / 24) % 2 ? 0.0 : -1.0;
        const Eigen::VectorXd v = maif::app::parse_per_joint("--fuzz", text, dof, lower);
        FUZZ_REQUIRE(v.size() == dof && v.allFinite() && (v.array() >= lower).all());
        break;
      }
      default: {
        const bool on = maif::app::parse_on_off("--fuzz", text);
        FUZZ_REQUIRE(text == (on ? "on" : "off"));
      }
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
