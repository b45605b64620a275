// maif golden record NAME --out FILE | check FILE...: the golden traces (data/golden/README.md), the
// same command line as the maif-golden tool (kernel/golden/golden_tool.hpp), with the models this
// build links: the fixture and, when it exists, the shipped mvae128. The exit status is the tool's
// (0 pass, 1 a file failed, 2 usage); CLI11 only collects the arguments.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <string>
#include <vector>

#include "commands.hpp"
#include "golden_tool.hpp"
#include "maif/model/fixture32.h"
#ifdef MAIF_APP_HAS_MVAE128
#include "maif/model/mvae128.h"
#endif

namespace maif::app {

void add_golden_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("golden", "record or check golden traces (record NAME --out FILE | check FILE...)");
  sub->prefix_command();
  sub->callback([sub]() {
    std::vector<std::string> args = sub->remaining();
    std::vector<const char*> argv{"golden"};
    for (const std::string& a : args) argv.push_back(a.c_str());
    const maif_model* models[] = {
        &maif_model_fixture32,
#ifdef MAIF_APP_HAS_MVAE128
        &maif_model_mvae128,
#endif
    };
    const int status = maif::golden::golden_main(static_cast<int>(argv.size()), argv.data(), models,
                                                 sizeof models / sizeof models[0], "maif golden");
    std::exit(status);
  });
}

}  // namespace maif::app
