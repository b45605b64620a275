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
#include "maif/plant/gray_png.hpp"
#include "maif/plant/rigid_body_model.hpp"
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

// Camera frames are many small files: renamed into place but not flushed to disk one by one.
void save_png(const fs::path& path, const plant::Camera& camera, const std::vector<std::uint8_t>& gray) {
  AtomicFile file(path, FileSync::rename_only);
  plant::write_gray_png(file.temporary().string(), camera.width(), camera.height(), gray);
  file.commit();
}

void write_header(std::FILE* f, int n, bool belief, bool image_error) {
  std::fprintf(f, "t");
  for (const char* name : {"q", "qdot", "q_meas", "tau", "qd"})
    for (int i = 1; i <= n; ++i) std::fprintf(f, ",%s%d", name, i);
  if (belief) {
    for (int i = 1; i <= n; ++i) std::fprintf(f, ",mu%d", i);
    std::fprintf(f, ",F");
  }
  if (image_error) std::fprintf(f, ",img_err");
  std::fprintf(f, ",ee_x,ee_y,ee_z,ee_err\n");
}

void write_vector(std::FILE* f, const Eigen::VectorXd& v) {
  for (int i = 0; i < v.size(); ++i) std::fprintf(f, ",%.9g", v(i));
}

struct EpisodeOutcome {
  ReachMetrics metrics;
  std::vector<double> ee_error;  // per plant period
  double max_drift = 0.0;
  long nan_steps = 0, faults = 0, steps = 0, frames = 0;
  double max_motor_tau = 0.0, max_motor_dtau = 0.0;  // the plant's motor torque [N m], [N m/s]
  plant::PlantState limits;                          // the plant's limit counters at the episode's end
};

// The camera side of one episode: the feed, the goal images, the saved frames.
class EpisodeCamera {
 public:
  EpisodeCamera(const plant::ArmDescription& arm, const plant::CameraFeedConfig& config, fs::path frames_dir)
      : feed_(arm, config), goal_image_(feed_.camera().pixel_count()), gray_(feed_.camera().pixel_count()),
        frames_dir_(std::move(frames_dir)) {
    if (!frames_dir_.empty()) {
      std::error_code ec;
      fs::create_directories(frames_dir_, ec);
      if (ec) throw std::runtime_error("cannot create '" + frames_dir_.string() + "': " + ec.message());
    }
  }
  // After each plant step: a new frame goes to the controller (and to disk).
  bool update(const plant::Plant& p, LoopController& controller) {
    if (!feed_.update(p.state().time_s, p.link_poses())) return false;
    controller.on_frame(feed_.image(), feed_.frame_time());
    if (!frames_dir_.empty()) {
      feed_.latest_gray8(gray_);
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(feed_.frame_index()));
      save_png(frames_dir_ / name, feed_.camera(), gray_);
      // The controller's prediction g_v(z) at the same instant (its last step), clipped to [0, 1] for
      // the 8-bit file: the decoder's linear output may stray slightly outside.
      const auto predicted = controller.predicted_image();
      if (predicted.size() == gray_.size()) {
        for (std::size_t i = 0; i < gray_.size(); ++i)
          gray_[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(static_cast<double>(predicted[i]), 0.0, 1.0)));
        std::snprintf(name, sizeof name, "predicted_%06lld.png", static_cast<long long>(feed_.frame_index()));
        save_png(frames_dir_ / name, feed_.camera(), gray_);
      }
    }
    return true;
  }
  void goal(const plant::RigidBodyModel& model, const Eigen::VectorXd& q_goal, int index, LoopController& controller) {
    model.link_poses(q_goal, poses_);
    feed_.camera().render(poses_);
    feed_.camera().read(std::span<float>(goal_image_));
    controller.on_goal_image(goal_image_);
    if (!frames_dir_.empty()) {
      feed_.camera().read(std::span<std::uint8_t>(gray_));
      save_png(frames_dir_ / ("goal_" + std::to_string(index) + ".png"), feed_.camera(), gray_);
    }
  }

 private:
  plant::CameraFeed feed_;
  std::vector<float> goal_image_;
  std::vector<std::uint8_t> gray_;
  std::vector<Eigen::Isometry3d> poses_;
  fs::path frames_dir_;
};

