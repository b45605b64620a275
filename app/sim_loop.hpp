#pragma once
// `maif sim`'s run: every episode through the one closed loop (closed_loop.hpp) with its observers
// (loop_observers.hpp), then the aggregate over episodes. Output in DIR:
//   trace.csv    the first episode's trace (TraceWriter);
//   summary.json steps, duration_s, max_joint_drift_rad, nan_steps, faults, wall_time_s, the reaching
//                measures of reach_metrics.hpp per goal and overall, for several episodes (random task)
//                their statistics, the command's and the plant's motor torque maxima (max_abs_tau_nm,
//                max_abs_dtau_nm_per_s; max_abs_motor_tau_nm, max_abs_motor_dtau_nm_per_s) and how many
//                periods each limit of the plant acted in (plant_limit_steps), and the configuration;
//                every file here is written under a temporary name and renamed when complete;
//   ee_error_stats.csv (several episodes) mean and standard deviation of ee_err over episodes vs time;
//   soak.csv     with --soak-window S, the soak monitor's windows (soak_monitor.hpp);
//   frames/      with --save-frames, the first episode's camera frames, predictions and goal views
//                (FrameSaver);
//   figures (plots.hpp) unless disabled.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "controllers.hpp"
#include "loop_faults.hpp"
#include "maif/plant/camera_feed.hpp"
#include "maif/plant/plant.hpp"
#include "reach_tasks.hpp"

namespace maif::app {

struct SimSetup {
  std::vector<Episode> episodes;
  int control_divider = 1;
  std::string out_dir;
  std::string controller_name;
  std::string task_name;
  bool plots = true;
  std::string config_json = "{}";
  std::optional<plant::CameraFeedConfig> camera;  // the camera in the loop, if any
  bool save_frames = false;                       // DIR/frames/frame_NNNNNN.png (first episode)
  // Mental simulation: after the start-up from the robot's first sensation, the controller's belief
  // runs on the goal terms alone (no robot, no action); trace.csv then holds t, the imagined joints
  // mu1..7, the goals qd1..7, the goal-image error img_goal_err and ee_err = |FK(mu) - FK(q_d)|.
  bool imagine = false;
  LoopFaults faults;  // injected I/O faults (loop_faults.hpp), in every episode
  double soak_window_s = 0.0;  // > 0: DIR/soak.csv and summary.json's "soak" (soak_monitor.hpp)
};

struct SimSummary {
  long steps = 0;
  double duration_s = 0.0;
  double max_joint_drift_rad = 0.0;
  long nan_steps = 0;
  long faults = 0;
  long frames = 0;  // camera frames rendered
  double wall_time_s = 0.0;
  double realtime_factor = 0.0;
  int episodes = 0;
  int goals_reached = 0;  // goals whose final EE error is below 1 cm
  int goals = 0;
  double ee_rmse_m = 0.0;  // over all episodes
};

// Runs every episode and writes the outputs above. Throws std::runtime_error if DIR cannot be written
// or the figures cannot be drawn, std::invalid_argument for an imagined run with a controller that
// has no MentalSimulation.
SimSummary run_simulation(plant::Plant& plant, LoopController& controller, const SimSetup& setup);

}  // namespace maif::app
