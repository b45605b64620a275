// `maif report`'s plan, shards, fingerprints and the claims' verdicts on made-up results (no simulation).
#include <doctest/doctest.h>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

#include "report_jobs.hpp"
#include "report_plan.hpp"
#include "report_render.hpp"
#include "report_store.hpp"

using namespace maif::app;
using json = nlohmann::ordered_json;

TEST_CASE("--shard K/N: well-formed slices only") {
  CHECK(parse_shard("0/1").count == 1);
  CHECK(parse_shard("3/4").index == 3);
  for (const char* bad : {"4/4", "1/0", "a/b", "1", "/3", "2/", "-1/2", "1/2/3", "", " 1/2", "0x1/2"}) {
    CAPTURE(bad);
    try {
      parse_shard(bad);
      FAIL("accepted");
    } catch (const std::invalid_argument& e) {
      CHECK(std::string(e.what()).find("--shard") == 0);
    }
  }
}

TEST_CASE("the plan: unique sorted jobs, shared runs, shards that partition it") {
  ReportConfig config;
  config.quick = true;
  const ReportPlan plan = plan_report(config);
  CHECK(plan.experiments.size() == experiment_names().size());
  CHECK(plan.config.goals == 2);
  std::set<std::string> keys;
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    keys.insert(plan.jobs[i].key);
    if (i) CHECK(plan.jobs[i - 1].key < plan.jobs[i].key);
  }
  CHECK(keys.size() == plan.jobs.size());
  // The sequence's MAIF run is the vision experiment's MAIF run: one job.
  CHECK(plan.experiments[0].variants[0][0].jobs == plan.experiments[1].variants[0][0].jobs);
  // Random: 3 noise levels, 13 controller variants x 2 goals.
  const Experiment& random = plan.experiments[3];
  CHECK(random.name == "random");
  CHECK(random.groups == std::vector<std::string>{"ideal", "noise0.5", "noise0.01"});
  std::size_t random_jobs = 0;
  for (const auto& g : random.variants)
    for (const auto& v : g) random_jobs += v.jobs.size();
  CHECK(random_jobs == 13 * 2);
  // The paper's noise level is in the plan, as variance 0.5.
  CHECK(plan.jobs[random.variants[1][0].jobs[0]].noise_q == doctest::Approx(0.5));

  for (int n : {1, 2, 3, 7}) {
    std::vector<int> hits(plan.jobs.size(), 0);
    for (int k = 0; k < n; ++k)
      for (std::size_t j : shard_jobs(plan, Shard{k, n})) ++hits[j];
    CHECK(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; }));
  }
}

TEST_CASE("random goals: --goals N is a prefix of a larger run, so a moderate run matches the full one") {
  ReportConfig small{false, 5, {"random"}}, large{false, 12, {"random"}};
  const ReportPlan a = plan_report(small), b = plan_report(large);
  const auto& va = a.experiments[0].variants[0][0], &vb = b.experiments[0].variants[0][0];
  for (std::size_t g = 0; g < va.jobs.size(); ++g)
    CHECK(to_json(a.jobs[va.jobs[g]]) == to_json(b.jobs[vb.jobs[g]]));
}

TEST_CASE("unknown experiments and goal counts are refused with one line") {
  try {
    plan_report(ReportConfig{false, 10, {"sequence", "marsgravity"}});
    FAIL("accepted");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("unknown experiment 'marsgravity'") != std::string::npos);
  }
  CHECK_THROWS_AS(plan_report(ReportConfig{false, 0, {}}), std::invalid_argument);
}

TEST_CASE("a job's fingerprint follows its spec and the model") {
  const ReportPlan plan = plan_report(ReportConfig{true, 1000, {"bias"}});
  JobSpec s = plan.jobs[0];
  const std::string f = job_fingerprint(s, "abc");
  CHECK(f.size() == 16);
  CHECK(job_fingerprint(s, "abd") != f);
  s.q_bias[0] = 0.1000001;
  CHECK(job_fingerprint(s, "abc") != f);
}

TEST_CASE("base64 round trip") {
  for (const std::string& text : std::vector<std::string>{"", "a", "ab", "abc", "abcd", std::string("\0\xff\x10", 3)}) {
    const std::string e = base64_encode(reinterpret_cast<const unsigned char*>(text.data()), text.size());
    CHECK(e.size() % 4 == 0);
    CHECK(base64_decode(e) == text);
  }
  CHECK(base64_encode(reinterpret_cast<const unsigned char*>("Man"), 3) == "TWFu");
  CHECK_THROWS_AS(base64_decode("TW$u"), std::invalid_argument);
}

namespace {
// A sequence result with these final EE errors (m), settle times and a flat EE error curve.
json fake_sequence(const std::vector<double>& finals, double settle, double rmse, double overshoot = 0.0) {
  json goals = json::array();
  for (std::size_t g = 0; g < finals.size(); ++g)
    goals.push_back({{"start_s", 4.0 * static_cast<double>(g)}, {"end_s", 4.0 * static_cast<double>(g + 1)},
                     {"ee_error_final_m", finals[g]}, {"q_error_final_rad", 0.0},
                     {"settle_time_s", settle > 0 ? json(settle) : json(nullptr)}, {"overshoot_m", overshoot}});
  json rows = json::array();
  for (int k = 1; k <= 10; ++k) rows.push_back({0.01 * k, rmse});
  return {{"key", "x"}, {"metrics", {{"goals", goals}, {"ee_rmse_m", rmse}, {"max_abs_tau_nm", 10.0}}},
          {"curves", {{"sample_s", 0.01}, {"columns", {"t", "ee_err"}}, {"rows", rows}}}, {"strip", json::array()}};
}

// Results for a one-experiment plan: each variant's five goals end `final_m(variant id)` off, and that
// is also its RMSE.
template <class FinalOf>
std::vector<json> results_by_variant(const ReportPlan& plan, FinalOf final_m) {
  std::vector<json> r(plan.jobs.size());
  for (const auto& v : plan.experiments[0].variants[0]) {
    const double e = final_m(v.id);
    r[v.jobs[0]] = fake_sequence(std::vector<double>(5, e), 2.0, e);
  }
  return r;
}

const Claim& find(const std::vector<Claim>& claims, const std::string& id) {
  for (const auto& c : claims)
    if (c.id == id) return c;
  FAIL("no claim " << id);
  return claims.front();
}
}  // namespace