// The goal in force during an episode: switches at the goals' start times (at the start of a control
// period), keeps FK(q_d) and, for controllers that see, hands over the goal image.
class GoalTracker {
 public:
  GoalTracker(const Episode& e, const plant::RigidBodyModel& model, double dt)
      : episode_(e), model_(model), dt_(dt), goal_(e.q0), flange_(model.flange_pose(goal_).translation()) {
    if (e.goals.empty()) starts_.push_back(dt);  // holding q0 is the one goal
  }
  void advance(double t, EpisodeCamera* camera, LoopController& controller) {
    while (next_ < episode_.goals.size() && episode_.goals[next_].start_s <= t + 1e-9) {
      goal_ = episode_.goals[next_++].q;
      flange_ = model_.flange_pose(goal_).translation();
      if (camera) camera->goal(model_, goal_, static_cast<int>(next_), controller);
      starts_.push_back(t + dt_);  // the sample at the end of this period is the goal's first
    }
  }
  const Eigen::VectorXd& goal() const { return goal_; }
  const Eigen::Vector3d& flange() const { return flange_; }
  const std::vector<double>& starts() const { return starts_; }

 private:
  const Episode& episode_;
  const plant::RigidBodyModel& model_;
  double dt_;
  Eigen::VectorXd goal_;
  Eigen::Vector3d flange_;
  std::size_t next_ = 0;
  std::vector<double> starts_;
};

EpisodeOutcome run_episode(plant::Plant& plant, LoopController& controller, const plant::RigidBodyModel& model,
                           const Episode& episode, int divider, std::FILE* trace, EpisodeCamera* camera) {
  const int n = plant.dof();
  plant.reset(episode.q0);
  EpisodeOutcome out;
  if (camera && camera->update(plant, controller)) ++out.frames;  // the frame at t = 0
  controller.reset(plant.sensors());
  const double dt = plant.config().control_period_s;
  const long steps = std::lround(episode.duration_s / dt);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n), mu;
  GoalTracker goals(episode, model, dt);
  std::vector<ReachSample> samples;
  samples.reserve(static_cast<std::size_t>(steps));
  out.ee_error.reserve(static_cast<std::size_t>(steps));

  Eigen::VectorXd motor_prev = plant.state().tau_motor;
  for (long k = 0; k < steps; ++k) {
    goals.advance(static_cast<double>(k) * dt, camera, controller);
    const Eigen::VectorXd& goal = goals.goal();
    const Eigen::Vector3d& goal_flange = goals.flange();
    if (k % divider == 0) {
      controller.compute(plant.sensors(), goal, tau);
      if (controller.last_step_faulted()) ++out.faults;
    }
    const bool tau_finite = tau.allFinite();
    plant.step(tau);
    if (camera && camera->update(plant, controller)) ++out.frames;
    const auto& st = plant.state();
    if (!tau_finite || !st.q.allFinite() || !st.qdot.allFinite()) ++out.nan_steps;
    out.max_drift = std::max(out.max_drift, (st.q - episode.q0).cwiseAbs().maxCoeff());
    out.max_motor_tau = std::max(out.max_motor_tau, st.tau_motor.cwiseAbs().maxCoeff());
    out.max_motor_dtau = std::max(out.max_motor_dtau, (st.tau_motor - motor_prev).cwiseAbs().maxCoeff() / dt);
    motor_prev = st.tau_motor;
    const Eigen::Vector3d ee = plant.flange_pose().translation();
    const double ee_err = (ee - goal_flange).norm();
    out.ee_error.push_back(ee_err);
    controller.belief(mu);
    samples.push_back(ReachSample{st.time_s, st.q, goal, mu, ee, goal_flange, st.tau_command});
    if (trace) {
      std::fprintf(trace, "%.6f", st.time_s);
      for (const Eigen::VectorXd* v : {&st.q, &st.qdot, &plant.sensors().q, &st.tau_command,
                                       static_cast<const Eigen::VectorXd*>(&goal)})
        write_vector(trace, *v);
      if (controller.has_belief()) {
        write_vector(trace, mu);
        std::fprintf(trace, ",%.9g", controller.free_energy());
      }
      if (controller.predicts_images()) std::fprintf(trace, ",%.9g", controller.image_error());
      std::fprintf(trace, ",%.9g,%.9g,%.9g,%.9g\n", ee.x(), ee.y(), ee.z(), ee_err);
    }
  }
  out.steps = steps;
  out.metrics = compute_reach_metrics(samples, goals.starts());
  out.limits = plant.state();
  return out;
}

