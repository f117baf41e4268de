// The ETH/UCY data sets an evaluation names (`trajrt eval --data`, trajrt.dask.evaluate):
// a raw tracker file or Trajectron++ processed environment (.pkl), a folder of .txt
// tracker files, or a root holding eth/hotel/univ/zara1/zara2 test folders (raw/) or
// X_test.pkl environments (processed/). Files are sorted by name: a file's index in
// Dataset::files is the scene index that seeds its sampled metrics.
#pragma once

#include <string>
#include <vector>

#include "eth_ucy_reader.h"
#include "owned_scene.h"
#include "trajrt/model_graph.h"
#include "trajrt/status.h"

namespace trajrt::eval {

struct Dataset {
  std::string name;                // "eth" for .../eth/test or eth_test.pkl (else the folder's name)
  std::vector<std::string> files;  // sorted raw tracker files, or one Trajectron++ pickle
  bool pickle = false;
};

// Empty (with `error` set) when the path names none.
std::vector<Dataset> find_datasets(const std::string& path, std::string& error);

// The scenes of one data set: every scene of its pickle (states as stored there), or one
// per raw file, built with `derivative` at `dt` in the pedestrian layout `state`.
Status read_scenes(const Dataset& ds, data::Derivative derivative, double dt, const std::vector<StateDim>& state,
                   std::vector<data::OwnedScene>& out);

}  // namespace trajrt::eval
