#include "closed_loop.hpp"

#include <cmath>
#include <stdexcept>

namespace maif::app {
namespace {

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

}  // namespace

ClosedLoop::ClosedLoop(plant::Plant& plant, LoopController& controller, const LoopOptions& options)
    : plant_(plant), controller_(controller), options_(options), model_(plant.arm()) {
  if (options.control_divider < 1) throw std::invalid_argument("controller divider must be >= 1");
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
  auto vision = [&] {
    Vision v;
    if (camera && camera->has_frame()) v.frame = camera->image();
    v.new_frame = fresh_frame;
    if (have_goal_image) v.goal_image = goal_image;
    return v;
  };
  auto capture = [&] {  // after each plant step: a new frame, if one is due
    if (!camera || !camera->update(plant_.state().time_s, plant_.link_poses())) return;
    ++frames;
    fresh_frame = true;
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
      if (k % options_.control_divider == 0) {
        s.fault = controller_.step(plant_.sensors(), goals.goal(), vision(), tau);
        fresh_frame = false;
      }
      const bool tau_finite = tau.allFinite();
      plant_.step(tau);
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
