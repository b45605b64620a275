#include "report_plan.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace maif::app {
namespace {

// Full run: the README's goal times, 4 s per goal (imagined too, so that settle times compare under the
// same censoring), 6 s under Jupiter gravity.
constexpr double kGoalTime = 4.0, kJupiterGoalTime = 6.0, kImagineGoalTime = kGoalTime;
// --quick: every goal 0.5 s, 2 random goals unless --goals says otherwise: a check of the machinery
// that fits the 3-minute budget on a loaded 2-core machine.
constexpr double kQuickGoalTime = 0.5, kQuickImagineGoalTime = kQuickGoalTime;
constexpr int kQuickGoals = 2;
constexpr std::uint64_t kRandomGoalSeed = 11;   // the README's random-goal runs
// Occluded MAIF under joint noise 0.5 runs on the first 100 random goals only: the vision issue's test
// of the camera is on 100 goals, and its 900 more episodes would be a fifth of a full report's CPU.
constexpr int kOccludedRandomGoals = 100;
constexpr std::uint64_t kRandomNoiseSeed = 1000;  // + goal index: each episode's sensor-noise seed
constexpr double kJupiterGravity = 24.79, kJupiterTauScale = 2.0;
constexpr double kPaperJointNoise = 0.5, kSmallJointNoise = 0.01, kPaperVisualNoise = 0.25;
constexpr double kEncoderBias = 0.1;  // rad, joints 1 and 2

JobSpec controller_spec(const std::string& controller) {
  JobSpec s;
  s.controller = controller == "bpc_raw" ? "bpc" : controller;
  if (controller == "bpc_raw") s.bpc_goal_filter_s = 0.0;
  s.camera = s.controller == "maif";
  return s;
}

std::string label_of(const std::string& id) {
  static const std::map<std::string, std::string> labels = {
      {"maif", "MAIF"}, {"paif", "PAIF"}, {"bpc", "BPC (goal filter 0.3 s)"}, {"bpc_raw", "BPC raw"},
      {"maif_occluded", "MAIF, occluded"}, {"maif_visual_noise", "MAIF, visual noise 0.25"},
      {"maif_imagined", "MAIF, imagined"}};
  const auto it = labels.find(id);
  return it == labels.end() ? id : it->second;
}

class PlanBuilder {
 public:
  explicit PlanBuilder(ReportPlan& plan) : plan_(plan) {}
  // Adds (or finds, if an identical spec has the key already) a job; returns its temporary index.
  std::size_t add(JobSpec spec) {
    const auto it = index_.find(spec.key);
    if (it != index_.end()) {
      if (to_json(plan_.jobs[it->second]) != to_json(spec))
        throw std::invalid_argument("report plan: job '" + spec.key + "' defined twice with different settings");
      return it->second;
    }
    plan_.jobs.push_back(std::move(spec));
    index_.emplace(plan_.jobs.back().key, plan_.jobs.size() - 1);
    return plan_.jobs.size() - 1;
  }
  // Sorts the jobs by key and renumbers the variants' references.
  void finish() {
    std::vector<std::size_t> order(plan_.jobs.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return plan_.jobs[a].key < plan_.jobs[b].key; });
    std::vector<std::size_t> new_index(order.size());
    std::vector<JobSpec> sorted;
    sorted.reserve(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      new_index[order[i]] = i;
      sorted.push_back(std::move(plan_.jobs[order[i]]));
    }
    plan_.jobs = std::move(sorted);
    for (auto& e : plan_.experiments)
      for (auto& group : e.variants)
        for (auto& v : group)
          for (auto& j : v.jobs) j = new_index[j];
  }

 private:
  ReportPlan& plan_;
  std::map<std::string, std::size_t> index_;
};


