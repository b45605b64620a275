// ODE model of the arm. Every moving link is one ODE body whose origin is the link's centre of mass
// (ODE requires that) and whose axes are the link frame's; hinge joints attach child (body1) to parent
// (body2, or the static world for the first joint).
//
// Joint angles: ODE measures a hinge angle from the configuration in which its axis was set, within
// (-pi, pi]. The joints are therefore created with the arm at the middle of its joint ranges (q_ref),
// so the stops lo = lower - q_ref, hi = upper - q_ref stay inside (-pi, pi) for ranges below 2 pi, and
// the bodies are then moved to q0. Without stops the angle is unwrapped continuously.
#include "maif/plant/plant.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "maif/plant/gaussian_noise.hpp"
#include "maif/plant/rigid_body_model.hpp"

namespace maif::plant {
namespace {

// ODE keeps per-thread data and, by default, one process-wide "fake" threading implementation that
// two worlds stepped from two threads would share. Each thread that builds a plant allocates its ODE
// data once, and every world gets its own self-threaded implementation, so plants in different threads
// (e.g. parallel babbling) are independent.
void init_ode_for_this_thread() {
  static std::once_flag flag;
  std::call_once(flag, [] { dInitODE2(0); });
  thread_local bool allocated = false;
  if (!allocated) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    allocated = true;
  }
}

Eigen::VectorXd or_default(const Eigen::VectorXd& v, int n, double fallback, const char* what) {
  if (v.size() == 0) return Eigen::VectorXd::Constant(n, fallback);
  if (v.size() != n) throw std::invalid_argument(std::string("plant: ") + what + " needs one value per joint");
  if (!v.allFinite()) throw std::invalid_argument(std::string("plant: ") + what + " must be finite");
  return v;
}

void set_pose(dBodyID body, const Eigen::Isometry3d& link_pose, const Eigen::Vector3d& com) {
  const Eigen::Vector3d p = link_pose * com;
  dBodySetPosition(body, p.x(), p.y(), p.z());
  dMatrix3 r;
  const Eigen::Matrix3d& m = link_pose.linear();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[4 * i + j] = m(i, j);
    r[4 * i + 3] = 0.0;
  }
  dBodySetRotation(body, r);
  dBodySetLinearVel(body, 0, 0, 0);
  dBodySetAngularVel(body, 0, 0, 0);
}

// The robot's two limits on one torque, in libfranka's order: at most max_delta from `previous`
// (rate limit), then within +-limit (saturation); each flag is set when its limit changed the value.
// Applied to the command and again to the motor torque (command + gravity compensation).
double limit_torque(double value, double previous, double max_delta, double limit, const PlantConfig& cfg,
                    bool& rate_limited, bool& saturated) {
  if (cfg.torque_rate_limit) {
    const double limited = std::clamp(value, previous - max_delta, previous + max_delta);
    rate_limited |= limited != value;
    value = limited;
  }
  if (cfg.torque_saturation) {
    const double clamped = std::clamp(value, -limit, limit);
    saturated |= clamped != value;
    value = clamped;
  }
  return value;
}

}  // namespace

SigmoidFriction SigmoidFriction::panda_gaz2019() {
  SigmoidFriction f;
  f.phi1.resize(7);
  f.phi2.resize(7);
  f.phi3.resize(7);
  f.phi1 << 0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489;
  f.phi2 << 5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336;
  f.phi3 << 0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526;
  return f;
}

double SigmoidFriction::torque(int j, double qdot) const {
  const double p1 = phi1(j), p2 = phi2(j), p3 = phi3(j);
  return p1 / (1.0 + std::exp(-p2 * (qdot + p3))) - p1 / (1.0 + std::exp(-p2 * p3));
}

struct Plant::Impl {
  ArmDescription arm;
  PlantConfig cfg;
  RigidBodyModel model;
  int n;
  double h;  // ODE step

  dWorldID world = nullptr;
  dThreadingImplementationID threading = nullptr;
  std::vector<dBodyID> bodies;
  std::vector<dJointID> hinges;
  dBodyID payload = nullptr;  // attach_payload(), welded to bodies.back(); destroyed with the world
  Eigen::VectorXd q_ref, damping, armature, stiffness, rest, noise_q_sd, noise_qdot_sd, q_bias;
  Eigen::VectorXd angle_prev;  // last raw hinge angle (for unwrapping)
  Eigen::VectorXd q_rel;       // unwrapped hinge angle
  Eigen::VectorXd g_comp, motor, joint_torque, qdot_meas_prev;
  std::vector<Eigen::Isometry3d> poses;
  SensorReading sensors;
  PlantState state;
  GaussianNoise noise;
  double qddot_alpha;

