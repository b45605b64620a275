/* maif.h: the C interface of the maif controller kernels (C99 and C++).
 *
 * Three torque controllers for a 7-joint arm, each run at a fixed control period:
 *   PAIF  Pezzato's proprioceptive active-inference controller   (maif/kernel/paif.hpp)
 *   BPC   the Panda's joint impedance law, libfranka's gains       (maif/kernel/bpc.hpp)
 *   MAIF  the multimodal VAE active-inference controller over a model baked in at build time
 *         by maif-codegen (maif/kernel/maif.hpp; a maif_model descriptor per generated model)
 *
 * Memory: the caller owns it. Ask maif_X_size() and maif_X_align(), hand a block at least that large
 * and that aligned to maif_X_init(), which builds the controller, its state and (MAIF) its workspace
 * inside it and returns a handle into the block. Nothing here allocates, throws, reads a global or
 * needs a constructor to run before main; every function is reentrant on distinct blocks. A block
 * may be static, on the heap, or in a linker section; it must not be copied after init (re-init it).
 *
 * Scalars are float (IEEE binary32): q rad, qdot rad/s, torques N m, images [0,1] row-major H x W.
 * Torques exclude gravity compensation (libfranka's convention: the robot adds it), and leave
 * through the kernels' shared safety stage: saturated to +-tau_max, rate-limited to dtau_max, and on
 * a non-finite input or an overflow the last safe torque is held and a fault bit is set.
 *
 * Sequence per controller:  init -> reset(first sensors) -> step every period -> ... (reset again to
 * restart). step before reset returns MAIF_E_NOT_RESET and leaves the output's torque at 0.
 */
#ifndef MAIF_MAIF_H
#define MAIF_MAIF_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MAIF_ABI_VERSION 2 /* 2: maif_model_info.joint_noise_input, maif_maif_reset_with_noise */
#define MAIF_JOINTS 7

/* What a call returns. Only MAIF_OK means the call did its work; a step that ran but held the
 * torque because of a fault returns MAIF_OK with the fault bits set in the output's fault word. */
typedef enum maif_error {
  MAIF_OK = 0,
  MAIF_E_NULL = 1,             /* a required pointer argument was NULL */
  MAIF_E_ALIGNMENT = 2,        /* memory not aligned to maif_X_align() */
  MAIF_E_SIZE = 3,             /* memory smaller than maif_X_size() */
  MAIF_E_PARAMETERS = 4,       /* parameters rejected: maif_X_params_check() says why */
  MAIF_E_LIMITS = 5,           /* limits rejected: maif_limits_check() says why */
  MAIF_E_NOT_INITIALISED = 6,  /* the handle is not a block built by maif_X_init() */
  MAIF_E_NOT_RESET = 7,        /* step before a successful reset */
  MAIF_E_NON_FINITE = 8,       /* reset with a non-finite sensor value or image: not started */
  MAIF_E_VERSION = 9           /* the model's descriptor was built for another MAIF_ABI_VERSION */
} maif_error;

/* One line describing an error code (static storage; never NULL). */
const char* maif_error_string(maif_error error);

/* The fault word of a step's output. Bits 0-7 are faults: the law did not run, the last safe torque
 * was held. Bits 8-15 say a limit acted on a command that was otherwise fine. */
#define MAIF_FAULT_NON_FINITE_INPUT 0x1u   /* a sensor value, the goal or an image was NaN/Inf */
#define MAIF_FAULT_NON_FINITE_COMMAND 0x2u /* finite inputs, but the law overflowed */
#define MAIF_FAULT_MASK 0xffu
#define MAIF_LIMIT_SATURATED 0x100u        /* a joint's command was clipped to +-tau_max */
#define MAIF_LIMIT_RATE 0x200u             /* a joint's change was clipped to +-dtau_max * dt */

typedef struct maif_sensors {
  float q[MAIF_JOINTS];    /* measured joint angles, rad */
  float qdot[MAIF_JOINTS]; /* measured joint velocities, rad/s */
} maif_sensors;

