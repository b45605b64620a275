#pragma once
// maif::kernel — the controllers that run inside the 1 kHz loop, written so they could run on a
// microcontroller: class templates over the scalar T (float, double, or a fixed-point type) and the
// joint count N, standard library only, no heap, no exceptions, no RTTI, no virtual calls, no float
// literals (constants are written T(...)).
//
// Every controller has the same shape (the MAIF kernel follows it):
//   - a Parameters struct (gains, dt) with documented defaults and a parameters_error() check;
//   - a caller-owned State struct of fixed size (beliefs, integrators, the safety stage's memory);
//   - a const controller object built from (parameters, JointLimits), with
//       SafetyStatus reset(State&, const JointSensors&)
//       Output       step(State&, const JointSensors&, const JointVector& goal)
//     where Output derives from ControlOutput {torque, status}.
//   - every torque leaves through TorqueSafety (saturation, rate limit, hold on non-finite input).
//
// Files:
//   joint_types.hpp     JointVector, JointSensors, filled(), all_finite()
//   joint_limits.hpp    JointLimits, panda_joint_limits(), limits_error()
//   control_output.hpp  SafetyStatus, ControlOutput
//   torque_safety.hpp   SafetyState, TorqueSafety: the shared safety stage and its contract
//   paif.hpp            Paif: Pezzato's proprioceptive active-inference controller (+ free energy)
//   bpc.hpp             Bpc: the Panda's built-in joint impedance law (libfranka gains)
//   scalar_formats.hpp  StepConstant<T>, IntegratorScalar<T>, multiply_as: the formats besides T
// and, for fixed point (not included here):
//   fixed_point.hpp     Fixed<Storage, F>: the Q-format type (sticky overflow marker, sqrt/exp/tanh)
//   q_formats.hpp       Q15_16, Q7_24, Q4_27 and the table of which quantity uses which
// and, not included here because they need a generated model (maif-codegen) as their Model argument:
//   layer_desc.hpp      the layer vocabulary (shared with the generated models and the trainer) and the
//                       packed layout of a transposed convolution's weights
//   model.hpp           the model contract as concepts (MaifModel, MaifStartupModel)
//   decoder_layers.hpp  one decoder layer's forward pass and input-VJP (reference and fast paths)
//   int16_rows.hpp      a big FC layer's weights as int16 rows (maif-codegen --fc-int16-rows: flash)
//   decoder.hpp         a whole decoder over a generated model's layer list, with its workspace
//   encoder.hpp         the start-up estimate of z with the model's encoders
//   maif_parameters.hpp MaifParameters (the paper's defaults) and MaifTuning (the one tuned set)
//   maif.hpp            Maif: the multimodal VAE active-inference controller (Algorithm 1)
//   maif_fixed.hpp      Maif<Fixed, QuantizedModel>: the MAIF step entirely in integers
//   quantized_layers.hpp one decoder layer in integers (maif-codegen --quantize int16|int8 weights)
//   quantized_decoder.hpp a whole quantised decoder in integers, with its workspace
//   sliced_decoder.hpp  a decoder's forward, pixel stage and VJP as resumable work units (visual_slices)
//   quantized_sliced_decoder.hpp the same units in integers (the fixed-point MAIF's sliced pathway)
// and the C interface over all three (maif/maif.h, C99; implemented in kernel/c_abi/, one library per
// generated model), which places controller, state and workspace in one caller-provided block.
// build_checks.hpp (included by every header) refuses -ffast-math and -ffinite-math-only.
// Nothing in kernel/ includes nets/, plant_ode/ or app/.
#include "maif/kernel/bpc.hpp"
#include "maif/kernel/control_output.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/paif.hpp"
#include "maif/kernel/scalar_formats.hpp"
#include "maif/kernel/torque_safety.hpp"
