// maif dataset-stats --data DIR [--json OUT]: how much a babbling dataset moves between consecutive
// samples and how it covers each joint (maif/nets/dataset_motion.hpp). Reads q.npy only.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "maif/atomic_file.hpp"
#include "maif/nets/dataset_motion.hpp"

namespace maif::app {

namespace {
struct StatsOptions {
  std::string data, json;
};

void run_stats(const StatsOptions& o) {
  const maif::nets::DatasetMotion m = maif::nets::dataset_motion(maif::nets::read_joint_angles(o.data));
  std::printf("maif dataset-stats: %zu samples of %s\n", m.samples, o.data.c_str());
  std::printf("  step between consecutive samples (rad, 7 joints): p10 %.4f  p50 %.4f  p90 %.4f\n", m.step_p10,
              m.step_p50, m.step_p90);
  std::printf("  samples within 0.005 rad of the previous one (at rest): %.1f %%; within 0.02 rad: %.1f %%\n",
              100 * m.share_below_0005, 100 * m.share_below_002);
  std::printf("  joint        p2      p50      p98  (rad)\n");
  for (std::size_t j = 0; j < 7; ++j)
    std::printf("  q%zu     %7.3f  %7.3f  %7.3f\n", j + 1, m.q_p2[j], m.q_p50[j], m.q_p98[j]);
  if (o.json.empty()) return;
  nlohmann::ordered_json j;
  j["data"] = o.data;
  j["samples"] = m.samples;
  j["step_rad"] = {{"p10", m.step_p10}, {"p50", m.step_p50}, {"p90", m.step_p90}};
  j["share_step_below_0.005_rad"] = m.share_below_0005;
  j["share_step_below_0.02_rad"] = m.share_below_002;
  j["q_p2"] = m.q_p2;
  j["q_p50"] = m.q_p50;
  j["q_p98"] = m.q_p98;
  maif::write_file_atomically(o.json, j.dump(2) + '\n');
}
}  // namespace

void add_dataset_stats_command(CLI::App& app) {
  auto o = std::make_shared<StatsOptions>();
  CLI::App* c = app.add_subcommand("dataset-stats",
                                   "How much a babbling dataset moves between samples and how it covers each joint");
  c->add_option("--data", o->data, "dataset directory written by `maif babble` (only q.npy is read)")->required();
  c->add_option("--json", o->json, "also write the figures as JSON");
  c->callback([o] { run_stats(*o); });
}

}  // namespace maif::app
