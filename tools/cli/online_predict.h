// `trajrt predict --online window|incremental`: streams a scene's steps up to T
// through an OnlinePredictor and predicts at T (the predict command prints the result).
#pragma once

#include <memory>

#include "trajrt/online_predictor.h"

namespace trajrt::cli {

// Feeds the agents of `scene` present at each step from its first step to t (full state
// rows, or positions only when `positions_only`: the online causal derivatives), then
// predicts into `out`. `online` is the predictor used (out's scene indices index its
// scene_view()).
Status stream_and_predict(const std::shared_ptr<const Model>& model, const Scene& scene, int t, OnlineEncoder mode,
                          bool positions_only, Precision precision, const PredictRequest& request,
                          std::unique_ptr<OnlinePredictor>& online, Prediction& out);

}  // namespace trajrt::cli
