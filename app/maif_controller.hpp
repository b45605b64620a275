#pragma once
// The MAIF controller in the loop: the kernel (kernel/maif.hpp) with the shipped model compiled in
// (maif_runtime.hpp), plus what runs outside the real-time step: the start-up encoding of the first
// (q, I) into z with the model's compiled-in encoders, the warm-up iterations, and the camera frames
// and goal images the loop hands over. No weights file is read at run time.
#include <memory>
#include <string>

#include "controllers.hpp"

namespace maif::app {

bool maif_available();             // a trained model was compiled in
std::string maif_model_summary();  // name, architecture, SHA-256, decoder multiply-adds
// The camera the compiled-in model was trained on (plant::CameraConfig::supersampling; 1 without a
// model): the default camera of `maif sim`, `babble`, `render` and `report`, so that the frames the
// model sees come from the camera it learnt.
int model_camera_supersampling();
// Whether the arm the compiled-in model was trained on carried the Franka hand (false without a
// model): the default `--hand` of `maif sim`, `babble`, `render` and `report`, for the same reason.
bool model_hand();
// Throws std::invalid_argument on bad parameters.
std::unique_ptr<LoopController> make_maif_controller(const plant::ArmDescription& arm, const ControllerOptions& o);

}  // namespace maif::app