// What the report says under each experiment's heading about its set-up.
std::string note_of(const std::string& name) {
  static const std::map<std::string, std::string> notes = {
      {"sequence",
       "The paper's five joint goals from home, one after the other. BPC raw feeds the goal steps to the impedance "
       "law; BPC (goal filter) passes them through our first-order filter (0.3 s), a stand-in for the motion "
       "generator a Panda user would put in front of it: the paper does not say which it used, so both are reported."},
      {"vision",
       "The camera's part: the same sequence with pixel noise of variance 0.25 (the paper's), with the camera "
       "occluded (an all-zero image), and PAIF, which has no camera."},
      {"imagine",
       "The paper's mental simulation: MAIF's belief driven by the goal terms alone, no robot and no action; the "
       "joint errors are q_d - mu, the image error is the goal image's."},
      {"random",
       "Goals drawn uniformly in the reach box (seed 11; --goals N takes the first N, so a smaller run is a prefix "
       "of the full one), each from home. Noise: Gaussian on every measured joint angle, variance 0.5 rad^2 (the "
       "paper's Sigma_q) and 0.01 (where this project's earlier tables were). The figure is the paper's: the EE "
       "RMSE across goals per time step; the bands are the 10th..90th percentiles of the EE error across goals. "
       "Occluded MAIF (noise 0.5) runs on the first 100 goals only, the vision issue's test; the table compares "
       "it with MAIF on the same goals."},
      {"jupiter",
       "g = 24.79 m/s^2 while the robot's gravity compensation (BPC's) keeps its Earth model; the torque limits "
       "are doubled, as joint 2 cannot hold the arm under Jupiter gravity otherwise."},
      {"compliance",
       "The paper changes the motors' stiffness from 0.61 to 0.01 N m/rad. On this plant that is a joint spring "
       "about q = 0 of at most 1.5 N m at the goals (0.61 N m/rad x 2.5 rad on joint 6), about 1 % of the "
       "impedance gains' 50-600 N m/rad: it hardly loads the arm, and the claims table checks from the numbers "
       "whether it moves any final error. The variant (20 % of each joint's "
       "torque limit per rad: 17.4 N m/rad on joints 1-4, 2.4 on 5-7) loads a joint 1 rad from rest as much as a "
       "fifth of its limit, an unmodelled torque of the size of the gravity torques: there the integrating "
       "controllers must adapt and BPC, a PD law with no integrator, keeps an error."},
      {"noisy-sequence", "The sequence with Gaussian noise of variance 0.5 rad^2 (the paper's Sigma_q) on every measured joint angle."},
      {"bias",
       "The vision issue's test: the measured joints 1 and 2 read 0.1 rad high, the camera sees the true arm, the "
       "goal is given as joints and as the goal pose's image. Errors are from the true goal."},
  };
  const auto it = notes.find(name);
  return it == notes.end() ? std::string() : it->second;
}

}  // namespace

double JobSpec::cost() const {
  // Measured under load: a 4 s episode takes 5.4 s of CPU with MAIF, 0.15-0.17 s with PAIF or BPC.
  const double per_second = controller == "maif" ? 1.0 : 0.03;
  return episode.duration_s * per_second;
}

nlohmann::ordered_json to_json(const JobSpec& s) {
  nlohmann::ordered_json j;
  j["key"] = s.key;
  j["controller"] = s.controller;
  if (s.controller == "bpc") j["bpc_goal_filter_s"] = s.bpc_goal_filter_s;
  j["camera"] = s.camera;
  j["visual_noise_variance"] = s.visual_noise;
  j["occluded"] = s.occluded;
  j["imagine"] = s.imagine;
  j["gravity_mps2"] = s.gravity;
  j["tau_max_scale"] = s.tau_max_scale;
  j["stiffness_nm_per_rad"] = s.stiffness;
  j["noise_q_variance"] = s.noise_q;
  j["q_bias_rad"] = s.q_bias;
  j["seed"] = s.seed;
  j["q0"] = std::vector<double>(s.episode.q0.data(), s.episode.q0.data() + s.episode.q0.size());
  auto goals = nlohmann::ordered_json::array();
  for (const auto& g : s.episode.goals)
    goals.push_back({{"start_s", g.start_s}, {"q", std::vector<double>(g.q.data(), g.q.data() + g.q.size())}});
  j["goals"] = goals;
  j["duration_s"] = s.episode.duration_s;
  j["full_record"] = s.full_record;
  return j;
}

