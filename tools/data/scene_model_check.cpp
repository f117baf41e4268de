#include "scene_model_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace trajrt::data {
namespace {

// The model stores its environment in float32: equal means equal after that rounding.
bool same(double a, double model_value) {
  return std::fabs(a - model_value) <= 1e-6 * std::max(1.0, std::fabs(model_value));
}

bool scene_has_type(const OwnedScene& scene, const std::string& type) {
  return std::any_of(scene.agents.begin(), scene.agents.end(), [&](const OwnedAgent& a) { return a.type == type; });
}

// "velocity x: mean 0 std 2 (the data set's: mean 0 std 3)" for each differing entry of `type`.
std::string statistics_differences(const NodeTypeDef& def, const std::vector<StateStatistics>& statistics) {
  std::ostringstream out;
  for (const StateStatistics& st : statistics) {
    if (st.type != def.name) continue;
    for (size_t d = 0; d < def.state.size(); ++d) {
      if (def.state[d].quantity != st.quantity || def.state[d].axis != st.axis) continue;
      if (same(st.mean, def.mean[d]) && same(st.std, def.std_dev[d])) continue;
      out << (out.tellp() > 0 ? "; " : "") << st.quantity << " " << st.axis << ": mean " << def.mean[d] << " std "
          << def.std_dev[d] << " (the data set's: mean " << st.mean << " std " << st.std << ")";
    }
  }
  return out.str();
}

}  // namespace

std::vector<std::string> dt_mismatches(const Model& model, double scene_dt) {
  const double model_dt = model.environment.dt;
  if (same(scene_dt, model_dt)) return {};
  std::ostringstream w;
  w << "the scene's dt is " << scene_dt << " s but the model was trained at dt " << model_dt
    << " s: it predicts steps of " << model_dt << " s from inputs " << scene_dt << " s apart";
  return {w.str()};
}

std::vector<std::string> scene_model_mismatches(const Model& model, const OwnedScene& scene) {
  std::vector<std::string> warnings = dt_mismatches(model, scene.dt);
  for (const NodeTypeDef& def : model.environment.node_types) {
    if (!scene_has_type(scene, def.name)) continue;
    const std::string diff = statistics_differences(def, scene.statistics);
    if (!diff.empty())
      warnings.push_back("agent type " + def.name +
                         " is predicted with the standardization of the model's "
                         "training data set, which differs from this data set's: " +
                         diff);
  }
  return warnings;
}

}  // namespace trajrt::data
