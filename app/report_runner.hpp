#pragma once
// Runs a report's jobs (report_plan.hpp) into DIR/jobs/ (report_store.hpp), skipping those whose
// valid result is there already, on `workers` processes: each worker is a fork()ed child that takes
// job indices from a shared pipe and reports every finished job on another, so the cores stay busy
// whatever the jobs' lengths, and a plant, camera (OSMesa) or controller never shares a process with
// another worker's. One worker runs in this process. A progress bar with an ETA (weighted by the jobs'
// cost) goes to stderr: redrawn in place on a terminal, one line per 10 % otherwise.
#include <cstddef>
#include <filesystem>
#include <vector>

#include "report_plan.hpp"

namespace maif::app {

struct RunCounts {
  std::size_t ran = 0, reused = 0;
  double wall_time_s = 0.0;
};

// `jobs`: indices into plan.jobs. Throws std::runtime_error (one line) when a job fails; the results
// written before stay and a --resume run continues from them.
RunCounts run_report_jobs(const ReportPlan& plan, const std::filesystem::path& dir, const std::vector<std::size_t>& jobs,
                          int workers, bool progress = true);

}  // namespace maif::app
