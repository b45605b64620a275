/* A C view of the simulated Panda (maif::plant::Plant, default configuration: libfranka's torque
 * interface, so the plant adds gravity compensation to the commanded torque), for the C example of
 * the controller interface. Test support, not part of the kernel. */
#ifndef MAIF_TEST_PLANT_C_H
#define MAIF_TEST_PLANT_C_H
#ifdef __cplusplus
extern "C" {
#endif

typedef struct maif_test_plant maif_test_plant;

/* The Panda at rest at q0 (7 angles, rad); NULL with a message on stderr if that fails. */
maif_test_plant* maif_test_plant_create(const double q0[7]);
void maif_test_plant_destroy(maif_test_plant* plant);
/* The measured joint angles and velocities now. */
void maif_test_plant_sensors(const maif_test_plant* plant, double q[7], double qdot[7]);
/* Applies tau (7 values, N m, gravity excluded) for one 1 ms control period. */
void maif_test_plant_step(maif_test_plant* plant, const double tau[7]);

#ifdef __cplusplus
}
#endif
#endif
