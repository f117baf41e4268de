// Sum, Mean, Max: the edge-influence combines "sum", "mean" and "max". The original
// Trajectron++ code cannot build a model with them, so there is no reference to match:
// their check refuses them at load, and they have no run function. One file for the
// three because they share that one rule and nothing else.
#include "op_registrations.h"

namespace trajrt {
namespace {

Status check(const OpCheck& c) {
  return c.unsupported(cat("is an edge-influence combine ", fb::EnumNameOpKind(c.op().kind()),
                           ", which the original Trajectron++ code cannot run at inference: no reference to match"));
}

}  // namespace

const OpRegistration& register_edge_influence_sum() {
  static const OpRegistration reg{OpKind::Sum, check, nullptr, nullptr, flops_per_output};
  return reg;
}
const OpRegistration& register_edge_influence_mean() {
  static const OpRegistration reg{OpKind::Mean, check, nullptr, nullptr, flops_per_output};
  return reg;
}
const OpRegistration& register_edge_influence_max() {
  static const OpRegistration reg{OpKind::Max, check, nullptr, nullptr, flops_per_output};
  return reg;
}

}  // namespace trajrt
