#pragma once
// The report itself, from the finished jobs of a plan (report_store.hpp) and nothing else, so that any
// run, sharded, merged or resumed, that holds the same results writes the same bytes:
//   DIR/csv/*.csv          every curve the figures draw (and the sequence runs' full curves);
//   DIR/figures/*.png|svg  gnuplot figures (plots.hpp), and the predicted-image strips (PNG);
//   DIR/report.md          tables, figures and the claims table;
//   DIR/report.html        the same, one self-contained file (figures inlined as data: URIs), with
//                          the claims table as <table id="claims">.
// Claims (claims()) are judged by code from the numbers with the thresholds the table states; a claim
// whose experiment was not run, or whose test cannot be made on this plant, is "not comparable" with
// the reason.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "report_plan.hpp"

namespace maif::app {

enum class Verdict { held, not_held, not_comparable };
const char* to_string(Verdict v);

struct Claim {
  std::string id;
  std::string claim;    // what the paper says
  std::string numbers;  // what this run measured
  Verdict verdict = Verdict::not_comparable;
  std::string why;      // the test and its threshold, or why it cannot be made
};

// results[i]: the result JSON of plan.jobs[i] (report_jobs.hpp).
std::vector<Claim> judge_claims(const ReportPlan& plan, const std::vector<nlohmann::ordered_json>& results);

// Loads every job of the plan from `dir` (throws std::runtime_error naming the count and the first
// missing job if any is absent or stale) and writes the files above into `dir`.
void render_report(const ReportPlan& plan, const std::filesystem::path& dir);

}  // namespace maif::app
