// maif_timing.hpp for PAIF and BPC (float), in the same closed loop as the MAIF rows.
#include <array>
#include <chrono>

#include "bench_sensors.hpp"
#include "maif/kernel/bpc.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/paif.hpp"
#include "maif_timing.hpp"

namespace maif::bench {
namespace {

using Clock = std::chrono::steady_clock;
using namespace maif::kernel;

template <class Controller>
StepTimes time_baseline(const Controller& controller, int steps, double& checksum) {
  typename Controller::State state;
  DecoupledJoints plant;
  controller.reset(state, sensors_of(plant));
  StepTimes times;
  times.wall_us.reserve(static_cast<std::size_t>(steps));
  for (int k = -2000; k < steps; ++k) {
    const JointSensors<float, 7> sensors = sensors_of(plant);
    const auto goal = goal_at(k + 2000);
    const auto t0 = Clock::now();
    const auto out = controller.step(state, sensors, goal);
    const auto t1 = Clock::now();
    if (k >= 0) times.wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    std::array<double, 7> tau{};
    for (std::size_t i = 0; i < 7; ++i) tau[i] = static_cast<double>(out.torque[i]);
    plant.advance(tau);
    checksum += tau[0];
  }
  return times;
}

}  // namespace

StepTimes time_paif(int steps, double& checksum) {
  const Paif<float, 7> paif(PaifParameters<float, 7>{}, panda_joint_limits<float>());
  return time_baseline(paif, steps, checksum);
}

StepTimes time_bpc(int steps, double& checksum) {
  const Bpc<float, 7> bpc(libfranka_joint_impedance<float>(), panda_joint_limits<float>());
  return time_baseline(bpc, steps, checksum);
}

}  // namespace maif::bench
