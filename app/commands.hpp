#pragma once
// Each `maif` subcommand registers itself on the top-level CLI11 app. Subcommand callbacks throw
// std::exception with a one-line message on bad input; main() prints it and exits non-zero.
#include <CLI/CLI.hpp>

namespace maif::app {

void add_sim_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_babble_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_mvae_eval_command(CLI::App& app);
void add_golden_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_dataset_stats_command(CLI::App& app);

}  // namespace maif::app