  Impl(const ArmDescription& a, const PlantConfig& c) : arm(a), cfg(c), model(a), n(a.dof()), noise(c.seed) {
    if (!(cfg.control_period_s > 0.0) || cfg.substeps < 1)
      throw std::invalid_argument("plant: control period must be > 0 and substeps >= 1");
    h = cfg.control_period_s / cfg.substeps;
    damping = or_default(cfg.damping, n, 0.0, "damping");
    if (cfg.damping.size() == 0)
      for (int i = 0; i < n; ++i) damping(i) = arm.joints[i].damping;
    armature = or_default(cfg.armature, n, 0.1, "armature");
    stiffness = or_default(cfg.stiffness, n, 0.0, "stiffness");
    if ((armature.array() < 0).any()) throw std::invalid_argument("plant: armature must be >= 0");
    rest = or_default(cfg.spring_rest, n, 0.0, "spring rest angle");
    noise_q_sd = or_default(cfg.noise_q_var, n, 0.0, "q noise variance");
    noise_qdot_sd = or_default(cfg.noise_qdot_var, n, 0.0, "qdot noise variance");
    if ((noise_q_sd.array() < 0).any() || (noise_qdot_sd.array() < 0).any())
      throw std::invalid_argument("plant: noise variances must be >= 0");
    noise_q_sd = noise_q_sd.cwiseSqrt();
    q_bias = or_default(cfg.q_bias, n, 0.0, "encoder bias");
    if (!q_bias.allFinite()) throw std::invalid_argument("plant: encoder bias must be finite");
    noise_qdot_sd = noise_qdot_sd.cwiseSqrt();
    if (cfg.sigmoid_friction && cfg.friction.phi1.size() == 0) cfg.friction = SigmoidFriction::panda_gaz2019();
    if (cfg.sigmoid_friction && cfg.friction.phi1.size() != n)
      throw std::invalid_argument("plant: sigmoid friction needs one parameter set per joint");
    q_ref.resize(n);
    for (int i = 0; i < n; ++i) q_ref(i) = 0.5 * (arm.joints[i].lower + arm.joints[i].upper);
    angle_prev = q_rel = g_comp = motor = joint_torque = qdot_meas_prev = Eigen::VectorXd::Zero(n);
    sensors.q = sensors.qdot = sensors.qddot = Eigen::VectorXd::Zero(n);
    state.q = state.qdot = state.tau_command = state.tau_motor = Eigen::VectorXd::Zero(n);
    poses.assign(n + 1, Eigen::Isometry3d::Identity());
    const double tau_f = 1.0 / (2.0 * std::numbers::pi * cfg.qddot_filter_hz);
    qddot_alpha = cfg.control_period_s / (cfg.control_period_s + tau_f);
    init_ode_for_this_thread();
  }
  ~Impl() { destroy(); }

  void destroy() {
    if (world) dWorldDestroy(world);  // destroys its bodies and joints too
    if (threading) dThreadingFreeImplementation(threading);
    world = nullptr;
    threading = nullptr;
    bodies.clear();
    hinges.clear();
    payload = nullptr;
  }

