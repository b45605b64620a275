#pragma once
// The controllers `maif sim --controller NAME` can close the loop with. Each adapts a kernel (kernel/)
// to the plant's dynamic-size sensor readings; the virtual call is here, in the app, never in a kernel.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "maif/plant/plant.hpp"

namespace maif::app {

class LoopController {
 public:
  virtual ~LoopController() = default;
  virtual void reset(const plant::SensorReading& first) = 0;
  // Torque (gravity excluded) for one controller period towards the joint goal `goal`.
  virtual void compute(const plant::SensorReading& sensors, const Eigen::VectorXd& goal, Eigen::VectorXd& tau) = 0;
  virtual bool last_step_faulted() const { return false; }
  // Controllers that see the camera: frames arrive at the camera's rate (the latest is passed once, right
  // after it was captured; before reset() for the first one) and each goal comes with its goal image,
  // the camera's view of the arm at the goal pose (before the first compute() under that goal).
  virtual bool uses_camera() const { return false; }
  virtual void on_frame(std::span<const float> /*image*/, double /*time_s*/) {}
  virtual void on_goal_image(std::span<const float> /*goal_image*/) {}
  // Active-inference controllers: the belief mu about the joint angles and the free energy.
  virtual bool has_belief() const { return false; }
  virtual void belief(Eigen::VectorXd& mu) const { mu.resize(0); }
  virtual double free_energy() const { return 0.0; }
  // Controllers with a visual generative model: the last predicted image g_v(z) and its mean squared
  // error against the camera image.
  virtual bool predicts_images() const { return false; }
  virtual std::span<const float> predicted_image() const { return {}; }
  virtual double image_error() const { return 0.0; }
  // Mental simulation (the paper's "imagined" run): one belief update with the goal terms only, no
  // sensors and no action; returns the imagined joints mu and the goal image error.
  virtual bool can_imagine() const { return false; }
  virtual void imagine(const Eigen::VectorXd& /*goal*/, Eigen::VectorXd& mu, double& goal_image_error) {
    mu.resize(0);
    goal_image_error = 0.0;
  }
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
  int warm_up = 300;      // start-up iterations without action (the paper: 300)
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
