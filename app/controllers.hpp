#pragma once
// What a controller is to the closed loop (closed_loop.hpp): a step from the joint sensors, the goal
// and what the camera sees to a torque, plus an optional read-only view of its beliefs. The
// controllers `maif sim --controller NAME` can close the loop with each adapt a kernel (kernel/) to
// the plant's dynamic-size sensor readings; the virtual call is here, in the app, never in a kernel.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "maif/plant/plant.hpp"

namespace maif::app {

// The camera's side of one control period; both empty without a camera in the loop.
struct Vision {
  std::span<const float> frame;       // the latest frame (H x W, [0,1]), captured at or before now
  std::span<const float> goal_image;  // the camera's view of the arm at the goal pose; empty before
                                      // the first goal
  bool new_frame = false;             // `frame` arrived since the controller's last step
};

// An active-inference controller's beliefs after its last step.
struct BeliefView {
  Eigen::VectorXd mu;         // about the joint angles, rad
  double free_energy = 0.0;
  // Controllers with a visual generative model: g_v(z) of the last visual step (empty before the
  // first step) and its mean squared error against the camera image.
  bool predicts_images = false;
  std::span<const float> predicted_image;
  double image_error = 0.0;
  double latent_max_abs = 0.0;  // max |z_i| of a latent belief after the step (0 without one)
};

class LoopController {
 public:
  virtual ~LoopController() = default;
  // The start of an episode, from the first sensation.
  virtual void reset(const plant::SensorReading& first, const Vision& vision) = 0;
  // Torque (gravity excluded) for one controller period towards the joint goal `goal`. Returns true
  // when the kernel flagged a fault (tau is then the kernel's held safe torque).
  virtual bool step(const plant::SensorReading& sensors, const Eigen::VectorXd& goal, const Vision& vision,
                    Eigen::VectorXd& tau) = 0;
  // Active-inference controllers: their beliefs after the last step; nullptr for the others.
  virtual const BeliefView* belief() const { return nullptr; }
};

// The paper's mental simulation ("imagined" run), for controllers with a generative model: one belief
// update with the goal terms only, no sensors and no action.
class MentalSimulation {
 public:
  virtual ~MentalSimulation() = default;
  // The imagined beliefs (mu: the imagined joints) and the goal-image error of this update.
  virtual const BeliefView& imagine(const Eigen::VectorXd& goal, std::span<const float> goal_image,
                                    double& goal_image_error) = 0;
};

struct ControllerInfo {
  std::string name;
  std::string help;
  bool robot_gravity_compensation;  // default of --gravity-comp for this controller (the paper's setup)
  bool uses_camera = false;          // default of --camera auto
};

// MAIF's run-time parameters (maif_controller.hpp).
struct MaifOptions {
  // Gains and variances; unset = the kernel's tuned value (kernel::MaifTuning). One value for all joints.
  std::optional<double> k_q, k_v, z_rate, k_a, k_a_v;
  std::optional<double> var_q, var_qdot, var_mu, var_muprime, k_mu;
  int visual_period = 1;  // image terms every N controller steps
  int visual_slices = 1;  // one frame's visual work spread over N steps (kernel/maif.hpp); <= visual_period
  int warm_up = 300;      // start-up iterations without action (the paper: 300)
  std::string precision = "float";  // "float", "q16" or "q8": the fixed-point step (kernel/maif_fixed.hpp)
  // The joint sensors' noise std [rad] that a precision-fusion model's joint encoder is told at start-up
  // (nets/architecture.hpp); the paper's sum fusion has no such input. `maif sim` and `maif report` set
  // it from the plant's --noise-q (what an integrator knows of its sensors).
  double joint_noise_sd = 0.0;
};

struct ControllerOptions {
  double dt_s = 1e-3;                 // controller period = 1 / --rate
  double tau_max_scale = 1.0;         // kernel torque limits = URDF effort x this (--tau-max-scale)
  double bpc_goal_time_constant_s = 0.3;  // BPC's goal filter, a motion generator's stand-in (0 = raw steps)
  MaifOptions maif;
};

const std::vector<ControllerInfo>& controllers();
const ControllerInfo* find_controller(const std::string& name);
bool controller_uses_camera(const std::string& name);
// Throws std::invalid_argument for an unknown name or an arm the controller cannot drive.
std::unique_ptr<LoopController> make_controller(const std::string& name, const plant::ArmDescription& arm,
                                                const ControllerOptions& options);

}  // namespace maif::app
