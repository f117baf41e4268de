// crop_map_patch on non-square and asymmetric patch sizes, against the general crop of
// ../shared/trajectron/GOLDEN_FORMAT_CONFIG.md ("Map CNN with another patch_size"). The map
// holds linear ramps (channel 0 = map x, channel 1 = map y), on which the bilinear sample is
// exact, so every patch pixel must read the map point the specification puts there: kept row i
// (forward) and column j (lateral) of the L x G crop sit at
//   forward = p_row(i) - pad_x, lateral = p_col(j) - pad_y
// from the agent's pixel, rotated by the heading into map axes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "map_patch.h"

namespace trajrt {
namespace {

constexpr int kSize = 320, kRampOffset = 40;  // ramps stay inside [0, 255] near the agent

struct RampMap {
  std::vector<uint8_t> bytes = std::vector<uint8_t>(2 * kSize * kSize);
  SceneMap map;
  RampMap() {
    for (int mx = 0; mx < kSize; ++mx)
      for (int my = 0; my < kSize; ++my) {
        bytes[static_cast<size_t>(mx * kSize + my)] = static_cast<uint8_t>(std::clamp(mx - kRampOffset, 0, 255));
        bytes[static_cast<size_t>((kSize + mx) * kSize + my)] =
            static_cast<uint8_t>(std::clamp(my - kRampOffset, 0, 255));
      }
    map.data = bytes.data();
    map.channels = 2;
    map.size_x = kSize;
    map.size_y = kSize;
  }
};

void expect_crop_follows_the_specification(const std::vector<int>& ps, double heading) {
  static const RampMap ramp;
  MapEncoderDef spec;
  spec.map_channels = 2;
  spec.patch_size = ps;
  const int rows = ps[1] + ps[3], cols = ps[0] + ps[2];
  std::vector<float> out(static_cast<size_t>(2 * rows * cols));
  const double x = 150.25, y = 160.75;  // pixel (150, 160): the homography is the identity
  crop_map_patch(ramp.map, x, y, heading, spec, out.data());

  const int L = 2 * std::max(ps[0], ps[2]), G = 2 * std::max(ps[1], ps[3]);
  const int pad_x = static_cast<int>(std::ceil(std::sqrt(2.0) * L));
  const int pad_y = static_cast<int>(std::ceil(std::sqrt(2.0) * G));
  const double c = std::cos(heading), s = std::sin(heading);
  for (int r = 0; r < rows; ++r) {
    const int i = G / 2 - ps[1] + r;
    const double forward = (pad_x - G / 2.0 + i * G / (G - 1.0)) * (2.0 * pad_x - 1) / (2.0 * pad_x) - pad_x;
    for (int k = 0; k < cols; ++k) {
      const int j = L / 2 - ps[0] + k;
      const double lateral = (pad_y - L / 2.0 + j * L / (L - 1.0)) * (2.0 * pad_y - 1) / (2.0 * pad_y) - pad_y;
      const double mx = 150 + c * forward - s * lateral, my = 160 + s * forward + c * lateral;
      const size_t at = static_cast<size_t>(r * cols + k);
      ASSERT_NEAR(out[at], (mx - kRampOffset) / 255.0, 1e-4) << "map x at row " << r << " col " << k;
      ASSERT_NEAR(out[static_cast<size_t>(rows * cols) + at], (my - kRampOffset) / 255.0, 1e-4)
          << "map y at row " << r << " col " << k;
    }
  }
}

TEST(MapPatch, NonSquareAndAsymmetricPatchSizesFollowTheGeneralCrop) {
  const std::vector<std::vector<int>> sizes = {{50, 10, 50, 90},  // released
                                               {40, 10, 40, 50},  // veh_cnn_nodist: 60 x 80
                                               {30, 20, 30, 60},  // 80 x 60
                                               {10, 40, 50, 5}};  // asymmetric both ways
  for (const auto& ps : sizes)
    for (double heading : {0.0, 0.7, M_PI / 2, -2.0}) {
      SCOPED_TRACE("patch [" + std::to_string(ps[0]) + "," + std::to_string(ps[1]) + "," + std::to_string(ps[2]) + "," +
                   std::to_string(ps[3]) + "] heading " + std::to_string(heading));
      expect_crop_follows_the_specification(ps, heading);
    }
}

// The agent's pixel is p1 rows from the top and p0 columns from the left of the kept patch.
TEST(MapPatch, AgentSitsAtRowP1AndColumnP0) {
  static const RampMap ramp;
  MapEncoderDef spec;
  spec.map_channels = 2;
  spec.patch_size = {10, 40, 50, 5};
  const int rows = 45, cols = 60;
  std::vector<float> out(static_cast<size_t>(2 * rows * cols));
  crop_map_patch(ramp.map, 150.0, 160.0, 0.0, spec, out.data());
  const size_t agent = static_cast<size_t>(40 * cols + 10);
  EXPECT_NEAR(out[agent] * 255.0, 150 - kRampOffset, 1.0);
  EXPECT_NEAR(out[static_cast<size_t>(rows * cols) + agent] * 255.0, 160 - kRampOffset, 1.0);
}

}  // namespace
}  // namespace trajrt
