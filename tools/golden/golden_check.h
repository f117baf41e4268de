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
// Unicycle agents' trajectory fields are reported separately (ml_unicycle, modes_unicycle,
// ml_gmm_mus_unicycle, ml_gmm_cov_unicycle; same tolerances), beside reference_noise_pos /
// _cov: the rounding noise of the original's float32 unicycle formula at the same points
// (reference_noise.h), which exceeds 1e-4 m for small turn rates; where it does, so may
// those errors (the reference fields are informational and never fail).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "golden_file.h"
#include "trajrt/model.h"
#include "trajrt/status.h"

namespace trajrt::golden {

struct FieldResult {
  std::string name;
  double tolerance = 0;
  double max_error = 0;
  size_t compared = 0;     // values compared
  std::string worst_case;  // "t=12 node 5" of the largest error
  bool ok() const { return max_error <= tolerance; }
};

struct CheckResult {
  std::string model, golden, kernel_path;
  size_t cases = 0;
  std::vector<FieldResult> fields;
  bool ok() const;
  std::string to_text() const;
  std::string to_json() const;
};

// Non-ok Status only for unusable input (the golden's scene does not fit the model).
// `kernel_path` forces a kernel path ("avx512", "avx2", "scalar"); nullptr: the fastest.
Result<CheckResult> check_golden(const std::shared_ptr<const Model>& model, const GoldenFile& golden,
                                 const char* kernel_path = nullptr);

}  // namespace trajrt::golden
