// `maif report`: every experiment of the paper in one command (report_plan.hpp), run on --jobs worker
// processes (report_runner.hpp), optionally one --shard of it, resumable, and `maif report merge` to join
// shards; the report (report_render.hpp) is written once every job of the plan has its result.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "maif/atomic_file.hpp"
#include "report_plan.hpp"
#include "report_render.hpp"
#include "report_runner.hpp"
#include "report_store.hpp"

namespace maif::app {
namespace {
namespace fs = std::filesystem;

struct ReportFlags {
  std::string out;
  bool quick = false;
  int goals = ReportConfig{}.goals;
  int jobs = 1;
  std::string shard = "0/1";
  bool resume = false;
  std::string only;
  bool progress = true;
  // merge
  std::string merge_out;
  std::vector<std::string> merge_dirs;
};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

void write_manifest(const fs::path& dir, const nlohmann::ordered_json& manifest) {
  write_file_atomically(dir / "manifest.json", manifest.dump(2) + "\n", FileSync::rename_only);
}

void print_claims_summary(const fs::path& dir) {
  std::printf("  wrote %s and %s\n", (dir / "report.md").c_str(), (dir / "report.html").c_str());
}

void run_report(const ReportFlags& f) {
  if (f.out.empty()) throw std::invalid_argument("report: --out DIR is required");
  ReportConfig config;
  config.quick = f.quick;
  config.goals = f.goals;
  config.only = split_list(f.only);
  const ReportPlan plan = plan_report(config);
  const Shard shard = parse_shard(f.shard);
  const fs::path dir = f.out;
  prepare_output_dir(dir);
  const std::string model = model_hash();
  const nlohmann::ordered_json manifest = make_manifest(plan, model, shard);
  if (fs::exists(dir / "manifest.json")) {
    if (!f.resume)
      throw std::runtime_error("--out: '" + dir.string() + "' holds a report already (--resume continues it)");
    const nlohmann::ordered_json old = read_manifest(dir);
    if (old != manifest)
      throw std::runtime_error("--resume: '" + dir.string() + "' was made with another configuration, version, model "
                               "or shard (see its manifest.json)");
  }
  write_manifest(dir, manifest);
  // llvmpipe starts rasteriser threads per camera context; the worker processes already use every core
  // (as in `maif babble`). The frames' bytes do not depend on it.
  setenv("LP_NUM_THREADS", "0", 0);
  const std::vector<std::size_t> jobs = shard_jobs(plan, shard);
  std::printf("maif report: %zu jobs%s, %d worker(s), model %s\n", jobs.size(),
              shard.count > 1 ? (" (shard " + f.shard + " of " + std::to_string(plan.jobs.size()) + ")").c_str() : "",
              f.jobs, model.substr(0, 12).c_str());
  std::fflush(stdout);
  const RunCounts counts = run_report_jobs(plan, dir, jobs, f.jobs, f.progress);
  nlohmann::ordered_json log;
  log["jobs_ran"] = counts.ran;
  log["jobs_reused"] = counts.reused;
  log["wall_time_s"] = counts.wall_time_s;
  log["workers"] = f.jobs;
  write_file_atomically(dir / "run_log.json", log.dump(2) + "\n", FileSync::rename_only);
  std::printf("  ran %zu, reused %zu finished job(s) in %.1f s\n", counts.ran, counts.reused, counts.wall_time_s);
  if (shard.count > 1) {
    std::printf("  shard %s done; join the shards with `maif report merge --out DIR SHARD_DIR...`\n", f.shard.c_str());
    return;
  }
  render_report(plan, dir);
  print_claims_summary(dir);
}

void run_merge(const ReportFlags& f) {
  if (f.merge_dirs.empty()) throw std::invalid_argument("report merge: give the shard directories");
  const fs::path out = f.merge_out.empty() ? fs::path(f.merge_dirs.front()) : fs::path(f.merge_out);
  const std::string model = model_hash();
  std::vector<nlohmann::ordered_json> manifests;
  for (const auto& d : f.merge_dirs) manifests.push_back(read_manifest(d));
  const auto& first = manifests.front();
  int count = 0;
  std::set<int> seen;
  for (std::size_t i = 0; i < manifests.size(); ++i) {
    const auto& m = manifests[i];
    const std::string& name = f.merge_dirs[i];
    if (m["report"]["report_version"] != first["report"]["report_version"] ||
        m["report"]["report_version"] != kReportVersion)
      throw std::runtime_error("report merge: " + name + " is of report version " + m["report"]["report_version"].dump() +
                               ", this maif writes version " + std::to_string(kReportVersion));
    if (m["model_sha256"] != model)
      throw std::runtime_error("report merge: " + name + " was computed with model " +
                               m["model_sha256"].get<std::string>().substr(0, 12) + ", this maif has " + model.substr(0, 12));
    if (m["report"] != first["report"])
      throw std::runtime_error("report merge: " + name + " has another configuration than " + f.merge_dirs.front() +
                               " (--quick, --goals or --only differ)");
    const Shard s = parse_shard(m["shard"].get<std::string>());
    if (i == 0) count = s.count;
    if (s.count != count)
      throw std::runtime_error("report merge: " + name + " is shard " + m["shard"].get<std::string>() + ", not of " +
                               std::to_string(count) + " shards");
    if (!seen.insert(s.index).second)
      throw std::runtime_error("report merge: shard " + m["shard"].get<std::string>() + " given twice");
  }
  if (static_cast<int>(seen.size()) != count)
    throw std::runtime_error("report merge: " + std::to_string(count - static_cast<int>(seen.size())) + " of " +
                             std::to_string(count) + " shards missing");
  ReportConfig config;
  config.quick = first["report"]["quick"].get<bool>();
  config.goals = first["report"]["goals"].get<int>();
  for (const auto& e : first["report"]["experiments"]) config.only.push_back(e.get<std::string>());
  const ReportPlan plan = plan_report(config);
  if (plan.identity() != first["report"]) throw std::runtime_error("report merge: the shards' plan does not match this maif's");
  prepare_output_dir(out);
  for (std::size_t i = 0; i < manifests.size(); ++i) {
    const Shard s = parse_shard(manifests[i]["shard"].get<std::string>());
    const fs::path dir = f.merge_dirs[i];
    for (std::size_t j : shard_jobs(plan, s)) {
      const JobSpec& spec = plan.jobs[j];
      if (!load_job(dir, spec, job_fingerprint(spec, model)))
        throw std::runtime_error("report merge: " + dir.string() + " has no valid result for job " + spec.key +
                                 " (run its shard again with --resume)");
      if (fs::weakly_canonical(dir) != fs::weakly_canonical(out))
        fs::copy_file(job_path(dir, spec), job_path(out, spec), fs::copy_options::overwrite_existing);
    }
  }
  write_manifest(out, make_manifest(plan, model, Shard{0, 1}));
  render_report(plan, out);
  std::printf("maif report merge: %zu shard(s), %zu jobs\n", manifests.size(), plan.jobs.size());
  print_claims_summary(out);
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto f = std::make_shared<ReportFlags>();
  CLI::App* report = app.add_subcommand(
      "report", "Run every experiment of the paper and write report.md, report.html, figures and CSVs");
  report->add_option("--out", f->out, "Output directory (its jobs/ holds one result file per episode)");
  report->add_flag("--quick", f->quick, "Short goals (0.5 s) and 2 random goals: a check of the machinery");
  report->add_option("--goals", f->goals, "Random goals per controller and noise level")->capture_default_str();
  report->add_option("--jobs", f->jobs, "Worker processes running episodes in parallel")->capture_default_str();
  report->add_option("--shard", f->shard, "Run slice K of N (K/N, 0-based); join with `maif report merge`")
      ->capture_default_str();
  report->add_flag("--resume", f->resume, "Continue a run in --out: finished episodes are not recomputed");
  std::string names;
  for (const auto& n : experiment_names()) names += (names.empty() ? "" : ", ") + n;
  report->add_option("--only", f->only, "Comma-separated experiments to run (" + names + "); default: all");
  report->add_flag("!--no-progress", f->progress, "No progress bar on stderr");
  CLI::App* merge = report->add_subcommand("merge", "Join shard directories into one report");
  merge->add_option("--out", f->merge_out, "Output directory (default: the first shard directory)");
  merge->add_option("dirs", f->merge_dirs, "Shard directories (every shard K/N once)")->required();
  merge->callback([f] { run_merge(*f); });
  report->callback([f, report] {
    if (report->got_subcommand("merge")) return;
    run_report(*f);
  });
}

}  // namespace maif::app
