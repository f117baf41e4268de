// The rounding noise of the original's float32 unicycle, for the golden check.
//
// Trajectron++ integrates the unicycle in float32 with a formula whose terms grow like
// a / omega^2 and cancel for small turn rates (0.01 < |omega| < ~0.05): its positions
// carry rounding noise up to ~1e-3 m there, and its linearised covariances more. trajrt
// evaluates the same formula in float64. The golden's noise cannot be reproduced (it
// depends on the last bits of controls that no other GEMM reproduces), but its size
// can be measured: this replica of unicycle.py's float32 arithmetic (same operation
// order) is evaluated on our controls nudged by a few ulps, and the largest deviation
// from the float64 result is the noise envelope of the reference at that point.
// check-golden reports it beside the trajectory errors it explains.
#pragma once

#include "trajrt/prediction.h"

namespace trajrt::golden {

struct UnicycleStart {
  float x, y, phi, v;
};

// Per step k: the largest |f32 replica - float64| over the nudged controls, for the
// position (pos_noise[k], metres) and the position covariance entries (cov_noise[k],
// relative to the step's largest variance).
void unicycle_noise_envelope(const UnicycleStart& s, const ControlGaussian* controls, int horizon, float dt,
                             double* pos_noise, double* cov_noise);

}  // namespace trajrt::golden