  void build(const Eigen::VectorXd& q0) {
    destroy();
    world = dWorldCreate();
    threading = dThreadingAllocateSelfThreadedImplementation();
    dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(threading), threading);
    dWorldSetGravity(world, cfg.gravity.x(), cfg.gravity.y(), cfg.gravity.z());
    dWorldSetERP(world, 0.2);
    dWorldSetCFM(world, 1e-10);
    std::vector<Eigen::Isometry3d> at_ref;
    model.link_poses(q_ref, at_ref);
    for (int i = 1; i <= n; ++i) {
      const LinkBody& b = arm.links[i];
      dBodyID body = dBodyCreate(world);
      dMass m;
      const Eigen::Vector3d& axis = arm.joints[i - 1].axis;  // in the child (this link's) frame
      const Eigen::Matrix3d I = b.inertia + armature(i - 1) * axis * axis.transpose();
      dMassSetParameters(&m, b.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
      dBodySetMass(body, &m);
      // ODE's default implicit gyroscopic term is dissipative (about 1.6 % of the peak kinetic energy
      // lost in 2 s of free swinging); the explicit term conserves energy to 0.05 % at 0.25 ms steps.
      dBodySetGyroscopicMode(body, 0);
      set_pose(body, at_ref[i], b.com);
      bodies.push_back(body);
    }
    for (int i = 0; i < n; ++i) {
      dJointID j = dJointCreateHinge(world, nullptr);
      dJointAttach(j, bodies[i], i == 0 ? nullptr : bodies[i - 1]);
      const Eigen::Vector3d anchor = at_ref[i + 1].translation();
      const Eigen::Vector3d axis = at_ref[i + 1].linear() * arm.joints[i].axis;
      dJointSetHingeAnchor(j, anchor.x(), anchor.y(), anchor.z());
      dJointSetHingeAxis(j, axis.x(), axis.y(), axis.z());
      if (cfg.joint_limits) {
        dJointSetHingeParam(j, dParamLoStop, arm.joints[i].lower - q_ref(i));
        dJointSetHingeParam(j, dParamHiStop, arm.joints[i].upper - q_ref(i));
        dJointSetHingeParam(j, dParamBounce, 0.0);
      }
      hinges.push_back(j);
    }
    std::vector<Eigen::Isometry3d> at_q0;
    model.link_poses(q0, at_q0);
    for (int i = 1; i <= n; ++i) set_pose(bodies[i - 1], at_q0[i], arm.links[i].com);
    for (int i = 0; i < n; ++i) {
      angle_prev(i) = dJointGetHingeAngle(hinges[i]);
      q_rel(i) = q0(i) - q_ref(i);
    }
  }

  void read_joints() {
    for (int i = 0; i < n; ++i) {
      const double a = dJointGetHingeAngle(hinges[i]);
      double d = a - angle_prev(i);
      if (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
      if (d < -std::numbers::pi) d += 2.0 * std::numbers::pi;
      q_rel(i) += d;
      angle_prev(i) = a;
      state.q(i) = q_ref(i) + q_rel(i);
      state.qdot(i) = dJointGetHingeAngleRate(hinges[i]);
    }
  }

  void read_poses() {
    for (int i = 1; i <= n; ++i) {
      const dReal* p = dBodyGetPosition(bodies[i - 1]);
      const dReal* r = dBodyGetRotation(bodies[i - 1]);
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) t.linear()(a, b) = r[4 * a + b];
      t.translation() = Eigen::Vector3d(p[0], p[1], p[2]) - t.linear() * arm.links[i].com;
      poses[i] = t;
    }
  }

  void measure(bool first) {
    for (int i = 0; i < n; ++i) {
      sensors.q(i) = state.q(i) + q_bias(i) + noise_q_sd(i) * (noise_q_sd(i) > 0 ? noise.standard_normal() : 0.0);
      const double qd = state.qdot(i) + noise_qdot_sd(i) * (noise_qdot_sd(i) > 0 ? noise.standard_normal() : 0.0);
      const double raw = first ? 0.0 : (qd - qdot_meas_prev(i)) / cfg.control_period_s;
      sensors.qddot(i) = first ? 0.0 : sensors.qddot(i) + qddot_alpha * (raw - sensors.qddot(i));
      sensors.qdot(i) = qd;
      qdot_meas_prev(i) = qd;
    }
    sensors.time_s = state.time_s;
  }

  // The motor torque is held over the control period (zero-order hold, as the robot's 1 kHz loop
  // does); joint damping, the spring and friction act at every ODE step.
  void substep() {
    read_joints();
    for (int i = 0; i < n; ++i) {
      double t = motor(i) - damping(i) * state.qdot(i) - stiffness(i) * (state.q(i) - rest(i));
      if (cfg.sigmoid_friction) t -= cfg.friction.torque(i, state.qdot(i));
      dJointAddHingeTorque(hinges[i], t);
    }
    dWorldStep(world, h);
  }
};

Plant::Plant(const ArmDescription& arm, const PlantConfig& config) : impl_(std::make_unique<Impl>(arm, config)) {
  Eigen::VectorXd q0(arm.dof());
  for (int i = 0; i < arm.dof(); ++i) q0(i) = std::clamp(0.0, arm.joints[i].lower, arm.joints[i].upper);
  reset(q0);
}

