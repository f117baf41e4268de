/* trajrt.h: the C API of trajrt (C99 and C++; a thin layer over trajrt/predictor.h).
 *
 *   trajrt_model* model = NULL;
 *   char err[256];
 *   if (trajrt_model_load("eth_vel.trajrt", &model, err, sizeof err) != TRAJRT_OK) { puts(err); return 1; }
 *   trajrt_predictor_options options = trajrt_predictor_options_default();
 *   trajrt_predictor* predictor = NULL;
 *   if (trajrt_predictor_create(model, &options, &predictor, err, sizeof err) != TRAJRT_OK) { ... }
 *   trajrt_agent_track agents[] = {{"ped-7", "PEDESTRIAN", 0, 8, states, 6, 0}};
 *   trajrt_scene scene = {0.4, agents, 1, NULL};
 *   trajrt_predict_request request = trajrt_predict_request_default();
 *   if (trajrt_predict(predictor, &scene, 7, &request) != TRAJRT_OK) puts(trajrt_predictor_last_error(predictor));
 *   float path[12 * 2];
 *   for (uint32_t a = 0; a < trajrt_predictor_num_agents(predictor); ++a)
 *     trajrt_predictor_get_most_likely(predictor, a, path, 12 * 2);
 *   trajrt_predictor_destroy(predictor);
 *   trajrt_model_destroy(model);
 *
 * Conventions
 *   - Names are trajrt_<object>_<verb>; objects are opaque handles created by
 *     trajrt_<object>_load/create and released by trajrt_<object>_destroy
 *     (destroy accepts NULL). Nothing else the library allocates is visible.
 *   - Every call that can fail returns a trajrt_status (TRAJRT_OK = 0). The message
 *     naming the problem is copied into the caller's (error, error_size) buffer
 *     for the calls that create a handle (NUL-terminated, truncated to fit; the
 *     buffer may be NULL), and is kept per predictor for the calls on one
 *     (trajrt_predictor_last_error).
 *   - No C++ exception crosses this boundary: the library catches everything and
 *     returns TRAJRT_INTERNAL.
 *   - Outputs are copied into caller-owned buffers by the trajrt_predictor_get_*
 *     accessors (each takes the buffer's capacity in elements and fails with
 *     TRAJRT_INVALID_ARGUMENT when it is too small). The copies stay valid for as
 *     long as the caller keeps them; what the accessors read is the result of the
 *     last successful trajrt_predict on that predictor.
 *   - Units: world metres in the caller's frame, seconds, float32 outputs,
 *     float64 inputs; arrays are row-major.
 *
 * Thread-safety
 *   - A trajrt_model is immutable once loaded: share it between threads and
 *     predictors freely. Predictors keep their model alive, so
 *     trajrt_model_destroy may come before the predictors' destroy.
 *   - One call at a time per trajrt_predictor (trajrt_predict, the accessors and
 *     trajrt_predictor_last_error included): it owns its working memory and its
 *     outputs. Use one predictor per thread.
 *
 * Memory: trajrt_predictor_create plans and allocates all working memory;
 * trajrt_predict allocates nothing on success.
 */
#ifndef TRAJRT_TRAJRT_H
#define TRAJRT_TRAJRT_H

#include <stddef.h>
#include <stdint.h>

#include "trajrt/export.h"
#include "trajrt/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------ status */

/* Mirrors trajrt::StatusCode (trajrt/status.h), same order and values. */
typedef enum trajrt_status {
  TRAJRT_OK = 0,
  TRAJRT_INVALID_ARGUMENT = 1,  /* the caller passed something unusable */
  TRAJRT_NOT_FOUND = 2,         /* a named thing does not exist (file, agent type) */
  TRAJRT_IO_ERROR = 3,          /* the OS refused (open, stat, mmap) */
  TRAJRT_CORRUPT_MODEL = 4,     /* the model file is malformed or inconsistent */
  TRAJRT_UNSUPPORTED = 5,       /* well-formed but this build cannot run it */
  TRAJRT_CAPACITY_EXCEEDED = 6, /* the request does not fit the configured limits */
  TRAJRT_INTERNAL = 7           /* a trajrt bug (or out of memory) */
} trajrt_status;

/* Stable lower-case name, e.g. "corrupt_model"; "unknown" for other values. Static storage. */
TRAJRT_API const char* trajrt_status_name(trajrt_status status);

