#include "closed_loop.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

namespace maif::app {
namespace {
// Wall and thread-CPU time of one controller call (LoopStep::controller_*_us).
class StepClock {
 public:
  StepClock() { now(wall_, cpu_); }
  void elapsed(double& wall_us, double& cpu_us) const {
    timespec w{}, c{};
    now(w, c);
    wall_us = microseconds(wall_, w);
    cpu_us = microseconds(cpu_, c);
  }

 private:
  static void now(timespec& wall, timespec& cpu) {
    clock_gettime(CLOCK_MONOTONIC, &wall);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu);
  }
  static double microseconds(const timespec& a, const timespec& b) {
    return 1e6 * static_cast<double>(b.tv_sec - a.tv_sec) + 1e-3 * static_cast<double>(b.tv_nsec - a.tv_nsec);
  }
  timespec wall_{}, cpu_{};
};

// The goal in force during an episode: switches at the goals' start times (at the start of a control
// period) and keeps FK(q_d).
class GoalTracker {
 public:
  GoalTracker(const Episode& e, const plant::RigidBodyModel& model, double dt)
      : episode_(e), model_(model), dt_(dt), goal_(e.q0), flange_(model.flange_pose(goal_).translation()) {
    if (e.goals.empty()) starts_.push_back(dt);  // holding q0 is the one goal
  }
  // True when a goal took over at t (the last one, if several start at once, is in force).
  bool advance(double t, const std::vector<LoopObserver*>& observers, plant::CameraFeed* camera,
               std::vector<float>& goal_image, std::vector<Eigen::Isometry3d>& poses) {
    bool switched = false;
    while (next_ < episode_.goals.size() && episode_.goals[next_].start_s <= t + 1e-9) {
      goal_ = episode_.goals[next_++].q;
      flange_ = model_.flange_pose(goal_).translation();
      if (camera) {
        model_.link_poses(goal_, poses);
        camera->camera().render(poses);
        camera->camera().read(std::span<float>(goal_image));
      }
      for (LoopObserver* o : observers) o->goal(static_cast<int>(next_), goal_, camera ? &camera->camera() : nullptr);
      starts_.push_back(t + dt_);  // the sample at the end of this period is the goal's first
      switched = true;
    }
    return switched;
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

// Whether plant period k lies in the window of `periods` periods from start_s.
bool in_window(long k, double start_s, long periods, double dt) {
  const long first = std::lround(start_s / dt);
  return k >= first && k < first + periods;
}

// The frames as the controller receives them `delay_s` after their capture (loop_faults.hpp).
class DelayedFrames {
 public:
  explicit DelayedFrames(double delay_s) : delay_s_(delay_s) {}
  void captured(double t_s, std::span<const float> image) { pending_.push_back({t_s, {image.begin(), image.end()}}); }
  // Delivers every frame due by now_s; true when one arrived.
  bool deliver(double now_s) {
    bool arrived = false;
    while (!pending_.empty() && pending_.front().t_s + delay_s_ <= now_s + 1e-9) {
      delivered_ = std::move(pending_.front().image);
      pending_.pop_front();
      arrived = true;
    }
    return arrived;
  }
  bool has_frame() const { return !delivered_.empty(); }
  std::span<const float> image() const { return delivered_; }

 private:
  struct Frame {
    double t_s;
    std::vector<float> image;
  };
  double delay_s_;
  std::deque<Frame> pending_;
  std::vector<float> delivered_;
};

}  // namespace

ClosedLoop::ClosedLoop(plant::Plant& plant, LoopController& controller, const LoopOptions& options)
    : plant_(plant), controller_(controller), options_(options), model_(plant.arm()) {
  if (options.control_divider < 1) throw std::invalid_argument("controller divider must be >= 1");
  if (const char* e = loop_faults_error(options.faults)) throw std::invalid_argument(e);
}

long ClosedLoop::run(const Episode& episode) {
  const int n = plant_.dof();
  plant_.reset(episode.q0);
  for (LoopObserver* o : observers_) o->episode_start(episode);
  std::optional<plant::CameraFeed> camera;
  if (options_.camera) camera.emplace(plant_.arm(), *options_.camera);
  std::vector<float> goal_image(camera ? camera->camera().pixel_count() : 0);
  std::vector<Eigen::Isometry3d> poses;
  bool have_goal_image = false;
  bool fresh_frame = false;  // a frame arrived since the controller's last step
  long frames = 0;
  const LoopFaults& faults = options_.faults;
  std::optional<DelayedFrames> delayed;
  if (faults.frame_delay_s > 0.0) delayed.emplace(faults.frame_delay_s);
  auto vision = [&] {
    Vision v;
    if (delayed) {
      if (delayed->has_frame()) v.frame = delayed->image();
    } else if (camera && camera->has_frame()) {
      v.frame = camera->image();
    }
    v.new_frame = fresh_frame;
    if (have_goal_image) v.goal_image = goal_image;
    return v;
  };
  auto capture = [&] {  // after each plant step: a new frame, if one is due
    const double now = plant_.state().time_s;
    if (camera && delayed && delayed->deliver(now)) fresh_frame = true;
    if (faults.camera_freeze_s && now >= *faults.camera_freeze_s - 1e-9) return;
    if (!camera || !camera->update(now, plant_.link_poses())) return;
    ++frames;
    if (delayed) {
      delayed->captured(now, camera->image());
      if (delayed->deliver(now)) fresh_frame = true;
    } else {
      fresh_frame = true;
    }
    for (LoopObserver* o : observers_) o->frame(*camera, controller_.belief());
  };

  capture();  // the frame at t = 0
  controller_.reset(plant_.sensors(), vision());
  const double dt = plant_.config().control_period_s;
  const long steps = std::lround(episode.duration_s / dt);
  GoalTracker goals(episode, model_, dt);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd no_torque = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd mu;
  plant::SensorReading stale;  // the joint dropout's last fresh reading
  Eigen::VectorXd tau_applied(n), tau_limit(n);
  for (int i = 0; i < n; ++i) tau_limit[i] = plant_.arm().joints[static_cast<std::size_t>(i)].effort;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (goals.advance(t, observers_, camera ? &*camera : nullptr, goal_image, poses)) have_goal_image = camera.has_value();
    LoopStep s;
    s.goal = &goals.goal();
    s.goal_flange = goals.flange();
    if (options_.imagine) {
      const BeliefView& b = options_.imagine->imagine(goals.goal(), vision().goal_image, s.goal_image_error);
      mu = b.mu;
      s.t_s = t + dt;
      s.q = &mu;
      s.tau = &no_torque;
      s.belief = &b;
      s.non_finite = !mu.allFinite();
      s.flange = model_.flange_pose(mu).translation();
    } else {
      const bool dropout = faults.joint_dropout && in_window(k, faults.joint_dropout->start_s, faults.joint_dropout->periods, dt);
      if (dropout && k == std::lround(faults.joint_dropout->start_s / dt)) stale = plant_.sensors();
      const bool missed = faults.missed_periods && in_window(k, faults.missed_periods->start_s, faults.missed_periods->periods, dt);
      if (k % options_.control_divider == 0 && !missed) {
        const StepClock clock;
        s.fault = controller_.step(dropout ? stale : plant_.sensors(), goals.goal(), vision(), tau);
        clock.elapsed(s.controller_wall_us, s.controller_cpu_us);
        fresh_frame = false;
      }
      if (faults.payload && !plant_.has_payload() && t >= faults.payload->start_s - 1e-9)
        plant_.attach_payload(faults.payload->mass_kg);
      const bool tau_finite = tau.allFinite();
      const TorqueSaturation* sat = faults.torque_saturation ? &*faults.torque_saturation : nullptr;
      if (sat && t >= sat->start_s - 1e-9 && t < sat->start_s + sat->duration_s - 1e-9) {
        for (int i = 0; i < n; ++i) tau_applied[i] = std::clamp(tau[i], -sat->scale * tau_limit[i], sat->scale * tau_limit[i]);
        plant_.step(tau_applied);
      } else {
        plant_.step(tau);
      }
      capture();
      const auto& st = plant_.state();
      s.t_s = st.time_s;
      s.plant = &plant_;
      s.q = &st.q;
      s.tau = &st.tau_command;
      s.belief = controller_.belief();
      s.non_finite = !tau_finite || !st.q.allFinite() || !st.qdot.allFinite();
      s.flange = plant_.flange_pose().translation();
    }
    s.ee_error_m = (s.flange - s.goal_flange).norm();
    for (LoopObserver* o : observers_) o->step(s);
  }
  for (LoopObserver* o : observers_) o->episode_end(goals.starts());
  return frames;
}

}  // namespace maif::app