typedef struct maif_limits {
  float tau_max[MAIF_JOINTS];  /* |tau| <= tau_max, N m */
  float dtau_max[MAIF_JOINTS]; /* |d tau/dt| <= dtau_max, N m/s */
} maif_limits;

/* The Franka Panda's datasheet limits (87/12 N m, 1000 N m/s). */
void maif_limits_panda(maif_limits* limits);
/* NULL when usable (finite, > 0), else a one-line reason. */
const char* maif_limits_check(const maif_limits* limits);

typedef struct maif_output {
  float torque[MAIF_JOINTS]; /* to apply for the next period, N m, gravity excluded */
  uint32_t fault;            /* MAIF_FAULT_* and MAIF_LIMIT_* bits */
  float free_energy;         /* BPC: 0 */
} maif_output;

/* ---- PAIF ---- */
typedef struct maif_paif_params {
  float var_q[MAIF_JOINTS], var_qdot[MAIF_JOINTS], var_mu[MAIF_JOINTS], var_muprime[MAIF_JOINTS];
  float k_mu, k_a, dt;
  int32_t hold_action_at_limits; /* nonzero: integrator clamping at the limits */
} maif_paif_params;
typedef struct maif_paif maif_paif; /* opaque, lives in the caller's block */

void maif_paif_default_params(maif_paif_params* params); /* Pezzato's Gazebo gains at 1 kHz */
const char* maif_paif_params_check(const maif_paif_params* params);
size_t maif_paif_size(void);
size_t maif_paif_align(void);
maif_error maif_paif_init(void* memory, size_t size, const maif_paif_params* params, const maif_limits* limits,
                          maif_paif** handle);
maif_error maif_paif_reset(maif_paif* handle, const maif_sensors* initial);
maif_error maif_paif_step(maif_paif* handle, const maif_sensors* sensors, const float goal[MAIF_JOINTS],
                          maif_output* out);

/* ---- BPC ---- */
typedef struct maif_bpc_params {
  float stiffness[MAIF_JOINTS]; /* K, N m/rad */
  float damping[MAIF_JOINTS];   /* D, N m s/rad */
  float dt;                     /* s */
  float goal_time_constant;     /* s; > 0: the goal is first-order filtered */
} maif_bpc_params;
typedef struct maif_bpc maif_bpc;

void maif_bpc_default_params(maif_bpc_params* params); /* libfranka joint_impedance_control gains */
const char* maif_bpc_params_check(const maif_bpc_params* params);
size_t maif_bpc_size(void);
size_t maif_bpc_align(void);
maif_error maif_bpc_init(void* memory, size_t size, const maif_bpc_params* params, const maif_limits* limits,
                         maif_bpc** handle);
maif_error maif_bpc_reset(maif_bpc* handle, const maif_sensors* initial);
maif_error maif_bpc_step(maif_bpc* handle, const maif_sensors* sensors, const float goal[MAIF_JOINTS],
                         maif_output* out);

/* ---- MAIF, over a model baked in at build time ----
 * Each generated model's C library (CMake: maif_add_c_model) defines one read-only descriptor,
 * declared in its generated header "maif/model/<ident>.h":   extern const maif_model maif_model_<ident>;
 * Pass its address to the functions below; a binary may link several models. */
typedef struct maif_model maif_model; /* opaque, constant, in read-only memory */

typedef struct maif_model_info {
  const char* name;           /* the generated model's C++ name */
  const char* architecture;   /* e.g. "mvae128" */
  const char* weights_sha256; /* SHA-256 (hex) of the weights file it was generated from */
  uint32_t image_height, image_width, latent_size;
  int32_t joint_noise_input;  /* 1: the model's joint encoder reads the joint sensors' noise std at reset
                                 (the precision fusion: pass it to maif_maif_reset_with_noise); 0: the
                                 paper's sum fusion, which has no such input */
} maif_model_info;