/* ----------------------------------------------------------------- version */

/* TRAJRT_VERSION_STRING of the library actually linked, e.g. "0.1.0" (static storage). */
TRAJRT_API const char* trajrt_version(void);
/* TRAJRT_VERSION_NUMBER of the library actually linked (major * 10000 + minor * 100 + patch). */
TRAJRT_API uint32_t trajrt_version_number(void);

/* ------------------------------------------------------------------- model */

typedef struct trajrt_model trajrt_model;

/* Loads and checks a .trajrt file (verifier + semantic validation). On failure
 * *out is NULL and `error` (if not NULL) holds the message. */
TRAJRT_API trajrt_status trajrt_model_load(const char* path, trajrt_model** out, char* error, size_t error_size);
TRAJRT_API void trajrt_model_destroy(trajrt_model* model);

TRAJRT_API double trajrt_model_dt(const trajrt_model* model);                  /* seconds per step */
TRAJRT_API int32_t trajrt_model_prediction_horizon(const trajrt_model* model); /* PH steps */
/* N categorical latents of K values each; the decoder enumerates K^N joint modes
 * c = sum_n k_n K^(N-1-n) (the first latent varies slowest). N = 1, K = 25 for the
 * released models. */
TRAJRT_API int32_t trajrt_model_latent_k(const trajrt_model* model);    /* K values per latent */
TRAJRT_API int32_t trajrt_model_latent_n(const trajrt_model* model);    /* N latents */
TRAJRT_API int32_t trajrt_model_num_modes(const trajrt_model* model);   /* K^N joint modes */
TRAJRT_API int32_t trajrt_model_min_history(const trajrt_model* model); /* minimum_history_length */
/* Agent types the model predicts (e.g. "PEDESTRIAN"); name pointers live as long as the model. */
TRAJRT_API uint32_t trajrt_model_num_agent_types(const trajrt_model* model);
TRAJRT_API const char* trajrt_model_agent_type_name(const trajrt_model* model,
                                                    uint32_t index); /* NULL if out of range */
/* State row size of a node type of the environment (6 for PEDESTRIAN), -1 if unknown. */
TRAJRT_API int32_t trajrt_model_state_dim(const trajrt_model* model, const char* node_type);

/* --------------------------------------------------------------- predictor */

typedef struct trajrt_predictor trajrt_predictor;

/* Mirrors trajrt::PredictorOptions. Start from trajrt_predictor_options_default(). */
typedef struct trajrt_predictor_options {
  uint32_t max_agents;        /* agents in a scene (all types, neighbours included); default 256 */
  uint32_t max_neighbors;     /* neighbours of one agent across its edge types; default 64 */
  int32_t max_samples;        /* trajrt_predict_request.num_samples limit; default 2000 */
  int32_t threads;            /* decoder worker threads; default 1 */
  uint32_t decoder_tile_rows; /* rows (agent x mode/sample) one decoder pass holds; default 64 */
  const char* kernel_path;    /* NULL: fastest for this CPU; or "avx512", "avx2", "scalar" */
} trajrt_predictor_options;

TRAJRT_API trajrt_predictor_options trajrt_predictor_options_default(void);

/* Builds a predictor for `model` (which it keeps alive). options may be NULL (defaults). */
TRAJRT_API trajrt_status trajrt_predictor_create(const trajrt_model* model, const trajrt_predictor_options* options,
                                                 trajrt_predictor** out, char* error, size_t error_size);
TRAJRT_API void trajrt_predictor_destroy(trajrt_predictor* predictor);

/* Mirrors trajrt::Precision (trajrt/precision.h): the decoder's recurrent product. */
typedef enum trajrt_precision {
  TRAJRT_PRECISION_FP32 = 0, /* the goldens' contract (trajrt_predictor_create) */
  TRAJRT_PRECISION_BF16 = 1  /* opt-in, docs/results/bf16.md; fp32 where the CPU lacks avx512_bf16 */
} trajrt_precision;

/* trajrt_predictor_create with a decoder precision (a separate call so that
 * trajrt_predictor_options keeps its layout): a trajrt_precision value, taken as an
 * int32_t so that any other value is a clear invalid_argument, not an out-of-range enum. */
