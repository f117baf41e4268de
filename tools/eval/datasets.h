// The ETH/UCY data sets an evaluation names (`trajrt eval --data`, trajrt.dask.evaluate):
// a raw tracker file, a folder of .txt tracker files, or a root holding
// eth/hotel/univ/zara1/zara2 test folders. Files are sorted by name: a file's index in
// Dataset::files is the scene index that seeds its sampled metrics.
#pragma once

#include <string>
#include <vector>

namespace trajrt::eval {

struct Dataset {
  std::string name;                // "eth" for .../eth/test (else the folder's name)
  std::vector<std::string> files;  // sorted
};

// Empty (with `error` set) when the path names none.
std::vector<Dataset> find_datasets(const std::string& path, std::string& error);

}  // namespace trajrt::eval
