#include "report_store.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "maif/atomic_file.hpp"
#include "maif_runtime.hpp"

namespace maif::app {
namespace fs = std::filesystem;

std::string model_hash() {
  const MaifModelInfo m = MaifRuntime::model();
  return m.available ? m.weights_sha256 : "none";
}

std::string job_fingerprint(const JobSpec& spec, const std::string& model) {
  // FNV-1a, 64 bit: an identity check against stale or foreign files, not a security measure.
  const std::string text = to_json(spec).dump() + "|" + model + "|" + std::to_string(kReportVersion);
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

fs::path job_path(const fs::path& dir, const JobSpec& spec) { return dir / "jobs" / (spec.key + ".json"); }

std::optional<nlohmann::ordered_json> load_job(const fs::path& dir, const JobSpec& spec, const std::string& fingerprint) {
  std::ifstream in(job_path(dir, spec), std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("key", "") != spec.key || j.value("fingerprint", "") != fingerprint ||
      !j.contains("metrics") || !j.contains("curves"))
    return std::nullopt;
  return j;
}

nlohmann::ordered_json make_manifest(const ReportPlan& plan, const std::string& model, const Shard& shard) {
  nlohmann::ordered_json j;
  j["report"] = plan.identity();
  j["model_sha256"] = model;
  j["shard"] = std::to_string(shard.index) + "/" + std::to_string(shard.count);
  return j;
}

nlohmann::ordered_json read_manifest(const fs::path& dir) {
  std::ifstream in(dir / "manifest.json", std::ios::binary);
  if (!in) throw std::runtime_error(dir.string() + ": no manifest.json (not a `maif report` directory)");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("report") || !j.contains("model_sha256") || !j.contains("shard"))
    throw std::runtime_error(dir.string() + ": manifest.json is not a report manifest");
  return j;
}

void prepare_output_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir / "jobs", ec);
  if (ec) throw std::runtime_error("--out: cannot create '" + dir.string() + "': " + ec.message());
  try {
    write_file_atomically(dir / ".write_check", std::string_view("ok\n"), FileSync::rename_only);
  } catch (const std::exception&) {
    throw std::runtime_error("--out: cannot write in '" + dir.string() + "'");
  }
  fs::remove(dir / ".write_check", ec);
}

}  // namespace maif::app