Plant::~Plant() = default;

int Plant::dof() const { return impl_->n; }
const ArmDescription& Plant::arm() const { return impl_->arm; }
const PlantConfig& Plant::config() const { return impl_->cfg; }

void Plant::reset(const Eigen::VectorXd& q0) {
  Impl& m = *impl_;
  if (q0.size() != m.n)
    throw std::invalid_argument("q0 has " + std::to_string(q0.size()) + " values, the arm has " +
                                std::to_string(m.n) + " joints");
  for (int i = 0; i < m.n; ++i) {
    if (!std::isfinite(q0(i))) throw std::invalid_argument("q0[" + std::to_string(i + 1) + "] is not finite");
    const RevoluteJoint& j = m.arm.joints[i];
    if (q0(i) < j.lower || q0(i) > j.upper)
      throw std::invalid_argument("q0[" + std::to_string(i + 1) + "] = " + std::to_string(q0(i)) +
                                  " rad is outside the joint limits [" + std::to_string(j.lower) + ", " +
                                  std::to_string(j.upper) + "] of " + j.name);
  }
  m.build(q0);
  m.noise.reseed(m.cfg.seed);
  m.state.time_s = 0.0;
  m.state.steps = 0;
  m.state.nonfinite_commands = m.state.command_rate_limited = m.state.command_saturated = 0;
  m.state.motor_rate_limited = m.state.motor_saturated = 0;
  m.state.tau_command.setZero();
  m.read_joints();
  m.state.q = q0;  // exact, not re-derived through ODE's angle arithmetic
  // The robot starts holding itself: the motor torque before the first step is the gravity
  // compensation at q0 (within tau_max), so the first steps do not have to slew up to it.
  m.motor.setZero();
  if (m.cfg.gravity_compensation) {
    m.model.gravity_torque(m.state.q, m.cfg.nominal_gravity, m.g_comp);
    for (int i = 0; i < m.n; ++i)
      m.motor(i) = m.cfg.torque_saturation ? std::clamp(m.g_comp(i), -m.arm.joints[i].effort, m.arm.joints[i].effort)
                                           : m.g_comp(i);
  }
  m.state.tau_motor = m.motor;
  m.read_poses();
  m.measure(true);
}

const SensorReading& Plant::step(const Eigen::VectorXd& tau_user) {
  Impl& m = *impl_;
  const double max_delta = m.cfg.dtau_max * m.cfg.control_period_s;
  bool nonfinite = tau_user.size() != m.n;
  bool command_rate = false, command_saturated = false, motor_rate = false, motor_saturated = false;
  // Two stages, each a rate limit around the previous period's value followed by a clamp to the fixed
  // interval +-tau_max. A clamp to a fixed interval that holds the previous value never moves a value
  // further from it, so each stage's output keeps its rate limit exactly. (The plant used to clamp the
  // command to +-(tau_max - g_comp(q)), an interval that moves with the pose: the recorded command then
  // changed by up to 1.8x the rate limit per period.)
  //  1. The command (gravity excluded) is rate-limited as libfranka's limitRate does on the robot's
  //     side of the torque interface, and kept within +-tau_max, so its memory winds up by at most
  //     |g_comp| beyond what the motor can deliver (at most ~30 ms to slew back at 1000 N m/s).
  //  2. The motor torque, command + gravity compensation, is what the joints feel, so the contract
  //     that protects the hardware is checked there: rate-limited again (this acts only when the
  //     command is at its rate limit and gravity compensation moves the same way) and saturated.
  if (m.cfg.gravity_compensation) m.model.gravity_torque(m.state.q, m.cfg.nominal_gravity, m.g_comp);
  for (int i = 0; i < m.n; ++i) {
    const double limit = m.arm.joints[i].effort;
    double t = i < tau_user.size() ? tau_user(i) : 0.0;
    if (!std::isfinite(t)) {
      t = 0.0;
      nonfinite = true;
    }
    t = limit_torque(t, m.state.tau_command(i), max_delta, limit, m.cfg, command_rate, command_saturated);
    m.state.tau_command(i) = t;
    double motor = t + (m.cfg.gravity_compensation ? m.g_comp(i) : 0.0);
    motor = limit_torque(motor, m.motor(i), max_delta, limit, m.cfg, motor_rate, motor_saturated);
    m.motor(i) = motor;
  }
  if (nonfinite) ++m.state.nonfinite_commands;
  m.state.command_rate_limited += command_rate;
  m.state.command_saturated += command_saturated;
  m.state.motor_rate_limited += motor_rate;
  m.state.motor_saturated += motor_saturated;
  m.state.tau_motor = m.motor;
  for (int s = 0; s < m.cfg.substeps; ++s) m.substep();
  ++m.state.steps;
  m.state.time_s = static_cast<double>(m.state.steps) * m.cfg.control_period_s;
  m.read_joints();
  m.read_poses();
  m.measure(false);
  return m.sensors;
}

