// Reads a raw ETH/UCY tracker file (`frame_id track_id x y`, whitespace
// separated, metres) into a pedestrian scene the way Trajectron++'s
// experiments/pedestrians/process_data.py does for the test split:
//   * timestep = frame_id // 10, shifted so the first is 0 (dt = 0.4 s);
//   * positions centred on the mean x and mean y over all rows of the file;
//   * tracks with fewer than 2 rows dropped; tracks must be contiguous;
//   * velocity and acceleration per track by the chosen derivative:
//       central: np.gradient (central differences, one-sided at the ends), what
//                the released weights were trained with (it uses x[t+1]);
//       causal:  backward differences [x1-x0, x1-x0, x2-x1, ...] / dt.
// Agent order: by first timestep, ties in file order (the original's pandas
// quicksort order is not reproducible; it only changes neighbour summation order).
#pragma once

#include <string>
#include <vector>

#include "owned_scene.h"
#include "trajrt/status.h"

namespace trajrt::data {

enum class Derivative { central, causal };

// "central" / "causal" -> Derivative; false for anything else.
bool parse_derivative(const std::string& name, Derivative& out);
const char* derivative_name(Derivative d);

// Derivative of one track's samples x[0..n) with spacing dt into out[0..n).
void derivative_of(const double* x, size_t n, double dt, Derivative d, double* out);

Result<OwnedScene> read_eth_ucy(const std::string& path, Derivative derivative, double dt = 0.4);

// One ETH/UCY data set's test split: its name (eth, hotel, univ, zara1, zara2) and its
// tracker files, sorted (univ has two; each is a scene).
struct EthUcyDataset {
  std::string name;
  std::vector<std::string> files;
};

// The data sets a path names: a tracker file, a folder of .txt files (named after the
// folder, or its parent when it is `test`), or a raw root holding <set>/test for the five
// sets (those present, in the published table's order). Empty, with `error` set, when none.
std::vector<EthUcyDataset> find_eth_ucy_datasets(const std::string& path, std::string& error);

}  // namespace trajrt::data
