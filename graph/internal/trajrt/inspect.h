// Human- and machine-readable summaries of a loaded Model (`trajrt inspect`).
//
// Both walk the whole model once and write to `os`: provenance, environment,
// every hyperparameter, per agent type its edge types and every op of every
// graph (kind, name, input/output values with shapes, param shapes), and the
// parameter counts. Pure functions of the Model; safe from any thread.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "trajrt/model_graph.h"

namespace trajrt {

void print_model_summary(const Model& model, std::ostream& os);

// One option of the model in words, e.g. {"latent", "N=1 x K=25 (25 joint modes)"},
// {"edge influence", "attention"}, {"dynamics", "Unicycle (distribution true)"}.
// Written from the hyperparameters and the graphs (so they describe what the
// runtime will run), in the order `trajrt inspect` prints them.
struct ModelOption {
  std::string name;
  std::string text;
};

// The options every agent type shares: agent types, latent, history, horizon, edge
// encoding, edge state combine, edge influence, dynamic edges, p(z|x), decoder, robot future.
std::vector<ModelOption> describe_model_options(const Model& model);

// One agent type's own: dynamics, map encoder.
std::vector<ModelOption> describe_agent_options(const AgentModel& agent);

// K^N, the number of joint latent modes; UINT64_MAX when it does not fit.
uint64_t joint_latent_modes(const Hyperparameters& h);

// The same content as one JSON document (nlohmann_json, 2-space indent).
void print_model_summary_json(const Model& model, std::ostream& os);

}  // namespace trajrt