nlohmann::ordered_json ReportPlan::identity() const {
  nlohmann::ordered_json j;
  j["report_version"] = kReportVersion;
  j["quick"] = config.quick;
  j["goals"] = config.goals;
  auto names = nlohmann::ordered_json::array();
  for (const auto& e : experiments) names.push_back(e.name);
  j["experiments"] = names;
  j["jobs"] = jobs.size();
  return j;
}

const std::vector<std::string>& experiment_names() {
  static const std::vector<std::string> names = {"sequence", "vision",     "imagine",        "random",
                                                 "jupiter",  "compliance", "noisy-sequence", "bias"};
  return names;
}

std::vector<double> compliance_variant_stiffness() { return {17.4, 17.4, 17.4, 17.4, 2.4, 2.4, 2.4}; }

ReportPlan plan_report(const ReportConfig& config_in) {
  ReportConfig config = config_in;
  for (const auto& name : config.only)
    if (std::find(experiment_names().begin(), experiment_names().end(), name) == experiment_names().end()) {
      std::string known;
      for (const auto& n : experiment_names()) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument("--only: unknown experiment '" + name + "' (known: " + known + ")");
    }
  if (config.goals < 1 || config.goals > 100000) throw std::invalid_argument("--goals must be in [1, 100000]");
  if (config.quick && config.goals == ReportConfig{}.goals) config.goals = kQuickGoals;
  ReportPlan plan;
  plan.config = config;
  PlanBuilder builder(plan);
  const double goal_time = config.quick ? kQuickGoalTime : kGoalTime;
  const double jupiter_time = config.quick ? kQuickGoalTime : kJupiterGoalTime;
  const double imagine_time = config.quick ? kQuickImagineGoalTime : kImagineGoalTime;

  // One sequence run of a controller with a modifier applied; `group` names the experiment condition.
  auto sequence_variant = [&](const std::string& group, const std::string& id, double time, auto&& modify) {
    JobSpec s = controller_spec(id.rfind("maif", 0) == 0 ? "maif" : id);
    if (id == "maif_occluded") s.occluded = true;
    if (id == "maif_visual_noise") s.visual_noise = kPaperVisualNoise;
    if (id == "maif_imagined") s.imagine = true;
    s.episode = sequence_task(time).front();
    modify(s);
    s.key = group + "." + id;
    Variant v{id, label_of(id), {builder.add(std::move(s))}};
    return v;
  };
  auto none = [](JobSpec&) {};
  auto sequence_experiment = [&](const std::string& name, const std::string& title, const std::string& group,
                                 const std::vector<std::string>& ids, double time, auto&& modify) {
    Experiment e{name, title, false, {group}, {{}}, time};
    for (const auto& id : ids) e.variants[0].push_back(sequence_variant(group, id, time, modify));
    return e;
  };

  const bool all = config.only.empty();
  auto wanted = [&](const std::string& n) { return all || std::find(config.only.begin(), config.only.end(), n) != config.only.end(); };
  for (const auto& name : experiment_names()) {
    if (!wanted(name)) continue;
    if (name == "sequence") {
      plan.experiments.push_back(sequence_experiment(name, "Sequential reaching, the paper's five goals", "seq",
                                                     {"maif", "paif", "bpc", "bpc_raw"}, goal_time, none));
    } else if (name == "vision") {
      plan.experiments.push_back(sequence_experiment(name, "The visual modality in sequential reaching", "seq",
                                                     {"maif", "maif_visual_noise", "maif_occluded", "paif"},
                                                     goal_time, none));
    } else if (name == "imagine") {
      Experiment e = sequence_experiment(name, "Mental simulation of the sequence", "imagine", {"maif_imagined"},
                                         imagine_time, none);
      plan.experiments.push_back(std::move(e));
    } else if (name == "random") {
      const int goals = config.goals;
      Experiment e{name, "Random goals from home", true, {}, {}, goal_time};
      const std::vector<Episode> episodes = random_task(goals, kRandomGoalSeed, goal_time);
      const struct {
        std::string group;
        double noise;
        std::vector<std::string> ids;
      } levels[] = {{"ideal", 0.0, {"maif", "paif", "bpc", "bpc_raw"}},
                    {"noise0.5", kPaperJointNoise, {"maif", "maif_occluded", "paif", "bpc", "bpc_raw"}},
                    {"noise0.01", kSmallJointNoise, {"maif", "paif", "bpc", "bpc_raw"}}};
      for (const auto& level : levels) {
        e.groups.push_back(level.group);
        std::vector<Variant> variants;
        for (const auto& id : level.ids) {
          Variant v{id, label_of(id), {}};
          const int variant_goals = id == "maif_occluded" ? std::min(goals, kOccludedRandomGoals) : goals;
          for (int g = 0; g < variant_goals; ++g) {
            JobSpec s = controller_spec(id.rfind("maif", 0) == 0 ? "maif" : id);
            s.occluded = id == "maif_occluded";
            s.noise_q = level.noise;
            s.seed = kRandomNoiseSeed + static_cast<std::uint64_t>(g);
            s.episode = episodes[static_cast<std::size_t>(g)];
            s.full_record = false;
            char suffix[16];
            std::snprintf(suffix, sizeof suffix, ".g%05d", g);
            s.key = "random." + level.group + "." + id + suffix;
            v.jobs.push_back(builder.add(std::move(s)));
          }
          variants.push_back(std::move(v));
        }
        e.variants.push_back(std::move(variants));
      }
      plan.experiments.push_back(std::move(e));
    } else if (name == "jupiter") {
      plan.experiments.push_back(sequence_experiment(
          name, "Jupiter gravity (24.79 m/s^2, torque limits x2)", "jupiter",
          {"maif", "maif_occluded", "paif", "bpc"}, jupiter_time, [](JobSpec& s) {
            s.gravity = kJupiterGravity;
            s.tau_max_scale = kJupiterTauScale;
          }));
    } else if (name == "compliance") {
      Experiment e{name, "Compliance: joint stiffness changed", false, {"stiffness0.61", "stiffness0.01", "stiffness_variant"}, {}, goal_time};
      const std::vector<std::vector<double>> values = {std::vector<double>(7, kPaperStiffnessBefore),
                                                       std::vector<double>(7, kPaperStiffnessAfter),
                                                       compliance_variant_stiffness()};
      for (std::size_t i = 0; i < values.size(); ++i) {
        std::vector<Variant> group;
        for (const std::string id : {"maif", "paif", "bpc"})
          group.push_back(sequence_variant("compliance_" + e.groups[i], id, goal_time,
                                           [&](JobSpec& s) { s.stiffness = values[i]; }));
        e.variants.push_back(std::move(group));
      }
      plan.experiments.push_back(std::move(e));
    } else if (name == "noisy-sequence") {
      plan.experiments.push_back(sequence_experiment(
          name, "Sequential reaching under proprioceptive noise (variance 0.5)", "seq_noise0.5",
          {"maif", "maif_occluded", "paif", "bpc", "bpc_raw"}, goal_time,
          [](JobSpec& s) { s.noise_q = kPaperJointNoise; }));
    } else if (name == "bias") {
      plan.experiments.push_back(sequence_experiment(
          name, "Encoder bias 0.1 rad on joints 1 and 2", "seq_bias", {"maif", "maif_occluded", "paif"}, goal_time,
          [](JobSpec& s) { s.q_bias = {kEncoderBias, kEncoderBias, 0, 0, 0, 0, 0}; }));
    }
  }
  builder.finish();
  for (auto& e : plan.experiments) e.note = note_of(e.name);
  return plan;
}

Shard parse_shard(const std::string& text) {
  const std::string err = "--shard: expected K/N with 0 <= K < N (e.g. 0/4), got '" + text + "'";
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 >= text.size()) throw std::invalid_argument(err);
  auto number = [&](const std::string& part) {
    if (part.empty() || part.size() > 6 || part.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument(err);
    return std::stoi(part);
  };
  Shard s{number(text.substr(0, slash)), number(text.substr(slash + 1))};
  if (s.count < 1 || s.index >= s.count) throw std::invalid_argument(err);
  return s;
}

std::vector<std::size_t> shard_jobs(const ReportPlan& plan, const Shard& shard) {
  std::vector<std::size_t> out;
  for (std::size_t i = static_cast<std::size_t>(shard.index); i < plan.jobs.size(); i += static_cast<std::size_t>(shard.count))
    out.push_back(i);
  return out;
}

}  // namespace maif::app
