#include "plant_c.h"

#include <cstdio>
#include <exception>
#include <memory>

#include "maif/plant/arm_description.hpp"
#include "maif/plant/plant.hpp"

struct maif_test_plant {
  maif::plant::ArmDescription arm;
  std::unique_ptr<maif::plant::Plant> plant;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(7);
};

extern "C" {

maif_test_plant* maif_test_plant_create(const double q0[7]) {
  try {
    auto p = std::make_unique<maif_test_plant>();
    p->arm = maif::plant::load_shipped_arm();
    p->plant = std::make_unique<maif::plant::Plant>(p->arm, maif::plant::PlantConfig{});
    p->plant->reset(Eigen::Map<const Eigen::VectorXd>(q0, 7));
    return p.release();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maif_test_plant_create: %s\n", e.what());
    return nullptr;
  }
}

void maif_test_plant_destroy(maif_test_plant* plant) { delete plant; }

void maif_test_plant_sensors(const maif_test_plant* plant, double q[7], double qdot[7]) {
  const maif::plant::SensorReading& s = plant->plant->sensors();
  for (int i = 0; i < 7; ++i) {
    q[i] = s.q[i];
    qdot[i] = s.qdot[i];
  }
}

void maif_test_plant_step(maif_test_plant* plant, const double tau[7]) {
  for (int i = 0; i < 7; ++i) plant->tau[i] = tau[i];
  plant->plant->step(plant->tau);
}

}  // extern "C"