TRAJRT_API trajrt_status trajrt_predictor_create_with_precision(const trajrt_model* model,
                                                                const trajrt_predictor_options* options,
                                                                int32_t precision, trajrt_predictor** out, char* error,
                                                                size_t error_size);
/* The precision that runs: the one asked for, or FP32 where the kernel path has no bf16 product. */
TRAJRT_API trajrt_precision trajrt_predictor_precision(const trajrt_predictor* predictor);

/* The message of the last failed call on this predictor, "" after a success.
 * Valid until the next call on the predictor. */
TRAJRT_API const char* trajrt_predictor_last_error(const trajrt_predictor* predictor);
/* The kernel path in use ("avx512", "avx2" or "scalar"); static storage. */
TRAJRT_API const char* trajrt_predictor_kernel_path(const trajrt_predictor* predictor);
TRAJRT_API uint64_t trajrt_predictor_arena_bytes(const trajrt_predictor* predictor);

/* The online predictor (trajrt_online_predictor_*, below the outputs) streams frames
 * instead of whole scenes: trajrt/online_predictor.h describes its two encoder modes. */

/* ------------------------------------------------------------------- scene */

/* One tracked agent: mirrors trajrt::AgentTrack (trajrt/scene.h). The library
 * reads these only during trajrt_predict and keeps no pointer into them. */
typedef struct trajrt_agent_track {
  const char* id;         /* NUL-terminated, unique within the scene */
  const char* type;       /* a node type of the model's environment, e.g. "PEDESTRIAN" */
  int32_t first_timestep; /* scene timestep of states[0] */
  int32_t num_steps;      /* rows in `states` (contiguous timesteps) */
  const double* states;   /* num_steps x state_dim, row-major (PEDESTRIAN: x, y, vx, vy, ax, ay) */
  int32_t state_dim;      /* must equal the type's state size (trajrt_model_state_dim) */
  int32_t is_robot;       /* nonzero: the ego robot (at most one per scene) */
} trajrt_agent_track;

/* Mirrors trajrt::SceneMap: uint8 rasters [channels][size_x][size_y]; pixel = H * [x, y, 1]. */
typedef struct trajrt_scene_map {
  const uint8_t* data;
  int32_t channels;
  int32_t size_x;
  int32_t size_y;
  double homography[3][3];
} trajrt_scene_map;

typedef struct trajrt_scene {
  double dt;                        /* seconds per step; must match the model's */
  const trajrt_agent_track* agents; /* scene order (the neighbour order) */
  uint32_t num_agents;              /* at most the predictor's max_agents */
  const trajrt_scene_map* map;      /* NULL unless the model encodes a map */
} trajrt_scene;

/* ----------------------------------------------------------------- predict */

/* Mirrors trajrt::PredictRequest (trajrt/prediction.h); flags are 0 / nonzero. */
typedef struct trajrt_predict_request {
  int32_t most_likely;              /* argmax z, GMM mode fed back (default 1) */
  int32_t all_modes;                /* one path per latent mode + their controls */
  int32_t most_likely_distribution; /* per-step position Gaussians + controls of the most-likely path */
  int32_t full_distribution;        /* per-step mixture over all z */
  int32_t num_samples;              /* seeded samples, at most options.max_samples */
  uint64_t seed;
  int32_t keep_condition;      /* copy each agent's condition vector x */
  const uint32_t* only_agents; /* NULL: every eligible agent; else indices into scene.agents */
  uint32_t num_only_agents;
  int64_t deadline_us; /* time budget from the call's start, 0 = none: the most-likely path
                          always, then modes by p(z|x) until it is spent; modes not held
                          get pz 0 and NaN paths (trajrt_predictor_get_covered_mass) */
} trajrt_predict_request;

TRAJRT_API trajrt_predict_request trajrt_predict_request_default(void);

/* Predicts every agent of a predicted type present at scene timestep t (with at
 * least the model's minimum history). request may be NULL (defaults). On failure
 * the predictor holds no agents and stays usable; trajrt_predictor_last_error says why. */
TRAJRT_API trajrt_status trajrt_predict(trajrt_predictor* predictor, const trajrt_scene* scene, int32_t t,
                                        const trajrt_predict_request* request);

