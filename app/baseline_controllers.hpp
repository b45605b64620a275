#pragma once
// The controllers that need no learned model: zero torque, PAIF and BPC, each adapting its kernel
// (kernel/) to the loop's LoopController. Apart from make_controller (controllers.hpp) so that the
// parts of the app that only drive the arm (babbling, the closed loop's tests, the ThreadSanitizer
// tree) link without the generated MAIF model.
#include <memory>
#include <string>

#include "controllers.hpp"

namespace maif::app {

// "zero", "paif" or "bpc"; nullptr for any other name. Throws std::invalid_argument for an arm that is
// not 7-joint (PAIF and BPC) or options the kernel rejects.
std::unique_ptr<LoopController> make_baseline_controller(const std::string& name, const plant::ArmDescription& arm,
                                                         const ControllerOptions& options);

}  // namespace maif::app
