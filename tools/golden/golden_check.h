// Golden check: rebuild every case of a golden file from its scene, run trajrt,
// and report the largest error of every field against the tolerances of the
// project's issues. `trajrt check-golden` and the golden test both use this.
//
// Fields and tolerances (absolute unless noted):
//   x_st, states_st, edge_scaling   1e-6   (standardized inputs, scene graph)
//   neighbor_ids                    0      (count of cases whose neighbour lists differ)
//   x_enc, pz                       1e-5
//   ml, modes                       1e-4 m
//   ml_gmm_mus                      1e-4 m
//   ml_gmm_cov                      1e-4 relative to the step's largest variance
//   map_encoding                    1e-5   (nuScenes map models)
//   robot_future_st                 1e-6   (robot model)
//   map_patch                       1e-4   (the cropped map before the CNN; float32 rounding
//                                          of the original's inverse warp, see GOLDEN_FORMAT_NUS.md)
//   ml_f64, modes_f64,              2e-4 m (Unicycle agents, i.e. vehicles, instead of ml, modes,
//   ml_gmm_mus_f64                          ml_gmm_mus: against the golden's float64 twins)
//   ml_gmm_cov_f64                  2e-4 relative to the step's largest variance
// Vehicles: the original integrates the unicycle in float32 with a formula that cancels for
// small turn rates (terms in a/w^2), so its float32 positions carry rounding noise of up to
// 1.7e-3 m. The goldens' *_f64 fields are the same predictions integrated in float64 (as
// trajrt does) on the original's float32 controls; a Unicycle case without them is bad
// input. What is left is the reference's float32 rounding of the map-sampling coordinates
// (up to 8.4e-5 in patch values), which passes through the CNN and the controls to a 40 m
// vehicle path as up to ~1.5e-4 m: hence 2e-4 m, not 1e-4.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "golden_file.h"
#include "trajrt/model_graph.h"
#include "trajrt/precision.h"
#include "trajrt/status.h"

namespace trajrt::golden {

// Tolerance of vehicle (Unicycle) trajectories against the *_f64 fields, offline and online.
inline constexpr double kUnicycleTolerance = 2e-4;

struct FieldResult {
  std::string name;
  double tolerance = 0;
  double max_error = 0;
  size_t compared = 0;         // values compared
  std::string worst_case;      // "t=12 node 5" of the largest error
  std::vector<double> errors;  // every value's error (for the distribution: p99_error)
  double p99_error() const;
  bool ok() const { return max_error <= tolerance; }
};

struct CheckResult {
  std::string model, golden, kernel_path;
  std::string precision = "fp32";  // the decoder precision that ran (PredictorOptions::precision)
  std::string precision_note;      // Predictor::precision_note: why bf16 was asked for and fp32 ran
  size_t cases = 0;
  std::vector<FieldResult> fields;
  bool ok() const;
  std::string to_text() const;
  std::string to_json() const;
};

// Non-ok Status only for unusable input (the golden's scene does not fit the model).
// `kernel_path` forces a kernel path ("avx512", "avx2", "scalar"); nullptr: the fastest.
// `precision` bf16 runs the opt-in bf16 decoder: the goldens are the fp32 contract, so it
// is expected to exceed their tolerances; the errors are its documented distribution.
Result<CheckResult> check_golden(const std::shared_ptr<const Model>& model, const GoldenFile& golden,
                                 const char* kernel_path = nullptr, Precision precision = Precision::fp32);

}  // namespace trajrt::golden