#define MAIF_PIXEL_STD_MASK 0         /* w_p = sqrt(Sigma_v,p) / visual_mask_scale (the paper's code) */
#define MAIF_PIXEL_INVERSE_VARIANCE 1 /* w_p = 1 / max(Sigma_v,p, var_v_min) (the paper's text) */

typedef struct maif_maif_params {
  float k_q, k_v, z_rate;
  float var_q[MAIF_JOINTS];
  int32_t pixel_weighting; /* MAIF_PIXEL_* */
  float visual_mask_scale, var_v_min;
  int32_t visual_period;   /* image terms every visual_period-th step, >= 1 */
  int32_t visual_slices;   /* one frame's visual work spread over this many steps, 1 .. visual_period (0 reads
                              as 1: unsliced); with k_a_v = 0 only. Sliced, the image and goal_image passed on
                              the step that starts a frame's work are read on the later steps of it too: keep
                              them unchanged until the step whose output has visual_updated set */
  float k_a_v;
  float var_qdot[MAIF_JOINTS], var_mu[MAIF_JOINTS], var_muprime[MAIF_JOINTS];
  float k_mu, k_a, dt;
  int32_t hold_action_at_limits;
} maif_maif_params;
typedef struct maif_maif maif_maif;

typedef struct maif_maif_output {
  float torque[MAIF_JOINTS];
  uint32_t fault;
  float free_energy;
  float mu[MAIF_JOINTS];       /* g_q(z) before this step's update, rad */
  float mu_prime[MAIF_JOINTS]; /* after the update, rad/s */
  float image_error;           /* mean squared sensed-image error this step (0 without one) */
  float goal_image_error;      /* mean squared goal-image error this step (0 without one) */
  int32_t visual_updated;      /* the visual decoder ran this step */
} maif_maif_output;

/* All of these return 0 / NULL / MAIF_E_NULL when model is NULL, and treat a model built against another
 * MAIF_ABI_VERSION (a model library from another release) as unusable: no info or parameters, size 0,
 * params_check says why, init returns MAIF_E_VERSION. */
void maif_maif_model_info_get(const maif_model* model, maif_model_info* info);
void maif_maif_default_params(const maif_model* model, maif_maif_params* params); /* the paper's, dt 1 ms */
void maif_maif_tuned_params(const maif_model* model, maif_maif_params* params, float dt); /* the tuned set */
const char* maif_maif_params_check(const maif_model* model, const maif_maif_params* params);
/* Bytes of a block: controller, state, and one workspace region the encoders use at reset and the
 * decoders afterwards. */
size_t maif_maif_size(const maif_model* model);
size_t maif_maif_align(const maif_model* model);
maif_error maif_maif_init(const maif_model* model, void* memory, size_t size, const maif_maif_params* params,
                          const maif_limits* limits, maif_maif** handle);
/* Start-up: z0 from the model's encoders on (initial->q, image) (image may be NULL: joints only),
 * then warm_up_iterations belief updates on the sensory terms (the paper: 300). */
maif_error maif_maif_reset(maif_maif* handle, const maif_sensors* initial, const float* image,
                           uint32_t warm_up_iterations);
/* The same, telling a precision-fusion model (maif_model_info.joint_noise_input) the joint sensors'
 * noise std in rad (what an integrator knows of its encoders; 0: clean, as maif_maif_reset), which
 * weighs the joints against the image in z0; a sum-fusion model ignores it. joint_noise_sd must be
 * finite and >= 0, else MAIF_E_PARAMETERS (not started). */
maif_error maif_maif_reset_with_noise(maif_maif* handle, const maif_sensors* initial, const float* image,
                                      uint32_t warm_up_iterations, float joint_noise_sd);
/* image: the latest camera frame or NULL; goal_image: NULL for no visual goal; new_frame: nonzero
 * when the frame arrived since the last step. */
maif_error maif_maif_step(maif_maif* handle, const maif_sensors* sensors, const float* image,
                          const float goal_q[MAIF_JOINTS], const float* goal_image, int new_frame,
                          maif_maif_output* out);

#ifdef __cplusplus
}
#endif

#endif /* MAIF_MAIF_H */
