/* The C interface (maif/maif.h) in a closed loop against the simulated Panda, written in C99 as a
 * firmware or libfranka control loop would use it:
 *   c_closed_loop paif|bpc|maif [seconds]
 * From the paper's home pose to its first goal; prints the final joint error and exits 0 only when
 * every joint ends within 0.02 rad (1.15 degrees) of the goal. The controller's memory is one block
 * the caller provides (here from malloc, aligned by hand; a firmware would use a static buffer). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maif/maif.h"
#include "plant_c.h"
#ifdef MAIF_EXAMPLE_HAS_MVAE128
#include "maif/model/mvae128.h"
#endif

static const double home_q[7] = {0, 0, 0, -0.0698, 0, 0, 0};
static const float goal_q[7] = {1.0f, 0.5f, 0.0f, -2.0f, 0.0f, 2.5f, 0.0f};

/* `size` bytes aligned to `align` inside a malloc block (*owner is what to free). */
static void* aligned_block(size_t size, size_t align, void** owner) {
  unsigned char* raw = (unsigned char*)malloc(size + align);
  uintptr_t p;
  *owner = raw;
  if (!raw) return NULL;
  p = (uintptr_t)raw;
  p = (p + align - 1) / align * align;
  return (void*)p;
}

static void read_sensors(const maif_test_plant* plant, maif_sensors* s) {
  double q[7], qdot[7];
  int i;
  maif_test_plant_sensors(plant, q, qdot);
  for (i = 0; i < 7; ++i) {
    s->q[i] = (float)q[i];
    s->qdot[i] = (float)qdot[i];
  }
}

static int fail(const char* what, maif_error e) {
  fprintf(stderr, "c_closed_loop: %s: %s\n", what, maif_error_string(e));
  return 1;
}

int main(int argc, char** argv) {
  const char* which = argc > 1 ? argv[1] : "paif";
  const double seconds = argc > 2 ? atof(argv[2]) : 6.0;
  const long steps = (long)(seconds * 1000.0);
  maif_limits limits;
  maif_sensors s;
  maif_test_plant* plant;
  void* owner = NULL;
  void* memory;
  maif_paif* paif = NULL;
  maif_bpc* bpc = NULL;
  maif_maif* maif = NULL;
  maif_error e;
  long k, faults = 0, limited = 0;
  double worst = 0.0, tau[7];
  int i;

  if (strcmp(which, "paif") != 0 && strcmp(which, "bpc") != 0 && strcmp(which, "maif") != 0) {
    fprintf(stderr, "usage: c_closed_loop paif|bpc|maif [seconds]\n");
    return 2;
  }
  plant = maif_test_plant_create(home_q);
  if (!plant) return 1;
  maif_limits_panda(&limits);
  read_sensors(plant, &s);

  if (strcmp(which, "paif") == 0) {
    maif_paif_params p;
    maif_paif_default_params(&p);
    memory = aligned_block(maif_paif_size(), maif_paif_align(), &owner);
    e = maif_paif_init(memory, maif_paif_size(), &p, &limits, &paif);
    if (e != MAIF_OK) return fail("maif_paif_init", e);
    e = maif_paif_reset(paif, &s);
    if (e != MAIF_OK) return fail("maif_paif_reset", e);
  } else if (strcmp(which, "bpc") == 0) {
    maif_bpc_params p;
    maif_bpc_default_params(&p);
    p.goal_time_constant = 0.2f; /* a smooth goal, as libfranka's motion generators give (bpc.hpp) */
    memory = aligned_block(maif_bpc_size(), maif_bpc_align(), &owner);
    e = maif_bpc_init(memory, maif_bpc_size(), &p, &limits, &bpc);
    if (e != MAIF_OK) return fail("maif_bpc_init", e);
    e = maif_bpc_reset(bpc, &s);
    if (e != MAIF_OK) return fail("maif_bpc_reset", e);
  } else {
#ifdef MAIF_EXAMPLE_HAS_MVAE128
    const maif_model* model = &maif_model_mvae128;
    maif_maif_params p;
    maif_model_info info;
    maif_maif_model_info_get(model, &info);
    maif_maif_tuned_params(model, &p, 0.001f);
    memory = aligned_block(maif_maif_size(model), maif_maif_align(model), &owner);
    e = maif_maif_init(model, memory, maif_maif_size(model), &p, &limits, &maif);
    if (e != MAIF_OK) return fail("maif_maif_init", e);
    /* No camera in this example: z0 from the joint encoder, 300 warm-up iterations. */
    e = maif_maif_reset(maif, &s, NULL, 300);
    if (e != MAIF_OK) return fail("maif_maif_reset", e);
    printf("c_closed_loop: MAIF with model %s (weights sha256 %.12s...), %lu-byte block\n", info.name,
           info.weights_sha256, (unsigned long)maif_maif_size(model));
#else
    fprintf(stderr, "c_closed_loop: this build links no trained MAIF model\n");
    return 2;
#endif
  }

  for (k = 0; k < steps; ++k) {
    uint32_t fault;
    float torque[7];
    read_sensors(plant, &s);
    if (paif || bpc) {
      maif_output out;
      e = paif ? maif_paif_step(paif, &s, goal_q, &out) : maif_bpc_step(bpc, &s, goal_q, &out);
      fault = out.fault;
      memcpy(torque, out.torque, sizeof torque);
    } else {
      maif_maif_output out;
      e = maif_maif_step(maif, &s, NULL, goal_q, NULL, 0, &out);
      fault = out.fault;
      memcpy(torque, out.torque, sizeof torque);
    }
    if (e != MAIF_OK) return fail("step", e);
    faults += (fault & MAIF_FAULT_MASK) != 0;
    limited += (fault & (MAIF_LIMIT_SATURATED | MAIF_LIMIT_RATE)) != 0;
    for (i = 0; i < 7; ++i) tau[i] = torque[i]; /* gravity excluded: the plant adds it, as the robot does */
    maif_test_plant_step(plant, tau);
  }

  read_sensors(plant, &s);
  for (i = 0; i < 7; ++i) {
    const double err = fabs((double)s.q[i] - (double)goal_q[i]);
    if (err > worst) worst = err;
  }
  printf("c_closed_loop: %s, %.1f s: worst final joint error %.4f rad, %ld fault steps, %ld limited steps\n", which,
         seconds, worst, faults, limited);
  maif_test_plant_destroy(plant);
  free(owner);
  return worst <= 0.02 && faults == 0 ? 0 : 1;
}
