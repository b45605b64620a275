#include "baseline_controllers.hpp"

#include <stdexcept>

#include "maif/kernel/bpc.hpp"
#include "maif/kernel/paif.hpp"

namespace maif::app {
namespace {

constexpr std::size_t kJoints = 7;
using Sensors = kernel::JointSensors<double, kJoints>;
using Vector = kernel::JointVector<double, kJoints>;

Sensors to_kernel(const plant::SensorReading& s) {
  Sensors k;
  for (std::size_t i = 0; i < kJoints; ++i) {
    k.q[i] = s.q(static_cast<Eigen::Index>(i));
    k.qdot[i] = s.qdot(static_cast<Eigen::Index>(i));
  }
  return k;
}

Vector to_kernel(const Eigen::VectorXd& v) {
  Vector k;
  for (std::size_t i = 0; i < kJoints; ++i) k[i] = v(static_cast<Eigen::Index>(i));
  return k;
}

void from_kernel(const Vector& v, Eigen::VectorXd& out) {
  out.resize(kJoints);
  for (std::size_t i = 0; i < kJoints; ++i) out(static_cast<Eigen::Index>(i)) = v[i];
}

// The Panda's actuator limits, read from the URDF the plant uses (effort; rate from the datasheet).
kernel::JointLimits<double, kJoints> limits_of(const plant::ArmDescription& arm, const ControllerOptions& o) {
  kernel::JointLimits<double, kJoints> l = kernel::panda_joint_limits<double>();
  for (std::size_t i = 0; i < kJoints; ++i) l.tau_max[i] = arm.joints[i].effort * o.tau_max_scale;
  if (const char* e = kernel::limits_error(l)) throw std::invalid_argument(e);
  return l;
}

class ZeroTorque final : public LoopController {
 public:
  void reset(const plant::SensorReading&, const Vision&) override {}
  bool step(const plant::SensorReading& s, const Eigen::VectorXd&, const Vision&, Eigen::VectorXd& tau) override {
    tau.setZero(s.q.size());
    return false;
  }
};

class PaifController final : public LoopController {
 public:
  PaifController(const plant::ArmDescription& arm, const ControllerOptions& o)
      : paif_(parameters(o), limits_of(arm, o)) {}
  void reset(const plant::SensorReading& s, const Vision&) override {
    paif_.reset(state_, to_kernel(s));
    from_kernel(state_.mu, belief_.mu);
  }
  bool step(const plant::SensorReading& s, const Eigen::VectorXd& goal, const Vision&, Eigen::VectorXd& tau) override {
    const auto out = paif_.step(state_, to_kernel(s), to_kernel(goal));
    belief_.free_energy = out.free_energy;
    from_kernel(state_.mu, belief_.mu);
    from_kernel(out.torque, tau);
    return out.status.fault();
  }
  const BeliefView* belief() const override { return &belief_; }

 private:
  static kernel::PaifParameters<double, kJoints> parameters(const ControllerOptions& o) {
    kernel::PaifParameters<double, kJoints> p;
    p.dt = o.dt_s;
    if (const char* e = kernel::parameters_error(p)) throw std::invalid_argument(e);
    return p;
  }
  kernel::Paif<double, kJoints> paif_;
  kernel::PaifState<double, kJoints> state_{};
  BeliefView belief_;
};

class BpcController final : public LoopController {
 public:
  BpcController(const plant::ArmDescription& arm, const ControllerOptions& o) : bpc_(parameters(o), limits_of(arm, o)) {}
  void reset(const plant::SensorReading& s, const Vision&) override { bpc_.reset(state_, to_kernel(s)); }
  bool step(const plant::SensorReading& s, const Eigen::VectorXd& goal, const Vision&, Eigen::VectorXd& tau) override {
    const auto out = bpc_.step(state_, to_kernel(s), to_kernel(goal));
    from_kernel(out.torque, tau);
    return out.status.fault();
  }

 private:
  static kernel::BpcParameters<double, kJoints> parameters(const ControllerOptions& o) {
    auto p = kernel::libfranka_joint_impedance<double>();
    p.dt = o.dt_s;
    p.goal_time_constant = o.bpc_goal_time_constant_s;
    if (const char* e = kernel::parameters_error(p)) throw std::invalid_argument(e);
    return p;
  }
  kernel::Bpc<double, kJoints> bpc_;
  kernel::BpcState<double, kJoints> state_{};
};

}  // namespace

std::unique_ptr<LoopController> make_baseline_controller(const std::string& name, const plant::ArmDescription& arm,
                                                         const ControllerOptions& options) {
  if (name == "zero") return std::make_unique<ZeroTorque>();
  if (name != "paif" && name != "bpc") return nullptr;
  if (arm.dof() != static_cast<int>(kJoints))
    throw std::invalid_argument("controller '" + name + "' drives a 7-joint arm; the URDF has " +
                                std::to_string(arm.dof()) + " joints");
  if (name == "paif") return std::make_unique<PaifController>(arm, options);
  return std::make_unique<BpcController>(arm, options);
}

}  // namespace maif::app