/* ----------------------------------------------------------------- outputs */
/* All read the last successful trajrt_predict; `a` is 0 .. num_agents - 1. An
 * index out of range, an output the request did not ask for, or a buffer with
 * fewer than the needed elements gives TRAJRT_INVALID_ARGUMENT. A trajrt_predict
 * that fails (rejected inputs included) leaves nothing to read: num_agents is 0 and
 * every get_* gives TRAJRT_INVALID_ARGUMENT until a predict succeeds. */

typedef struct trajrt_agent_info {
  uint32_t scene_index;                        /* index into trajrt_scene.agents */
  int32_t agent_type;                          /* index of trajrt_model_agent_type_name */
  int32_t most_likely_z;                       /* joint mode of the per-latent argmaxes of p(z|x) */
  int32_t full_distribution_in_position_space; /* nonzero: full distribution in metres, else pred_state */
} trajrt_agent_info;

typedef struct trajrt_gaussian2 { /* mean and covariance [[xx, xy], [xy, yy]] */
  float mu[2];
  float cov[4];
} trajrt_gaussian2;

typedef struct trajrt_control_gaussian { /* a decoder step's Gaussian in pred_state space */
  float mu[2];
  float log_sigma[2];
  float corr;
} trajrt_control_gaussian;

typedef struct trajrt_mixture_component {
  float log_weight; /* log p(z = c | x) of joint mode c (trajrt_predictor_get_pz) */
  trajrt_gaussian2 gaussian;
} trajrt_mixture_component;

TRAJRT_API uint32_t trajrt_predictor_num_agents(const trajrt_predictor* predictor);
TRAJRT_API int32_t trajrt_predictor_horizon(const trajrt_predictor* predictor); /* PH */
/* K means the values of one latent everywhere in this API: trajrt_model_latent_k and
 * trajrt_predictor_latent_k agree (5 for a model of N = 2 latents of K = 5 values), and
 * the joint modes that get_mode / get_pz / get_full_distribution index are num_modes = K^N. */
TRAJRT_API int32_t trajrt_predictor_latent_k(const trajrt_predictor* predictor);    /* K values per latent */
TRAJRT_API int32_t trajrt_predictor_latent_n(const trajrt_predictor* predictor);    /* N latents */
TRAJRT_API int32_t trajrt_predictor_num_modes(const trajrt_predictor* predictor);   /* K^N joint modes */
TRAJRT_API int32_t trajrt_predictor_num_samples(const trajrt_predictor* predictor); /* of the last predict */

TRAJRT_API trajrt_status trajrt_predictor_get_agent_info(trajrt_predictor* predictor, uint32_t a,
                                                         trajrt_agent_info* out);
/* p(z|x) of the joint modes: K^N floats, prod_n p(z_n = k_n | x) (for N = 1 the K
 * values of p(z|x)); renormalised over the modes held when a deadline left some out. */
TRAJRT_API trajrt_status trajrt_predictor_get_pz(trajrt_predictor* predictor, uint32_t a, float* out, size_t capacity);
/* The p(z|x) mass of the modes the last all-modes predict holds: 1 unless its deadline
 * (trajrt_predict_request.deadline_us) left modes out. */
TRAJRT_API trajrt_status trajrt_predictor_get_covered_mass(trajrt_predictor* predictor, uint32_t a, float* out);
/* p(z|x) per latent: N x K floats, row n the distribution of latent n (never pruned). */
TRAJRT_API trajrt_status trajrt_predictor_get_latent_pz(trajrt_predictor* predictor, uint32_t a, float* out,
                                                        size_t capacity);
/* Paths: PH x 2 floats (x, y per step). */
TRAJRT_API trajrt_status trajrt_predictor_get_most_likely(trajrt_predictor* predictor, uint32_t a, float* out,
                                                          size_t capacity);
TRAJRT_API trajrt_status trajrt_predictor_get_mode(trajrt_predictor* predictor, uint32_t a, int32_t k, float* out,
                                                   size_t capacity);
TRAJRT_API trajrt_status trajrt_predictor_get_sample(trajrt_predictor* predictor, uint32_t a, int32_t s, float* out,
                                                     size_t capacity);
/* PH Gaussians / control Gaussians. */
TRAJRT_API trajrt_status trajrt_predictor_get_most_likely_distribution(trajrt_predictor* predictor, uint32_t a,
                                                                       trajrt_gaussian2* out, size_t capacity);
