// The installed kernel from C++: the MAIF template over the generated model, no C interface.
#include <cstdio>
#include <memory>

#include "maif/kernel/kernel.hpp"
#include "maif/kernel/maif.hpp"
#include "maif/model/consumer_fixture.hpp"

int main() {
  using namespace maif::kernel;
  using Model = maif::model::consumer_fixture;
  const Maif<float, Model> maif(MaifParameters<float, Model>{}, panda_joint_limits<float>());
  auto state = std::make_unique<MaifState<float, Model>>();
  auto ws = std::make_unique<MaifWorkspace<float, Model>>();
  float z0[Model::latent_size] = {};
  const JointSensors<float, 7> sensors{};
  if (maif.reset(*state, z0, sensors).fault()) return 1;
  MaifOutput<float, Model> out{};
  for (int k = 0; k < 100; ++k) out = maif.step(*state, *ws, sensors, nullptr, MaifGoal<float, 7>{});
  std::printf("consumer_cpp: %s, step_count %u, torque[3] %.6f\n", std::string(Model::name).c_str(),
              static_cast<unsigned>(state->step_count), static_cast<double>(out.torque[3]));
  return out.status.fault() ? 1 : 0;
}
