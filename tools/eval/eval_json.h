// The JSON object of one EvalResult, as `trajrt eval --json` prints it (and
// trajrt.dask.evaluate returns it): {"ml_ade", "ml_ade_se", ..., "n"}.
#pragma once

#include <nlohmann/json.hpp>

#include "evaluation.h"

namespace trajrt::eval {

// Which metrics a result holds (the options it was evaluated with).
struct Columns {
  bool ml, bo20, kde, pruned;
};
Columns columns_of(const EvalOptions& options);

// Mean number of latent modes kept per node-timestep (ML pass).
double kept_mean(const EvalResult& r);

nlohmann::ordered_json to_json(const EvalResult& r, const Columns& c);

}  // namespace trajrt::eval
