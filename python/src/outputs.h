// A Prediction's outputs as numpy arrays: one copy per array of the first
// num_agents() rows (a Prediction is reused by the next predict(), so views
// into it would change under the caller).
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "trajrt/model_graph.h"
#include "trajrt/prediction.h"

namespace trajrt::python {

// Keys: agent_ids, agent_types, scene_index, most_likely_z, initial_heading, and per request:
// ml [A, PH, 2]; modes [A, M, PH, 2], pz / pz_unpruned [A, M], latent_pz [A, N, K], mode_kept [A, M],
// num_kept_modes [A], dropped_mass [A], mode_controls [A, M, PH, 5]; samples [A, S, PH, 2];
// ml_mus [A, PH, 2], ml_covs [A, PH, 2, 2], ml_controls [A, PH, 5]; full_log_weights
// [A, PH, M], full_mus [A, PH, M, 2], full_covs [A, PH, M, 2, 2], full_in_position_space [A];
// condition (a list of [X] arrays). M is the Prediction's joint mode count (num_modes() = K^N).
pybind11::dict prediction_to_dict(const Model& model, const Prediction& out, const PredictRequest& request,
                                  const std::vector<std::string>& agent_ids);

}  // namespace trajrt::python
