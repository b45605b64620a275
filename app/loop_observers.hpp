#pragma once
// The observers of the closed loop (closed_loop.hpp) that `maif sim` uses:
//   TraceWriter    trace.csv, one row per plant period: t, true q1..q7 and qdot1..qdot7, measured
//                  q_meas1..7, commanded tau1..7, goal qd1..7, [belief mu1..7 and free energy F for
//                  active-inference controllers], [img_err for controllers that predict images],
//                  flange ee_x, ee_y, ee_z, and ee_err = |flange - FK(q_d)| in m. Imagined runs: t,
//                  the imagined joints mu1..7, the goals qd1..7, img_goal_err and ee_err = |FK(mu) - FK(q_d)|.
//   ReachRecorder  the reaching measures of reach_metrics.hpp, the EE error per period, drift,
//                  non-finite steps and faults of one episode.
//   FrameSaver     every camera frame as 8-bit PNG (frame_NNNNNN.png, NNNNNN = the frame index k at
//                  t_k = k / rate), the controller's predicted image at the same instant
//                  (predicted_NNNNNN.png), and each goal's view (goal_N.png).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "closed_loop.hpp"
#include "reach_metrics.hpp"

namespace maif::app {

class TraceWriter final : public LoopObserver {
 public:
  // Throws std::runtime_error if the file cannot be written. `belief` / `image_error`: the columns of
  // a controller with beliefs / predicted images; `imagined`: the imagined run's columns.
  TraceWriter(const std::filesystem::path& path, int joints, bool belief, bool image_error, bool imagined);
  void step(const LoopStep& s) override;
  void finish();  // flushes; throws std::runtime_error on a write error

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file_;
  std::filesystem::path path_;
  bool belief_, image_error_, imagined_;
};

struct EpisodeOutcome {
  ReachMetrics metrics;
  std::vector<double> ee_error;  // per plant period
  double max_drift = 0.0;        // max |q - q0| of the robot over joints and periods, rad
  long nan_steps = 0, faults = 0, steps = 0;
  double max_motor_tau = 0.0, max_motor_dtau = 0.0;  // the plant's motor torque [N m], [N m/s]
  plant::PlantState limits;                          // the plant's limit counters at the episode's end
};

class ReachRecorder final : public LoopObserver {
 public:
  void episode_start(const Episode& e) override;
  void step(const LoopStep& s) override;
  void episode_end(const std::vector<double>& goal_starts) override;
  const EpisodeOutcome& outcome() const { return outcome_; }

 private:
  Eigen::VectorXd motor_prev_;
  double motor_prev_t_ = 0.0;
  bool have_motor_prev_ = false;

 public:

 private:
  Eigen::VectorXd q0_;
  std::vector<ReachSample> samples_;
  EpisodeOutcome outcome_;
};

class FrameSaver final : public LoopObserver {
 public:
  // Throws std::runtime_error if the directory cannot be created.
  explicit FrameSaver(std::filesystem::path dir);
  void frame(const plant::CameraFeed& feed, const BeliefView* belief) override;
  void goal(int index, const Eigen::VectorXd& q_goal, const plant::Camera* camera) override;
  void step(const LoopStep&) override {}

 private:
  std::filesystem::path dir_;
  std::vector<std::uint8_t> gray_;
};

}  // namespace maif::app
