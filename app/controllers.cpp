#include "controllers.hpp"

#include <stdexcept>

#include "baseline_controllers.hpp"
#include "maif_controller.hpp"

namespace maif::app {

const std::vector<ControllerInfo>& controllers() {
  static const std::vector<ControllerInfo> list = {
      {"zero", "zero torque; the robot still adds its gravity compensation", true},
      {"paif", "Pezzato et al.'s proprioceptive active inference, Gazebo gains", false},
      {"bpc", "the Panda's built-in joint impedance law, libfranka gains", true},
      {"maif", "the multimodal VAE active-inference controller (camera + joints), shipped model", false, true},
  };
  return list;
}

const ControllerInfo* find_controller(const std::string& name) {
  for (const auto& c : controllers())
    if (c.name == name) return &c;
  return nullptr;
}

bool controller_uses_camera(const std::string& name) {
  const ControllerInfo* c = find_controller(name);
  return c && c->uses_camera;
}

std::unique_ptr<LoopController> make_controller(const std::string& name, const plant::ArmDescription& arm,
                                                const ControllerOptions& options) {
  if (auto baseline = make_baseline_controller(name, arm, options)) return baseline;
  if (name == "maif") {
    if (arm.dof() != 7)
      throw std::invalid_argument("controller 'maif' drives a 7-joint arm; the URDF has " + std::to_string(arm.dof()) +
                                  " joints");
    return make_maif_controller(arm, options);
  }
  throw std::invalid_argument("unknown controller '" + name + "'");
}

}  // namespace maif::app
