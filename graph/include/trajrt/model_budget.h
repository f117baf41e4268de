// ModelBudget: what a model declares it needs, computed at load before anything is
// planned, so a hostile or mistaken file cannot make a predictor allocate or compute
// without bound.
//
// Two figures per agent type (Model::budget holds the type with the most FLOPs):
//  * bytes_per_agent: the bytes of every value of the agent type's graphs for one
//    predicted agent with all its K^N joint modes decoded together: the encoder's values
//    (and the Unicycle initializer's) once, decoder_initial's and decoder_step's once per
//    mode. It is a bound on the value part of a predictor's arena per agent (the planner
//    reuses bytes between values whose lifetimes do not overlap, so it gives less); a
//    predictor for A agents whose decoder tile holds every mode needs about A x this.
//  * flops_per_agent: multiply-adds x 2 (plus one per element of the elementwise ops) to
//    predict one agent: its encoder once, then per joint mode decoder_initial once and
//    decoder_step prediction_horizon times. flops_per_agent_one_mode is the same with one
//    mode (the most-likely path alone).
// Every product is a saturating multiply: hostile dims give a huge figure (refused by
// the limits), never an overflow. LoadOptions sets the limits; Model::load refuses a
// model over them with Status::CapacityExceeded naming the figure and the limit. Limits
// above the hard caps are clamped to them, so each value a loaded model declares has at
// most 2^40 bytes and its size products fit a size_t everywhere after load.
#pragma once

#include <cstdint>
#include <string>

#include "trajrt/status.h"

namespace trajrt {

class Model;

struct LoadOptions {
  uint64_t max_bytes_per_agent = uint64_t{1} << 30;  // 1 GiB
  uint64_t max_flops_per_agent = 2'000'000'000;      // 2 GFLOP (all joint modes)
};

struct ModelBudget {
  static constexpr uint64_t kMaxBytesPerAgent = uint64_t{1} << 40;  // hard cap whatever the options
  static constexpr uint64_t kMaxFlopsPerAgent = uint64_t{1} << 50;

  uint64_t bytes_per_agent = 0;
  uint64_t flops_per_agent = 0;           // all K^N joint modes
  uint64_t flops_per_agent_one_mode = 0;  // one mode
  std::string agent_type;                 // the type the figures are for (the largest)
};

struct AgentModel;

// The figures of one agent type, and of the type with the most FLOPs.
ModelBudget agent_budget(const Model& model, const AgentModel& agent);
ModelBudget compute_model_budget(const Model& model);
// Ok, or CapacityExceeded for the first figure over its limit.
Status check_model_budget(const ModelBudget& budget, const LoadOptions& options);
// Every agent type of `model` within the limits.
Status check_model_budget(const Model& model, const LoadOptions& options);

}  // namespace trajrt
