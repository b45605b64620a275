#include "sim_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "maif/atomic_file.hpp"
#include "closed_loop.hpp"
#include "loop_observers.hpp"
#include "soak_monitor.hpp"
#include "plots.hpp"
#include "reach_metrics.hpp"

namespace maif::app {
namespace {
namespace fs = std::filesystem;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// A text file written through a temporary name (see atomic_file.hpp): close() then commit().
struct OutputFile {
  explicit OutputFile(const fs::path& path) : atomic(path) {
    file.reset(std::fopen(atomic.temporary().c_str(), "w"));
    if (!file) throw std::runtime_error("cannot write '" + path.string() + "'");
  }
  std::FILE* get() const { return file.get(); }
  void commit() {
    const bool ok = std::fflush(file.get()) == 0 && !std::ferror(file.get());
    if (std::fclose(file.release()) != 0 || !ok) throw std::runtime_error("cannot write '" + atomic.target().string() + "'");
    atomic.commit();
  }
  AtomicFile atomic;
  File file;
};

nlohmann::ordered_json stats_json(std::vector<double> v) {
  if (v.empty()) return nullptr;
  std::sort(v.begin(), v.end());
  double mean = 0, var = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (double x : v) var += (x - mean) * (x - mean);
  return {{"mean", mean}, {"std", std::sqrt(var / static_cast<double>(v.size()))}, {"p50", v[v.size() / 2]},
          {"max", v.back()}, {"count", v.size()}};
}

}  // namespace

SimSummary run_simulation(plant::Plant& plant, LoopController& controller, const SimSetup& setup) {
  if (setup.episodes.empty()) throw std::invalid_argument("no episode to run");
  std::error_code ec;
  fs::create_directories(setup.out_dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory '" + setup.out_dir + "': " + ec.message());
  MentalSimulation* imaginer = nullptr;
  if (setup.imagine) {
    imaginer = dynamic_cast<MentalSimulation*>(&controller);
    if (!imaginer) throw std::invalid_argument("--mode imagine needs a controller with a generative model (maif)");
  }
  const BeliefView* belief = controller.belief();

  SimSummary summary;
  nlohmann::ordered_json per_goal = nlohmann::ordered_json::array();
  std::vector<double> final_errors, settle_times, episode_rmse;
  std::vector<double> err_sum, err_sum2;
  double sq_sum = 0.0;
  long sq_count = 0;
  double max_tau = 0.0, max_dtau = 0.0, max_motor_tau = 0.0, max_motor_dtau = 0.0;
  std::int64_t command_rate_limited = 0, command_saturated = 0, motor_rate_limited = 0, motor_saturated = 0;
  std::optional<SoakMonitor> soak;
  if (setup.soak_window_s > 0.0)
    soak.emplace(setup.soak_window_s, plant.config().control_period_s, (fs::path(setup.out_dir) / "soak.csv").string());
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t e = 0; e < setup.episodes.size(); ++e) {
    ClosedLoop loop(plant, controller, LoopOptions{setup.control_divider, setup.camera, imaginer, setup.faults});
    ReachRecorder reach;
    loop.add(reach);
    if (soak) loop.add(*soak);
    std::optional<TraceWriter> trace;  // the first episode's
    std::optional<FrameSaver> frames;
    if (e == 0) {
      trace.emplace(fs::path(setup.out_dir) / "trace.csv", plant.dof(), belief != nullptr,
                    belief && belief->predicts_images, setup.imagine);
      loop.add(*trace);
      if (setup.camera && setup.save_frames) {
        frames.emplace(fs::path(setup.out_dir) / "frames");
        loop.add(*frames);
      }
    }
    summary.frames += loop.run(setup.episodes[e]);
    if (trace) trace->finish();
    const EpisodeOutcome& o = reach.outcome();
    summary.steps += o.steps;
    summary.max_joint_drift_rad = std::max(summary.max_joint_drift_rad, o.max_drift);
    summary.nan_steps += o.nan_steps;
    summary.faults += o.faults;
    max_tau = std::max(max_tau, o.metrics.max_abs_tau_nm);
    max_dtau = std::max(max_dtau, o.metrics.max_abs_dtau_nm_per_s);
    max_motor_tau = std::max(max_motor_tau, o.max_motor_tau);
    max_motor_dtau = std::max(max_motor_dtau, o.max_motor_dtau);
    command_rate_limited += o.limits.command_rate_limited;
    command_saturated += o.limits.command_saturated;
    motor_rate_limited += o.limits.motor_rate_limited;
    motor_saturated += o.limits.motor_saturated;
    for (double x : o.ee_error) {
      sq_sum += x * x;
      ++sq_count;
    }
    if (err_sum.size() < o.ee_error.size()) {
      err_sum.resize(o.ee_error.size(), 0.0);
      err_sum2.resize(o.ee_error.size(), 0.0);
    }
    for (std::size_t k = 0; k < o.ee_error.size(); ++k) {
      err_sum[k] += o.ee_error[k];
      err_sum2[k] += o.ee_error[k] * o.ee_error[k];
    }
    episode_rmse.push_back(o.metrics.ee_rmse_m);
    for (const auto& g : o.metrics.goals) {
      ++summary.goals;
      if (g.ee_error_final_m < kSettleBandM) ++summary.goals_reached;
      final_errors.push_back(g.ee_error_final_m);
      if (g.settle_time_s) settle_times.push_back(*g.settle_time_s);
    }
    if (setup.episodes.size() == 1) per_goal = to_json(o.metrics)["goals"];
  }
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.episodes = static_cast<int>(setup.episodes.size());
  summary.duration_s = static_cast<double>(summary.steps) * plant.config().control_period_s;
  summary.realtime_factor = summary.wall_time_s > 0 ? summary.duration_s / summary.wall_time_s : 0.0;
  summary.ee_rmse_m = sq_count ? std::sqrt(sq_sum / static_cast<double>(sq_count)) : 0.0;

  nlohmann::ordered_json j;
  j["controller"] = setup.controller_name;
  j["task"] = setup.task_name;
  j["mode"] = setup.imagine ? "imagine" : "normal";
  j["episodes"] = summary.episodes;
  j["steps"] = summary.steps;
  j["duration_s"] = summary.duration_s;
  j["max_joint_drift_rad"] = summary.max_joint_drift_rad;
  j["nan_steps"] = summary.nan_steps;
  j["faults"] = summary.faults;
  j["camera_frames"] = summary.frames;
  j["wall_time_s"] = summary.wall_time_s;
  j["realtime_factor"] = summary.realtime_factor;
  j["goals_reached"] = summary.goals_reached;
  j["goals_total"] = summary.goals;
  j["ee_rmse_m"] = summary.ee_rmse_m;
  j["max_abs_tau_nm"] = max_tau;
  j["max_abs_dtau_nm_per_s"] = max_dtau;
  // The plant's motor torque (command + gravity compensation, as the joints feel it) and how many
  // periods each limit of the plant's torque contract acted in (plant.hpp).
  j["max_abs_motor_tau_nm"] = max_motor_tau;
  j["max_abs_motor_dtau_nm_per_s"] = max_motor_dtau;
  j["plant_limit_steps"] = {{"command_rate", command_rate_limited}, {"command_saturation", command_saturated},
                            {"motor_rate", motor_rate_limited}, {"motor_saturation", motor_saturated}};
  if (setup.episodes.size() == 1) {
    j["goals"] = per_goal;
  } else {
    j["ee_error_final_m"] = stats_json(final_errors);
    j["settle_time_s"] = stats_json(settle_times);
    j["episode_ee_rmse_m"] = stats_json(episode_rmse);
    OutputFile stats(fs::path(setup.out_dir) / "ee_error_stats.csv");
    std::fprintf(stats.get(), "t,ee_err_mean,ee_err_std\n");
    const double count = static_cast<double>(setup.episodes.size());
    for (std::size_t k = 0; k < err_sum.size(); ++k) {
      const double mean = err_sum[k] / count;
      const double var = std::max(0.0, err_sum2[k] / count - mean * mean);
      std::fprintf(stats.get(), "%.6f,%.9g,%.9g\n", static_cast<double>(k + 1) * plant.config().control_period_s,
                   mean, std::sqrt(var));
    }
    stats.commit();
  }
  if (soak) {
    soak->finish();  // writes the last window to soak.csv
    j["soak"] = nlohmann::ordered_json::parse(soak->summary_json());
  }
  j["config"] = nlohmann::ordered_json::parse(setup.config_json);
  write_file_atomically(fs::path(setup.out_dir) / "summary.json", j.dump(2) + "\n");

  if (setup.plots) {
    PlotRequest request;
    request.trace_csv = fs::path(setup.out_dir) / "trace.csv";
    request.out_dir = setup.out_dir;
    request.columns.joints = plant.dof();
    request.columns.joint_goal = "qd";
    request.columns.ee_error = "ee_err";
    if (setup.imagine) {
      request.columns.joint_angle = "mu";  // the imagined joints: joint_errors = q_d - mu
      request.columns.torque = "";
    } else {
      request.columns.belief = belief ? "mu" : "";
      request.columns.free_energy = belief ? "F" : "";
    }
    for (const auto& g : setup.episodes[0].goals)
      if (g.start_s > 0) request.goal_switch_times_s.push_back(g.start_s);
    request.title = setup.controller_name + ", " + setup.task_name;
    write_plots(request);
  }
  return summary;
}

}  // namespace maif::app
