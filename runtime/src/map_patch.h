// Map patch: the rotated crop of a scene map around an agent that its map CNN
// reads, as Trajectron++'s GeometricMap.get_cropped_maps_from_scene_map_batch
// computes it (../shared/trajectron/GOLDEN_FORMAT_NUS.md gives the formula):
//   * lat = 2 max(ps[0], ps[2]), long = 2 max(ps[1], ps[3]) pixels,
//     padding px = ceil(sqrt(2) lat), py = ceil(sqrt(2) long);
//   * the agent's map pixel (H * [x, y, 1], truncated toward zero) is the
//     centre of a 2px x 2py window of the zero-padded map, values / 255;
//   * that window is rotated by -heading (degrees) about its centre with
//     bilinear sampling (zeros outside), kornia's normalisation factors
//     (lat/(lat-1), (2py-1)/(2py), ...) included, into long x lat pixels;
//   * rows [long/2 - ps[1], long/2 + ps[3]) and columns [lat/2 - ps[0], lat/2 + ps[2])
//     are kept: H = ps[1] + ps[3], W = ps[0] + ps[2].
// Pure function on caller buffers; no allocation.
#pragma once

#include "trajrt/model_graph.h"
#include "trajrt/scene.h"

namespace trajrt {

// Patch values in [0, 1] (before the CNN's `*2-1`), [channels][H][W] into `out`.
void crop_map_patch(const SceneMap& map, double x, double y, double heading_rad, const MapEncoderDef& spec, float* out);

}  // namespace trajrt