// The paper's "imagined" run: the controller's belief alone, driven by the goals (see SimSetup::imagine).
EpisodeOutcome run_imagined_episode(plant::Plant& plant, LoopController& controller,
                                    const plant::RigidBodyModel& model, const Episode& episode, std::FILE* trace,
                                    EpisodeCamera* camera) {
  const int n = plant.dof();
  plant.reset(episode.q0);
  EpisodeOutcome out;
  if (camera && camera->update(plant, controller)) ++out.frames;
  controller.reset(plant.sensors());
  const double dt = plant.config().control_period_s;
  const long steps = std::lround(episode.duration_s / dt);
  Eigen::VectorXd mu;
  GoalTracker goals(episode, model, dt);
  std::vector<ReachSample> samples;
  if (trace) {
    std::fprintf(trace, "t");
    for (const char* name : {"mu", "qd"})
      for (int i = 1; i <= n; ++i) std::fprintf(trace, ",%s%d", name, i);
    std::fprintf(trace, ",img_goal_err,ee_err\n");
  }
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    goals.advance(t, camera, controller);
    const Eigen::VectorXd& goal = goals.goal();
    const Eigen::Vector3d& goal_flange = goals.flange();
    double image_error = 0.0;
    controller.imagine(goal, mu, image_error);
    if (!mu.allFinite()) ++out.nan_steps;
    const Eigen::Vector3d flange = model.flange_pose(mu).translation();
    const double ee_err = (flange - goal_flange).norm();
    out.ee_error.push_back(ee_err);
    samples.push_back(ReachSample{t + dt, mu, goal, mu, flange, goal_flange, Eigen::VectorXd::Zero(n)});
    if (trace) {
      std::fprintf(trace, "%.6f", t + dt);
      write_vector(trace, mu);
      write_vector(trace, goal);
      std::fprintf(trace, ",%.9g,%.9g\n", image_error, ee_err);
    }
  }
  out.steps = steps;
  out.metrics = compute_reach_metrics(samples, goals.starts());
  return out;
}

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
  if (setup.control_divider < 1) throw std::invalid_argument("controller divider must be >= 1");
  std::error_code ec;
  fs::create_directories(setup.out_dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory '" + setup.out_dir + "': " + ec.message());
  const plant::RigidBodyModel model(plant.arm());

  SimSummary summary;
  nlohmann::ordered_json per_goal = nlohmann::ordered_json::array();
  std::vector<double> final_errors, settle_times, episode_rmse;
  std::vector<double> err_sum, err_sum2;
  double sq_sum = 0.0;
  long sq_count = 0;
  double max_tau = 0.0, max_dtau = 0.0, max_motor_tau = 0.0, max_motor_dtau = 0.0;
  std::int64_t command_rate_limited = 0, command_saturated = 0, motor_rate_limited = 0, motor_saturated = 0;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t e = 0; e < setup.episodes.size(); ++e) {
    std::optional<OutputFile> trace;
    if (e == 0) {
      trace.emplace(fs::path(setup.out_dir) / "trace.csv");
      if (!setup.imagine) write_header(trace->get(), plant.dof(), controller.has_belief(), controller.predicts_images());
    }
    std::optional<EpisodeCamera> camera;
    if (setup.camera)
      camera.emplace(plant.arm(), *setup.camera,
                     e == 0 && setup.save_frames ? fs::path(setup.out_dir) / "frames" : fs::path());
    const EpisodeOutcome o =
        setup.imagine ? run_imagined_episode(plant, controller, model, setup.episodes[e], trace ? trace->get() : nullptr,
                                             camera ? &*camera : nullptr)
                      : run_episode(plant, controller, model, setup.episodes[e], setup.control_divider,
                                    trace ? trace->get() : nullptr, camera ? &*camera : nullptr);
    summary.frames += o.frames;
    if (trace) trace->commit();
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
      request.columns.belief = controller.has_belief() ? "mu" : "";
      request.columns.free_energy = controller.has_belief() ? "F" : "";
    }
    for (const auto& g : setup.episodes[0].goals)
      if (g.start_s > 0) request.goal_switch_times_s.push_back(g.start_s);
    request.title = setup.controller_name + ", " + setup.task_name;
    write_plots(request);
  }
  return summary;
}

}  // namespace maif::app
