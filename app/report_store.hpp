#pragma once
// Where `maif report` keeps its work, and what makes a result reusable:
//   DIR/manifest.json   the plan's identity (report_plan.hpp: version, --quick, --goals, experiments),
//                       the compiled-in model's SHA-256 and the shard "K/N" this directory ran;
//   DIR/jobs/<key>.json one finished job each (report_jobs.hpp), written atomically (atomic_file.hpp):
//                       a killed run leaves finished jobs complete and no half file under a job's name;
//   DIR/run_log.json    wall times of the last run (the one file that differs between runs; the report
//                       itself never shows them).
// A job's fingerprint hashes its spec, the model hash and the report version: a result file is reused
// (--resume, merge) only when its fingerprint matches the plan's.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "report_plan.hpp"

namespace maif::app {

std::string model_hash();  // the compiled-in model's weights SHA-256, or "none"
std::string job_fingerprint(const JobSpec& spec, const std::string& model);

std::filesystem::path job_path(const std::filesystem::path& dir, const JobSpec& spec);

// The result file of `spec` in `dir` if it is there, parses and carries the expected key and
// fingerprint; std::nullopt otherwise.
std::optional<nlohmann::ordered_json> load_job(const std::filesystem::path& dir, const JobSpec& spec,
                                               const std::string& fingerprint);

nlohmann::ordered_json make_manifest(const ReportPlan& plan, const std::string& model, const Shard& shard);
// Throws std::runtime_error "<dir>: ..." when dir has no readable manifest.
nlohmann::ordered_json read_manifest(const std::filesystem::path& dir);

// Creates DIR (and DIR/jobs) and checks that a file can be written there; throws std::runtime_error
// with a one-line message otherwise.
void prepare_output_dir(const std::filesystem::path& dir);

}  // namespace maif::app
