#pragma once
// The one closed loop: plant step -> sensors (+ camera frame) -> controller -> torque -> plant, in
// lockstep. The plant always advances in its control period (1 ms); the controller runs every
// `control_divider` plant periods and its torque is held in between (--rate). Whatever a run writes
// or measures is an observer (loop_observers.hpp: trace, reach metrics, frames; babbling.cpp: the
// dataset), handed every step; `maif sim`, imagined runs and `maif babble` all run this loop.
//
// One episode (run()): the plant is reset to q0; with a camera, a fresh feed is started and its
// frame at t = 0 captured; the controller is reset from the first sensation; then for each period k
// (t = k dt): the goal in force switches at the goals' start times (with a camera, the goal pose is
// rendered: the goal image), the controller steps (every divider-th period), the plant steps, the
// camera captures if a frame is due, and the observers see the period's end.
// Mental simulation (imagine): the controller's MentalSimulation updates its belief on the goal terms
// alone; the plant stays at q0 and the camera sees only the frame at t = 0; the observers see the
// imagined joints mu in place of q.
#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "controllers.hpp"
#include "loop_faults.hpp"
#include "maif/plant/camera_feed.hpp"
#include "maif/plant/plant.hpp"
#include "maif/plant/rigid_body_model.hpp"
#include "reach_tasks.hpp"

namespace maif::app {

// The end of one period, as the observers see it.
struct LoopStep {
  double t_s = 0.0;                          // time at the end of the period
  const plant::Plant* plant = nullptr;       // the plant after its step; nullptr in imagined runs
  const Eigen::VectorXd* q = nullptr;        // true joints (imagined: the imagined joints mu), rad
  const Eigen::VectorXd* goal = nullptr;     // q_d in force, rad
  const Eigen::VectorXd* tau = nullptr;      // torque command (imagined: zeros), N m
  Eigen::Vector3d flange = Eigen::Vector3d::Zero();       // FK(q), m
  Eigen::Vector3d goal_flange = Eigen::Vector3d::Zero();  // FK(q_d), m
  double ee_error_m = 0.0;                   // |flange - goal_flange|
  bool non_finite = false;                   // a non-finite torque, q or qdot (imagined: mu)
  bool fault = false;                        // the controller stepped this period and flagged a fault
  const BeliefView* belief = nullptr;        // the controller's beliefs, nullptr without
  double goal_image_error = 0.0;             // imagined runs: mean squared goal-image error
  // The controller call of this period, in microseconds of wall time and of this thread's CPU time
  // (the camera and the plant excluded); negative when the controller was not called this period.
  double controller_wall_us = -1.0;
  double controller_cpu_us = -1.0;
};

class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  virtual void episode_start(const Episode& /*episode*/) {}
  // A new camera frame (the feed's latest), with the controller's beliefs at that instant.
  virtual void frame(const plant::CameraFeed& /*feed*/, const BeliefView* /*belief*/) {}
  // Goal `index` (1-based) took over; `camera` holds its rendered goal pose (nullptr without camera).
  virtual void goal(int /*index*/, const Eigen::VectorXd& /*q_goal*/, const plant::Camera* /*camera*/) {}
  virtual void step(const LoopStep& step) = 0;
  // `goal_starts`: the time of each goal's first sample, for the reaching measures.
  virtual void episode_end(const std::vector<double>& /*goal_starts*/) {}
};

struct LoopOptions {
  int control_divider = 1;
  std::optional<plant::CameraFeedConfig> camera;  // the camera in the loop, if any
  MentalSimulation* imagine = nullptr;            // non-null: imagined runs with this
  LoopFaults faults;                              // injected I/O faults (loop_faults.hpp)
};

class ClosedLoop {
 public:
  // Throws std::invalid_argument for a divider < 1 or an invalid fault.
  ClosedLoop(plant::Plant& plant, LoopController& controller, const LoopOptions& options);
  void add(LoopObserver& observer) { observers_.push_back(&observer); }
  // One episode of lround(duration / dt) plant periods. Returns the camera frames rendered.
  long run(const Episode& episode);

 private:
  plant::Plant& plant_;
  LoopController& controller_;
  LoopOptions options_;
  plant::RigidBodyModel model_;
  std::vector<LoopObserver*> observers_;
};

}  // namespace maif::app
