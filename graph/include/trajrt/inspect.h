// Human- and machine-readable summaries of a loaded Model (`trajrt inspect`).
//
// Both walk the whole model once and write to `os`: provenance, environment,
// every hyperparameter, per agent type its edge types and every op of every
// graph (kind, name, input/output values with shapes, param shapes), and the
// parameter counts. Pure functions of the Model; safe from any thread.
#pragma once

#include <ostream>

#include "trajrt/model.h"

namespace trajrt {

void print_model_summary(const Model& model, std::ostream& os);

// The same content as one JSON document (nlohmann_json, 2-space indent).
void print_model_summary_json(const Model& model, std::ostream& os);

}  // namespace trajrt