TEST_CASE("claims are judged from the numbers: the encoder-bias claim's 3x threshold") {
  const ReportPlan plan = plan_report(ReportConfig{true, 1000, {"bias"}});
  auto results_with = [&](double camera, double occluded, double paif) {
    return results_by_variant(plan, [&](const std::string& id) {
      return id == "maif" ? camera : id == "maif_occluded" ? occluded : paif;
    });
  };
  CHECK(find(judge_claims(plan, results_with(0.01, 0.031, 0.05)), "bias-3x").verdict == Verdict::held);
  CHECK(find(judge_claims(plan, results_with(0.011, 0.031, 0.05)), "bias-3x").verdict == Verdict::not_held);
  // Experiments not in the plan: not comparable, and the table says why.
  const std::vector<Claim> claims = judge_claims(plan, results_with(0.01, 0.03, 0.05));
  const Claim& jupiter = find(claims, "jupiter-faster");
  CHECK(jupiter.verdict == Verdict::not_comparable);
  CHECK(jupiter.why.find("not run") != std::string::npos);
}

TEST_CASE("the camera-matters claim: occluded MAIF's mean final error at least 1.2x the camera's") {
  const ReportPlan plan = plan_report(ReportConfig{true, 1000, {"vision"}});
  auto results_with = [&](double camera, double occluded) {
    return results_by_variant(plan, [&](const std::string& id) {
      return id == "maif" ? camera : id == "maif_occluded" ? occluded : 0.02;
    });
  };
  CHECK(find(judge_claims(plan, results_with(0.0014, 0.0025)), "vision-final").verdict == Verdict::held);
  CHECK(find(judge_claims(plan, results_with(0.0014, 0.0016)), "vision-final").verdict == Verdict::not_held);
  CHECK(find(judge_claims(plan, results_with(0.0025, 0.0014)), "vision-final").verdict == Verdict::not_held);
}

TEST_CASE("compliance at the paper's values is not comparable when the spring changes nothing") {
  const ReportPlan plan = plan_report(ReportConfig{true, 1000, {"compliance"}});
  const Experiment& e = plan.experiments[0];
  auto fill = [&](double variant_maif_overshoot) {
    std::vector<json> r(plan.jobs.size());
    for (std::size_t g = 0; g < e.variants.size(); ++g)
      for (const auto& v : e.variants[g]) {
        const bool maif = v.id == "maif";
        const double overshoot = g == 2 && maif ? variant_maif_overshoot : 0.02;
        r[v.jobs[0]] = fake_sequence(std::vector<double>(5, 0.002), maif ? 2.0 : 3.0, 0.2, overshoot);
      }
    return r;
  };
  const auto claims = judge_claims(plan, fill(0.01));
  CHECK(find(claims, "compliance-paper").verdict == Verdict::not_comparable);
  CHECK(find(claims, "compliance-variant").verdict == Verdict::held);
  CHECK(find(judge_claims(plan, fill(0.03)), "compliance-variant").verdict == Verdict::not_held);
}

TEST_CASE("random goals: occluded MAIF runs on MAIF's first 100 goals, and the camera claim compares those") {
  const ReportPlan plan = plan_report(ReportConfig{true, 150, {"random"}});
  const Experiment& random = plan.experiments[0];
  REQUIRE(random.groups[1] == "noise0.5");
  const Variant* maif = nullptr;
  const Variant* occluded = nullptr;
  for (const auto& v : random.variants[1]) {
    if (v.id == "maif") maif = &v;
    if (v.id == "maif_occluded") occluded = &v;
  }
  REQUIRE(maif);
  REQUIRE(occluded);
  CHECK(maif->jobs.size() == 150);
  REQUIRE(occluded->jobs.size() == 100);
  for (std::size_t g = 0; g < occluded->jobs.size(); ++g) {
    const JobSpec &m = plan.jobs[maif->jobs[g]], &o = plan.jobs[occluded->jobs[g]];
    CHECK(to_json(m)["episode"] == to_json(o)["episode"]);
    CHECK(m.seed == o.seed);  // the same joint noise
    CHECK(o.occluded);
  }
  // MAIF's first 100 goals beat occluded MAIF, its last 50 are far worse: over all 150 MAIF would lose.
  std::vector<json> results(plan.jobs.size());
  for (const auto& group : random.variants)
    for (const auto& v : group)
      for (std::size_t g = 0; g < v.jobs.size(); ++g) {
        const double e = v.id == "maif" ? (g < 100 ? 0.10 : 1.0) : v.id == "maif_occluded" ? 0.12 : 0.2;
        results[v.jobs[g]] = fake_sequence({e}, 0.2, e);
      }
  const std::vector<Claim> claims = judge_claims(plan, results);
  const Claim& camera = find(claims, "random-camera");
  CHECK(camera.verdict == Verdict::held);
  CHECK(camera.numbers.find("first 100 goals") != std::string::npos);
}
