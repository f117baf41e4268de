#include "map_patch.h"

#include <algorithm>
#include <cmath>

namespace trajrt {

void crop_map_patch(const SceneMap& map, double x, double y, double heading_rad, const MapEncoderDef& spec,
                    float* out) {
  const int* ps = spec.patch_size.data();
  const int lat = 2 * std::max(ps[0], ps[2]), lng = 2 * std::max(ps[1], ps[3]);
  const int pad_x = static_cast<int>(std::ceil(std::sqrt(2.0) * lat));
  const int pad_y = static_cast<int>(std::ceil(std::sqrt(2.0) * lng));
  const int hs = 2 * pad_x, ws = 2 * pad_y;  // the window: rows follow map x, columns map y
  const auto& H = map.homography;
  // Guard (docs/robustness.md): pixel coordinates beyond +-1e15 (or NaN from an
  // overflowing homography product) would overflow the conversion to long (UB); they
  // are clamped there, far off any raster, so the patch is all zeros as it would be.
  auto to_pixel = [](double v) {
    return static_cast<long>(std::isnan(v) ? -1e15 : std::clamp(v, -1e15, 1e15));  // truncation, as torch .long()
  };
  const long x0 = to_pixel(H[0][0] * x + H[0][1] * y + H[0][2]);
  const long y0 = to_pixel(H[1][0] * x + H[1][1] * y + H[1][2]);
  // Guard: a heading beyond +-1e6 rad is reduced modulo 2 pi first (else cos/sin of the
  // float32-overflowed angle are NaN and the sample index conversion below is UB).
  if (!(std::fabs(heading_rad) <= 1e6))
    heading_rad = std::isfinite(heading_rad) ? std::remainder(heading_rad, 2 * M_PI) : 0.0;
  // The original passes the angle through a float32 tensor.
  const double deg = static_cast<double>(static_cast<float>(-heading_rad * 180.0 / M_PI));
  const double a = deg * M_PI / 180.0, ca = std::cos(a), sa = std::sin(a);

  // Window pixel (r, c) is map pixel (x0 + r - pad_x, y0 + c - pad_y); zero outside both.
  auto window = [&](int ch, long r, long c) -> double {
    if (r < 0 || r >= hs || c < 0 || c >= ws) return 0.0;
    const long mx = x0 + r - pad_x, my = y0 + c - pad_y;
    if (mx < 0 || mx >= map.size_x || my < 0 || my >= map.size_y) return 0.0;
    return map.data[(static_cast<size_t>(ch) * static_cast<size_t>(map.size_x) + static_cast<size_t>(mx)) *
                        static_cast<size_t>(map.size_y) +
                    static_cast<size_t>(my)] /
           255.0;
  };

  const int row_begin = lng / 2 - ps[1], row_end = lng / 2 + ps[3];
  const int col_begin = lat / 2 - ps[0], col_end = lat / 2 + ps[2];
  const int out_h = row_end - row_begin, out_w = col_end - col_begin;
  const double col_scale = static_cast<double>(lat) / (lat - 1), row_scale = static_cast<double>(lng) / (lng - 1);
  const double col_norm = static_cast<double>(ws - 1) / ws, row_norm = static_cast<double>(hs - 1) / hs;
  for (int i = row_begin; i < row_end; ++i) {
    const double p_row = (pad_x - lng / 2.0 + i * row_scale) * row_norm;
    for (int j = col_begin; j < col_end; ++j) {
      const double p_col = (pad_y - lat / 2.0 + j * col_scale) * col_norm;
      const double src_col = ca * (p_col - pad_y) - sa * (p_row - pad_x) + pad_y;
      const double src_row = sa * (p_col - pad_y) + ca * (p_row - pad_x) + pad_x;
      const long r0 = static_cast<long>(std::floor(src_row)), c0 = static_cast<long>(std::floor(src_col));
      const double wr = src_row - r0, wc = src_col - c0;
      for (int ch = 0; ch < map.channels; ++ch) {
        const double v = (1 - wr) * ((1 - wc) * window(ch, r0, c0) + wc * window(ch, r0, c0 + 1)) +
                         wr * ((1 - wc) * window(ch, r0 + 1, c0) + wc * window(ch, r0 + 1, c0 + 1));
        out[(static_cast<size_t>(ch) * out_h + static_cast<size_t>(i - row_begin)) * out_w +
            static_cast<size_t>(j - col_begin)] = static_cast<float>(v);
      }
    }
  }
}

}  // namespace trajrt