TRAJRT_API trajrt_status trajrt_predictor_get_most_likely_controls(trajrt_predictor* predictor, uint32_t a,
                                                                   trajrt_control_gaussian* out, size_t capacity);
TRAJRT_API trajrt_status trajrt_predictor_get_mode_controls(trajrt_predictor* predictor, uint32_t a, int32_t k,
                                                            trajrt_control_gaussian* out, size_t capacity);
/* K^N components (one per joint mode) of step `step` (0 .. PH - 1). */
TRAJRT_API trajrt_status trajrt_predictor_get_full_distribution(trajrt_predictor* predictor, uint32_t a, int32_t step,
                                                                trajrt_mixture_component* out, size_t capacity);
/* The condition vector x of the agent's type: trajrt_predictor_condition_size floats. */
TRAJRT_API int32_t trajrt_predictor_condition_size(const trajrt_predictor* predictor,
                                                   uint32_t a); /* -1 if out of range */
TRAJRT_API trajrt_status trajrt_predictor_get_condition(trajrt_predictor* predictor, uint32_t a, float* out,
                                                        size_t capacity);

/* ---------------------------------------------------------- online predictor */

/* Streaming prediction (trajrt::OnlinePredictor): push the agents tracked at each step,
 * predict at the last one. Same conventions as trajrt_predictor: one call at a time per
 * handle, step and predict allocate nothing on success, a failed call leaves a message in
 * trajrt_online_predictor_last_error, and a failed predict leaves no outputs. */
typedef struct trajrt_online_predictor trajrt_online_predictor;

/* Mirrors trajrt::OnlineOptions. Start from trajrt_online_options_default(). */
typedef struct trajrt_online_options {
  int32_t incremental;        /* 0 (default): window encoder, equal to the offline predictor;
                                 nonzero: Trajectron++'s incremental online mode */
  uint32_t max_agents;        /* agents tracked at once, incl. those kept after leaving; default 256 */
  uint32_t max_neighbors;     /* neighbours of one agent across its edge types; default 64 */
  int32_t max_samples;        /* trajrt_predict_request.num_samples limit; default 100 */
  int32_t threads;            /* decoder threads; default 1 */
  uint32_t decoder_tile_rows; /* default 64 */
  uint32_t max_id_length;     /* bytes of an agent id; default 64 */
  const char* kernel_path;    /* NULL: fastest for this CPU */
} trajrt_online_options;

/* One agent of a frame: mirrors trajrt::FrameAgent. Either the full state row
 * (state_dim values) or, with state NULL, positions (and the heading for types with one). */
typedef struct trajrt_frame_agent {
  const char* id;      /* NUL-terminated, stable across steps */
  const char* type;    /* a node type of the model's environment */
  const double* state; /* NULL: positions only */
  int32_t state_dim;
  double x, y;      /* positions-only input, metres */
  double heading;   /* positions-only input for types with a heading, radians */
  int32_t is_robot; /* nonzero: the ego robot (not predicted) */
} trajrt_frame_agent;

TRAJRT_API trajrt_online_options trajrt_online_options_default(void);
/* Builds an online predictor for `model` (which it keeps alive). options may be NULL. */
TRAJRT_API trajrt_status trajrt_online_predictor_create(const trajrt_model* model, const trajrt_online_options* options,
                                                        trajrt_online_predictor** out, char* error, size_t error_size);
/* trajrt_online_predictor_create with a decoder precision, as trajrt_predictor_create_with_precision. */
TRAJRT_API trajrt_status trajrt_online_predictor_create_with_precision(const trajrt_model* model,
                                                                       const trajrt_online_options* options,
                                                                       int32_t precision, trajrt_online_predictor** out,
                                                                       char* error, size_t error_size);
/* The precision that runs (FP32 where the kernel path has no bf16 product). */
TRAJRT_API trajrt_precision trajrt_online_predictor_precision(const trajrt_online_predictor* predictor);
TRAJRT_API void trajrt_online_predictor_destroy(trajrt_online_predictor* predictor);
TRAJRT_API const char* trajrt_online_predictor_last_error(const trajrt_online_predictor* predictor);
/* The agents tracked at timestep t (the previous step's t + 1, any t >= 0 at first).
 * A bad frame changes nothing. The library keeps no pointer into `agents`. */
