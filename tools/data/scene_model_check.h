// The mismatches between a scene and the model about to predict it that are legal but
// most likely a user's mistake, as one-line warnings (the CLI prints them to stderr, the
// Python package raises them as trajrt.MismatchWarning). What stays an error (an unknown
// agent type, a wrong state size, ...) is the predictor's Status, not this.
//   * dt: the scene's steps are not the model's (a model trained at 0.4 s stepping a
//     0.5 s scene predicts the wrong speeds and horizon);
//   * statistics: the scene's data set standardizes an agent type the model predicts
//     (and the scene holds) with other statistics than the model's training data set did,
//     so the model sees inputs scaled unlike those it learned from. Only sources that
//     record statistics (Trajectron++ pickles) can be checked.
// Pure function; cheap (a few comparisons per statistic).
#pragma once

#include <string>
#include <vector>

#include "owned_scene.h"
#include "trajrt/model.h"

namespace trajrt::data {

std::vector<std::string> scene_model_mismatches(const Model& model, const OwnedScene& scene);

// The same for a bare dt (scenes without recorded statistics).
std::vector<std::string> dt_mismatches(const Model& model, double scene_dt);

}  // namespace trajrt::data
