/* c_consumer MODEL.trajrt: a few synthetic pedestrians walking, predicted with
 * the C API (trajrt/trajrt.h) of an installed trajrt; prints each agent's most
 * likely path and the probability of its latent mode.
 * Exit status 0 on success, 1 on any error (message on stderr). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "trajrt/trajrt.h"

#define NUM_AGENTS 4
#define STEPS 8 /* history t = 0..7, predicted from t = 7 */
#define MAX_DIM 8

int main(int argc, char** argv) {
  static const char* const ids[NUM_AGENTS] = {"ped-1", "ped-2", "ped-3", "ped-4"};
  static const double start[NUM_AGENTS][4] = {/* x0, y0, vx, vy */
                                              {0.0, 0.0, 1.2, 0.0},
                                              {0.0, 1.5, 1.1, 0.1},
                                              {6.0, -3.0, 0.0, 1.0},
                                              {9.0, 1.0, -1.4, 0.0}};
  double states[NUM_AGENTS][STEPS * MAX_DIM];
  trajrt_agent_track agents[NUM_AGENTS];
  char error[512];
  trajrt_model* model = NULL;
  trajrt_predictor* predictor = NULL;
  int status = 1;

  if (argc != 2) {
    fprintf(stderr, "usage: %s MODEL.trajrt\n", argv[0]);
    return 1;
  }
  if (trajrt_model_load(argv[1], &model, error, sizeof error) != TRAJRT_OK) {
    fprintf(stderr, "c_consumer: %s\n", error);
    return 1;
  }
  {
    const double dt = trajrt_model_dt(model);
    const int32_t dim = trajrt_model_state_dim(model, "PEDESTRIAN");
    const int32_t horizon = trajrt_model_prediction_horizon(model);
    const int32_t num_modes = trajrt_model_num_modes(model); /* K^N joint latent modes */
    trajrt_predictor_options options = trajrt_predictor_options_default();
    trajrt_predict_request request = trajrt_predict_request_default();
    trajrt_scene scene;
    float* path = NULL;
    float* pz = NULL;
    uint32_t a;
    int i, k;

    if (dim < 6 || dim > MAX_DIM) {
      fprintf(stderr, "c_consumer: the model has no PEDESTRIAN type with [x, y, vx, vy, ax, ay] states\n");
      goto done;
    }
    for (i = 0; i < NUM_AGENTS; ++i) {
      for (k = 0; k < STEPS; ++k) {
        double* row = &states[i][k * dim];
        int d;
        for (d = 0; d < dim; ++d) row[d] = 0.0;
        row[0] = start[i][0] + start[i][2] * dt * k;
        row[1] = start[i][1] + start[i][3] * dt * k;
        row[2] = start[i][2];
        row[3] = start[i][3];
      }
      agents[i].id = ids[i];
      agents[i].type = "PEDESTRIAN";
      agents[i].first_timestep = 0;
      agents[i].num_steps = STEPS;
      agents[i].states = states[i];
      agents[i].state_dim = dim;
      agents[i].is_robot = 0;
    }
    scene.dt = dt;
    scene.agents = agents;
    scene.num_agents = NUM_AGENTS;
    scene.map = NULL;

    options.max_agents = 16;
    options.max_neighbors = 16;
    options.max_samples = 0;
    if (trajrt_predictor_create(model, &options, &predictor, error, sizeof error) != TRAJRT_OK) {
      fprintf(stderr, "c_consumer: %s\n", error);
      goto done;
    }
    if (trajrt_predict(predictor, &scene, STEPS - 1, &request) != TRAJRT_OK) {
      fprintf(stderr, "c_consumer: %s\n", trajrt_predictor_last_error(predictor));
      goto done;
    }
    if (trajrt_predictor_num_agents(predictor) != NUM_AGENTS) {
      fprintf(stderr, "c_consumer: %u of %d agents predicted\n", (unsigned)trajrt_predictor_num_agents(predictor),
              NUM_AGENTS);
      goto done;
    }
    path = malloc(sizeof(float) * 2 * (size_t)horizon);
    pz = malloc(sizeof(float) * (size_t)num_modes);
    if (!path || !pz) {
      fprintf(stderr, "c_consumer: out of memory\n");
      goto free_buffers;
    }
    printf("trajrt %s (%s kernels): %u agents, %d steps of %.2f s\n", trajrt_version(),
           trajrt_predictor_kernel_path(predictor), (unsigned)trajrt_predictor_num_agents(predictor), horizon, dt);
    for (a = 0; a < trajrt_predictor_num_agents(predictor); ++a) {
      trajrt_agent_info info;
      if (trajrt_predictor_get_agent_info(predictor, a, &info) != TRAJRT_OK ||
          trajrt_predictor_get_most_likely(predictor, a, path, 2 * (size_t)horizon) != TRAJRT_OK ||
          trajrt_predictor_get_pz(predictor, a, pz, (size_t)num_modes) != TRAJRT_OK) {
        fprintf(stderr, "c_consumer: %s\n", trajrt_predictor_last_error(predictor));
        goto free_buffers;
      }
      printf("%s most likely (z=%d, p=%.3f):", agents[info.scene_index].id, info.most_likely_z, pz[info.most_likely_z]);
      for (k = 0; k < horizon; ++k) {
        if (!isfinite(path[2 * k]) || !isfinite(path[2 * k + 1])) {
          fprintf(stderr, "c_consumer: non-finite prediction\n");
          goto free_buffers;
        }
        printf(" (%.2f, %.2f)", path[2 * k], path[2 * k + 1]);
      }
      printf("\n");
    }
    status = 0;
  free_buffers:
    free(path);
    free(pz);
  }
done:
  trajrt_predictor_destroy(predictor);
  trajrt_model_destroy(model);
  return status;
}
