#pragma once
// `maif report`'s plan: every experiment of the paper as a list of episodes ("jobs"), each fully
// described by a JobSpec, so that a job's result depends on its spec (and the compiled-in model) alone,
// never on which worker, shard or run computed it. That is what makes --jobs, --shard/merge and
// --resume give the same bytes as one plain run.
//
// Experiments (names for --only):
//   sequence        the paper's five sequential goals from home: MAIF, PAIF, BPC with its goal filter
//                   (ours: a motion generator's stand-in) and BPC raw (goal steps, --bpc-goal-filter 0)
//   vision          the sequence for MAIF, MAIF with visual noise N(0, 0.25), MAIF occluded, PAIF
//   imagine         mental simulation of the sequence (MAIF's belief on the goal terms alone)
//   random          random goals from home (random_task, seed 11), ideal and under proprioceptive
//                   noise of variance 0.5 (the paper's) and 0.01; at 0.5 also MAIF occluded
//   jupiter         the sequence under g = 24.79 m/s^2 (torque limits x2, as `maif sim --help` says)
//                   for MAIF, MAIF occluded, PAIF, BPC
//   compliance      the sequence with joint stiffness 0.61 and 0.01 N m/rad (the paper's change) and
//                   with a spring that matters on this plant (kComplianceVariant below)
//   noisy-sequence  the sequence under proprioceptive noise of variance 0.5: MAIF, MAIF occluded,
//                   PAIF, BPC, BPC raw
//   bias            encoder bias 0.1 rad on joints 1 and 2 (the vision issue): MAIF, MAIF occluded, PAIF
// --quick shortens every goal to 0.5 s and uses 2 random goals; the plan is otherwise the same.
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reach_tasks.hpp"

namespace maif::app {

// Bumped whenever a change alters what a job computes or how a result file reads: results and shards
// of another version are refused.
inline constexpr int kReportVersion = 1;

struct ReportConfig {
  bool quick = false;
  int goals = 1000;                  // random goals per controller and noise level
  std::vector<std::string> only;     // experiments to run; empty = all
};

// What one episode is. Everything that changes the result is here, and in to_json().
struct JobSpec {
  std::string key;          // unique, file-name safe: "<experiment-group>.<variant>[.gNNNN]"
  std::string controller;   // maif, paif, bpc
  double bpc_goal_filter_s = 0.3;
  bool camera = false;      // the camera in the loop (MAIF's)
  double visual_noise = 0.0;
  bool occluded = false;
  bool imagine = false;
  double gravity = 9.81;
  double tau_max_scale = 1.0;
  std::vector<double> stiffness;  // per joint, N m/rad; empty = none
  double noise_q = 0.0;           // variance, rad^2, every joint
  std::vector<double> q_bias;     // per joint, rad; empty = none
  std::uint64_t seed = 1;
  Episode episode;
  bool full_record = true;  // all curves and the image strip; false: the EE error only (random goals)
  // Relative cost for the progress bar's ETA and the shards' balance: simulated seconds x the
  // controller's cost per second (MAIF's decoders dominate).
  double cost() const;
};

nlohmann::ordered_json to_json(const JobSpec& spec);

// One line of an experiment's figures and tables, and the jobs behind it (one for a sequence, the
// random goals for the random experiment).
struct Variant {
  std::string id;      // column name in CSVs: "maif", "maif_occluded", ...
  std::string label;   // legend: "MAIF, occluded"
  std::vector<std::size_t> jobs;  // indices into ReportPlan::jobs
};

struct Experiment {
  std::string name;   // as for --only
  std::string title;
  bool random = false;          // random goals: statistics over jobs; else one sequence job per variant
  std::vector<std::string> groups;  // random: the noise levels' group names ("ideal", "noise0.5", ...)
  std::vector<std::vector<Variant>> variants;  // per group (a sequence experiment has one group)
  double goal_time_s = 0.0;
  std::string note = {};  // what the report says about the set-up, under the experiment's heading
};

struct ReportPlan {
  ReportConfig config;
  std::vector<JobSpec> jobs;             // sorted by key, unique
  std::vector<Experiment> experiments;   // in the order of experiment_names()
  // The plan's identity: version, configuration and experiment list (not the model, see report_store).
  nlohmann::ordered_json identity() const;
};

const std::vector<std::string>& experiment_names();

// Throws std::invalid_argument for an unknown experiment name (one line, listing the known ones),
// goals < 1 or a duplicate job key with differing specs.
ReportPlan plan_report(const ReportConfig& config);

// The paper's compliance values and the variant that matters on this plant: per joint 20 % of the
// joint's torque limit per radian (17.4 N m/rad on joints 1-4, 2.4 on 5-7), so a goal 1 rad from the
// spring's rest angle q = 0 loads the joint as much as a fifth of its torque limit, comparable to
// the gravity torques the baselines' models assume away. At 0.61 or 0.01 N m/rad the spring torque
// at the goals is at most 1.5 N m (2.5 rad on joint 6), about 1 % of the impedance gains'
// 50-600 N m/rad, so those runs can hardly show adaptation (judge_claims checks it from the numbers).
inline constexpr double kPaperStiffnessBefore = 0.61, kPaperStiffnessAfter = 0.01;
std::vector<double> compliance_variant_stiffness();

// --shard "K/N": 0 <= K < N, N >= 1. Throws std::invalid_argument with a one-line message otherwise.
struct Shard {
  int index = 0, count = 1;
};
Shard parse_shard(const std::string& text);
// The jobs of one shard: every job whose position in the plan is K mod N.
std::vector<std::size_t> shard_jobs(const ReportPlan& plan, const Shard& shard);

}  // namespace maif::app
