#pragma once
// A torque-controlled serial arm (the Franka Emika Panda by default) simulated with ODE in lockstep with
// a controller: the caller hands one torque vector per control period and the plant advances by
// `substeps` internal ODE steps. Around the rigid-body physics it models what the real robot does on its
// side of libfranka's torque interface, each switchable:
//   * gravity compensation from the robot's nominal Earth model is added to the user torque
//     (libfranka semantics: the commanded torque excludes gravity);
//   * the torque contract, per control period (see step()): the command is made finite, rate-limited
//     (1000 N m/s, libfranka's limitRate) and kept within +-tau_max; the motor torque, command plus
//     gravity compensation, is rate-limited again and saturated at tau_max, and held for the period;
//   * hard joint limits (ODE hinge stops at the URDF limits).
// Joint physics: motor armature, viscous damping, Gaz et al.'s sigmoid friction, an optional joint spring.
// Sensors: q, qdot with seeded additive Gaussian noise, an optional constant encoder bias on q, and a
// low-pass-filtered qddot estimate.
// Same configuration, seed and torque sequence give bit-identical trajectories. step() does not allocate.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "maif/plant/arm_description.hpp"

namespace maif::plant {

// Gaz et al., RA-L 2019, supplementary Table I: tau_f(dq) = p1/(1+exp(-p2 (dq+p3))) - p1/(1+exp(-p2 p3)).
struct SigmoidFriction {
  Eigen::VectorXd phi1, phi2, phi3;
  static SigmoidFriction panda_gaz2019();
  double torque(int joint, double qdot) const;  // friction torque opposing motion (sign: acts as -tau_f)
};

struct PlantConfig {
  double control_period_s = 1e-3;                               // one step() [s]
  int substeps = 4;                                             // ODE steps per control period
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};                     // world gravity [m/s^2]
  bool gravity_compensation = true;                             // robot adds g_nominal(q)
  Eigen::Vector3d nominal_gravity{0.0, 0.0, -9.81};             // the robot's own (Earth) model
  bool torque_saturation = true;                                // |command|, |motor torque| <= URDF effort
  bool torque_rate_limit = true;                                // |d tau / dt| <= dtau_max, command and motor
  double dtau_max = 1000.0;                                     // [N m/s]
  bool joint_limits = true;                                     // ODE stops at the URDF limits
  Eigen::VectorXd damping;                                      // [N m s/rad]; empty = URDF <dynamics>
  // Reflected rotor inertia of each joint's motor [kg m^2], modelled as a flywheel on the joint axis,
  // fixed to the child link (ODE has no armature). Empty = 0.1 on every joint, MuJoCo Menagerie's
  // Panda value: without it joint 7 (0.005 kg m^2) cannot take libfranka's D7 = 15 at 1 kHz.
  Eigen::VectorXd armature;
  bool sigmoid_friction = false;                                // Gaz et al. friction on/off
  SigmoidFriction friction;                                     // empty = Panda values
  Eigen::VectorXd stiffness;                                    // joint spring [N m/rad]; empty = 0
  Eigen::VectorXd spring_rest;                                  // spring rest angle [rad]; empty = 0
  Eigen::VectorXd noise_q_var;                                  // sensor noise variance [rad^2]; empty = 0
  Eigen::VectorXd noise_qdot_var;                               // [(rad/s)^2]; empty = 0
  Eigen::VectorXd q_bias;                                       // encoder offset added to the measured q
                                                                // [rad] (a miscalibrated encoder; the
                                                                // camera still sees the true arm); empty = 0
  double qddot_filter_hz = 50.0;                                // cutoff of the qddot estimate's low-pass
  std::uint64_t seed = 1;                                       // sensor-noise seed
};

struct SensorReading {
  double time_s = 0.0;
  Eigen::VectorXd q, qdot, qddot;                               // measured (noisy) values
};

struct PlantState {
  double time_s = 0.0;
  std::int64_t steps = 0;
  Eigen::VectorXd q, qdot;                                      // true joint state
  Eigen::VectorXd tau_command;                                  // user torque after NaN guard, rate limit and
                                                                // saturation at +-tau_max (gravity excluded)
  Eigen::VectorXd tau_motor;                                    // the motor torque held over the last period:
                                                                // command + gravity comp, rate-limited, saturated
  // How often each stage of the contract acted: steps in which it changed at least one joint's torque.
  std::int64_t nonfinite_commands = 0;                          // command had a NaN/Inf entry (or wrong size)
  std::int64_t command_rate_limited = 0;                        // command's rate limit
  std::int64_t command_saturated = 0;                           // command's +-tau_max
  std::int64_t motor_rate_limited = 0;                          // motor torque's rate limit
  std::int64_t motor_saturated = 0;                             // motor torque's +-tau_max
};

class Plant {
 public:
  Plant(const ArmDescription& arm, const PlantConfig& config);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  int dof() const;
  const ArmDescription& arm() const;
  const PlantConfig& config() const;

  // Places the arm at q0 at rest and restarts time, torque history and the noise stream.
  // Throws std::invalid_argument if q0 has the wrong size, is not finite or lies outside the joint limits.
  void reset(const Eigen::VectorXd& q0);

  // Applies `tau_user` (gravity excluded) for one control period; non-finite entries are replaced by 0
  // and counted. Returns the sensor reading at the end of the period.
  // Contract, with the limits switched on, whatever tau_user holds: state().tau_command and
  // state().tau_motor are finite, within +-tau_max, and each changes by at most dtau_max * period per
  // step (from 0 and from the gravity compensation at q0 after reset()).
  const SensorReading& step(const Eigen::VectorXd& tau_user);

  // Welds a payload of `mass_kg` (a solid sphere 3 cm in radius) to the last link, its centre
  // `offset_m` beyond the flange along the flange's z axis (a grasped object sits at the Panda hand's
  // TCP, 0.1034 m from the flange), moving with the flange at the moment it is attached. The robot's
  // gravity compensation does not know about it (an unmodelled load). reset() removes it.
  // Throws std::invalid_argument if the mass is not finite and > 0 or the offset is not finite, and
  // std::logic_error if a payload is already attached.
  void attach_payload(double mass_kg, double offset_m = 0.1034);
  bool has_payload() const;

  const SensorReading& sensors() const;
  const PlantState& state() const;

  // World poses of links[0..dof] and of the flange, read from the simulated bodies.
  const std::vector<Eigen::Isometry3d>& link_poses() const;
  Eigen::Isometry3d flange_pose() const;

  // Mechanical energy of the simulated bodies, the payload's included (kinetic from body twists,
  // potential under `gravity`).
  double kinetic_energy() const;
  double potential_energy() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace maif::plant
