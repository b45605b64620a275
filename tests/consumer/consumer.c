/* The installed C interface from C99: PAIF and the generated model's MAIF, 100 steps each. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maif/maif.h"
#include "maif/model/consumer_fixture.h"

/* A static block, aligned for any scalar type by the union (C99 has no alignas). */
static union {
  long double ld;
  long long ll;
  void* p;
  unsigned char bytes[4096];
} paif_memory;

int main(void) {
  maif_limits limits;
  maif_paif_params pp;
  maif_maif_params mp;
  maif_paif* paif = NULL;
  maif_maif* maif = NULL;
  maif_sensors s;
  maif_output out;
  maif_maif_output mout;
  maif_model_info info;
  const maif_model* model = &maif_model_consumer_fixture;
  const float goal[7] = {0.2f, 0.1f, 0.0f, -1.5f, 0.0f, 1.5f, 0.5f};
  void* block;
  int k, faults = 0;

  memset(&s, 0, sizeof s);
  maif_limits_panda(&limits);
  maif_paif_default_params(&pp);
  if (maif_paif_init(paif_memory.bytes, sizeof paif_memory.bytes, &pp, &limits, &paif) != MAIF_OK) return 1;
  if (maif_paif_reset(paif, &s) != MAIF_OK) return 1;
  for (k = 0; k < 100; ++k)
    if (maif_paif_step(paif, &s, goal, &out) != MAIF_OK || (out.fault & MAIF_FAULT_MASK)) ++faults;

  maif_maif_model_info_get(model, &info);
  maif_maif_default_params(model, &mp);
  block = malloc(maif_maif_size(model) + maif_maif_align(model));
  if (!block) return 1;
  {
    unsigned char* p = (unsigned char*)block;
    p += (maif_maif_align(model) - (size_t)p % maif_maif_align(model)) % maif_maif_align(model);
    if (maif_maif_init(model, p, maif_maif_size(model), &mp, &limits, &maif) != MAIF_OK) return 1;
  }
  if (maif_maif_reset(maif, &s, NULL, 10) != MAIF_OK) return 1;
  for (k = 0; k < 100; ++k)
    if (maif_maif_step(maif, &s, NULL, goal, NULL, 0, &mout) != MAIF_OK || (mout.fault & MAIF_FAULT_MASK)) ++faults;
  printf("consumer_c: PAIF torque[3] %.6f, MAIF (%s, %ux%u) torque[3] %.6f, %d faults\n", (double)out.torque[3],
         info.name, (unsigned)info.image_height, (unsigned)info.image_width, (double)mout.torque[3], faults);
  free(block);
  return faults == 0 ? 0 : 1;
}
