#include "golden_tool.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "golden_check.hpp"
#include "golden_fixed_record.hpp"
#include "golden_maif_fixed.hpp"
#include "golden_maif_fixed_record.hpp"
#include "golden_record.hpp"

namespace maif::golden {

namespace {

int usage(const char* program) {
  std::fprintf(stderr,
               "usage: %s record paif|bpc|paif_q16|bpc_q16|maif_q16|maif_fixture32|maif_mvae128 --out FILE [--steps N]\n"
               "       %s check FILE...\n",
               program, program);
  return 2;
}
}  // namespace

int golden_main(int argc, const char* const* argv, const maif_model* const* models, std::size_t model_count,
                const char* program) {
  if (argc < 2) return usage(program);
  const std::string verb = argv[1];
  if (verb == "check") {
    if (argc < 3) return usage(program);
    std::vector<unsigned char> arena(64u << 20);
    int status = 0;
    for (int i = 2; i < argc; ++i) {
      const CheckResult r = peek_controller(argv[i]) == static_cast<std::uint32_t>(Controller::maif_q16)
                                ? check_maif_q16_file(argv[i])
                                : check_file(argv[i], models, model_count, arena.data(), arena.size());
      std::fprintf(r.ok ? stdout : stderr, "%s: %s %s\n", program, r.ok ? "pass" : "FAIL", r.message);
      if (!r.ok) status = 1;
    }
    return status;
  }
  if (verb == "record") {
    // --steps N: a shorter (or longer) trace of the same controller and seed, e.g. the fuzzer's seeds
    // (tests/fuzz/golden_seeds); the committed data/golden traces use the standard length.
    if ((argc != 5 && argc != 7) || std::strcmp(argv[3], "--out") != 0) return usage(program);
    if (argc == 7 && std::strcmp(argv[5], "--steps") != 0) return usage(program);
    const std::string name = argv[2];
    RecordOptions o;
    if (!standard_options(name, o)) {
      std::fprintf(stderr, "%s: error: no golden trace named '%s'\n", program, name.c_str());
      return 2;
    }
    if (argc == 7) {
      char* end = nullptr;
      const unsigned long steps = std::strtoul(argv[6], &end, 10);
      if (end == argv[6] || *end != '\0' || argv[6][0] == '-' || steps < 1 || steps > 1000000) {
        std::fprintf(stderr, "%s: error: --steps: expected an integer in [1, 1000000], got '%s'\n", program, argv[6]);
        return 2;
      }
      o.steps = static_cast<std::uint32_t>(steps);
    }
    if (o.controller == Controller::maif) {
      const std::string arch = name.substr(std::strlen("maif_"));
      for (std::size_t i = 0; i < model_count && !o.model; ++i) {
        maif_model_info info{};
        maif_maif_model_info_get(models[i], &info);
        if (arch == info.name) o.model = models[i];
      }
      if (!o.model) {
        std::fprintf(stderr, "%s: error: model '%s' is not linked into this build\n", program, arch.c_str());
        return 1;
      }
    }
    const bool fixed = o.controller == Controller::paif_q16 || o.controller == Controller::bpc_q16;
    const std::string error = o.controller == Controller::maif_q16 ? record_maif_q16_file(argv[4], o)
                              : fixed                              ? record_fixed_file(argv[4], o)
                                                                   : record_file(argv[4], o);
    if (!error.empty()) {
      std::fprintf(stderr, "%s: error: %s\n", program, error.c_str());
      return 1;
    }
    std::printf("%s: recorded %s (%u steps) to %s\n", program, name.c_str(), o.steps, argv[4]);
    return 0;
  }
  return usage(program);
}

}  // namespace maif::golden
