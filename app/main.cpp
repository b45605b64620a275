// maif: the command line of the Multimodal VAE Active Inference Controller reference implementation.
#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"maif: multimodal VAE active-inference torque control of a simulated Franka Emika Panda"};
  app.require_subcommand(1);
  maif::app::add_sim_command(app);
  maif::app::add_render_command(app);
  maif::app::add_babble_command(app);
  maif::app::add_train_command(app);
  maif::app::add_mvae_eval_command(app);
  maif::app::add_golden_command(app);
  maif::app::add_report_command(app);
  maif::app::add_dataset_stats_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "maif: error: %s (see --help)\n", e.what());
    return e.get_exit_code() != 0 ? e.get_exit_code() : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maif: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