TRAJRT_API trajrt_status trajrt_online_predictor_step(trajrt_online_predictor* predictor, int32_t t,
                                                      const trajrt_frame_agent* agents, uint32_t num_agents);
/* Predicts at the last step; request may be NULL (defaults). Incremental mode refuses only_agents. */
TRAJRT_API trajrt_status trajrt_online_predictor_predict(trajrt_online_predictor* predictor,
                                                         const trajrt_predict_request* request);
/* The id of predicted agent `a` (NUL-terminated; capacity in bytes, id length + 1 needed). */
TRAJRT_API trajrt_status trajrt_online_predictor_get_agent_id(trajrt_online_predictor* predictor, uint32_t a, char* out,
                                                              size_t capacity);
/* The outputs of the last successful trajrt_online_predictor_predict: each is the
 * trajrt_predictor_* accessor of the same name (same arguments, sizes and errors);
 * agent_info.scene_index indexes the last step's agents. */
TRAJRT_API uint32_t trajrt_online_predictor_num_agents(const trajrt_online_predictor* predictor);
TRAJRT_API int32_t trajrt_online_predictor_horizon(const trajrt_online_predictor* predictor);
TRAJRT_API int32_t trajrt_online_predictor_latent_k(const trajrt_online_predictor* predictor);
TRAJRT_API int32_t trajrt_online_predictor_latent_n(const trajrt_online_predictor* predictor);
TRAJRT_API int32_t trajrt_online_predictor_num_modes(const trajrt_online_predictor* predictor);
TRAJRT_API int32_t trajrt_online_predictor_num_samples(const trajrt_online_predictor* predictor);
TRAJRT_API trajrt_status trajrt_online_predictor_get_agent_info(trajrt_online_predictor* predictor, uint32_t a,
                                                                trajrt_agent_info* out);
TRAJRT_API trajrt_status trajrt_online_predictor_get_pz(trajrt_online_predictor* predictor, uint32_t a, float* out,
                                                        size_t capacity);
TRAJRT_API trajrt_status trajrt_online_predictor_get_latent_pz(trajrt_online_predictor* predictor, uint32_t a,
                                                               float* out, size_t capacity);
TRAJRT_API trajrt_status trajrt_online_predictor_get_covered_mass(trajrt_online_predictor* predictor, uint32_t a,
                                                                  float* out);
TRAJRT_API trajrt_status trajrt_online_predictor_get_most_likely(trajrt_online_predictor* predictor, uint32_t a,
                                                                 float* out, size_t capacity);
TRAJRT_API trajrt_status trajrt_online_predictor_get_mode(trajrt_online_predictor* predictor, uint32_t a, int32_t k,
                                                          float* out, size_t capacity);
TRAJRT_API trajrt_status trajrt_online_predictor_get_sample(trajrt_online_predictor* predictor, uint32_t a, int32_t s,
                                                            float* out, size_t capacity);
TRAJRT_API trajrt_status trajrt_online_predictor_get_most_likely_distribution(trajrt_online_predictor* predictor,
                                                                              uint32_t a, trajrt_gaussian2* out,
                                                                              size_t capacity);
TRAJRT_API trajrt_status trajrt_online_predictor_get_most_likely_controls(trajrt_online_predictor* predictor,
                                                                          uint32_t a, trajrt_control_gaussian* out,
                                                                          size_t capacity);
TRAJRT_API trajrt_status trajrt_online_predictor_get_mode_controls(trajrt_online_predictor* predictor, uint32_t a,
                                                                   int32_t k, trajrt_control_gaussian* out,
                                                                   size_t capacity);
TRAJRT_API trajrt_status trajrt_online_predictor_get_full_distribution(trajrt_online_predictor* predictor, uint32_t a,
                                                                       int32_t step, trajrt_mixture_component* out,
                                                                       size_t capacity);
TRAJRT_API int32_t trajrt_online_predictor_condition_size(const trajrt_online_predictor* predictor, uint32_t a);
TRAJRT_API trajrt_status trajrt_online_predictor_get_condition(trajrt_online_predictor* predictor, uint32_t a,
                                                               float* out, size_t capacity);

#ifdef __cplusplus
}
#endif

#endif /* TRAJRT_TRAJRT_H */