const SensorReading& Plant::sensors() const { return impl_->sensors; }
const PlantState& Plant::state() const { return impl_->state; }
const std::vector<Eigen::Isometry3d>& Plant::link_poses() const { return impl_->poses; }
Eigen::Isometry3d Plant::flange_pose() const { return impl_->poses.back() * impl_->arm.flange_in_last; }

void Plant::attach_payload(double mass_kg, double offset_m) {
  if (!(std::isfinite(mass_kg) && mass_kg > 0.0)) throw std::invalid_argument("plant: payload mass must be finite and > 0 kg");
  if (!std::isfinite(offset_m)) throw std::invalid_argument("plant: payload offset must be finite");
  Impl& m = *impl_;
  if (m.payload) throw std::logic_error("plant: a payload is already attached");
  const Eigen::Isometry3d flange = flange_pose();
  const Eigen::Vector3d at = flange * Eigen::Vector3d(0.0, 0.0, offset_m);
  dBodyID body = dBodyCreate(m.world);
  dMass mass;
  dMassSetSphereTotal(&mass, mass_kg, 0.03);
  dBodySetMass(body, &mass);
  dBodySetGyroscopicMode(body, 0);  // as the links (build())
  dBodySetPosition(body, at.x(), at.y(), at.z());
  dMatrix3 r;
  for (int a = 0; a < 3; ++a) {
    for (int c = 0; c < 3; ++c) r[4 * a + c] = flange.linear()(a, c);
    r[4 * a + 3] = 0.0;
  }
  dBodySetRotation(body, r);
  dBodyID last = m.bodies.back();
  dVector3 v;
  dBodyGetPointVel(last, at.x(), at.y(), at.z(), v);
  dBodySetLinearVel(body, v[0], v[1], v[2]);
  const dReal* w = dBodyGetAngularVel(last);
  dBodySetAngularVel(body, w[0], w[1], w[2]);
  dJointID weld = dJointCreateFixed(m.world, nullptr);
  dJointAttach(weld, body, last);
  dJointSetFixed(weld);
  m.payload = body;
}

bool Plant::has_payload() const { return impl_->payload != nullptr; }

namespace {
// The moving bodies whose energy counts: the links and, once attached, the payload.
std::vector<dBodyID> energy_bodies(const std::vector<dBodyID>& links, dBodyID payload) {
  std::vector<dBodyID> all = links;
  if (payload) all.push_back(payload);
  return all;
}
}  // namespace

double Plant::kinetic_energy() const {
  double e = 0.0;
  for (dBodyID b : energy_bodies(impl_->bodies, impl_->payload)) {
    dMass m;
    dBodyGetMass(b, &m);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    const dReal* r = dBodyGetRotation(b);
    Eigen::Matrix3d rot, inertia;
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) {
        rot(a, c) = r[4 * a + c];
        inertia(a, c) = m.I[4 * a + c];
      }
    const Eigen::Vector3d wv(w[0], w[1], w[2]);
    const Eigen::Vector3d wb = rot.transpose() * wv;
    e += 0.5 * m.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.5 * wb.dot(inertia * wb);
  }
  return e;
}

double Plant::potential_energy() const {
  double e = 0.0;
  for (dBodyID b : energy_bodies(impl_->bodies, impl_->payload)) {
    dMass m;
    dBodyGetMass(b, &m);
    const dReal* p = dBodyGetPosition(b);
    e -= m.mass * impl_->cfg.gravity.dot(Eigen::Vector3d(p[0], p[1], p[2]));
  }
  return e;
}

}  // namespace maif::plant
