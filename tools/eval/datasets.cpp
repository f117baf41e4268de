#include "datasets.h"

#include <algorithm>
#include <filesystem>

#include "trajectron_pickle_reader.h"

namespace trajrt::eval {
namespace {

namespace fs = std::filesystem;

// "eth_test.pkl" -> "eth": the data set a processed environment holds.
std::string pickle_dataset_name(const fs::path& file) {
  std::string stem = file.stem().string();
  for (const std::string split : {"_test", "_val", "_train"})
    if (stem.size() > split.size() && stem.compare(stem.size() - split.size(), split.size(), split) == 0)
      return stem.substr(0, stem.size() - split.size());
  return stem;
}

std::vector<std::string> txt_files(const fs::path& dir) {
  std::error_code ec;
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".txt") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string name_of(const fs::path& dir) {
  return dir.filename() == "test" && dir.has_parent_path() ? dir.parent_path().filename().string()
                                                           : dir.filename().string();
}

}  // namespace

std::vector<Dataset> find_datasets(const std::string& path, std::string& error) {
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_regular_file(p, ec)) {
    if (data::is_trajectron_pickle_path(p.string())) return {{pickle_dataset_name(p), {p.string()}, true}};
    return {{name_of(p.parent_path()), {p.string()}}};
  }
  if (!fs::is_directory(p, ec)) {
    error = "no such file or folder: " + path;
    return {};
  }
  if (auto files = txt_files(p); !files.empty()) return {{name_of(p), files}};
  std::vector<Dataset> out;
  for (const char* d : {"eth", "hotel", "univ", "zara1", "zara2"}) {
    const fs::path test = p / d / "test";
    const fs::path pkl = p / (std::string(d) + "_test.pkl");
    if (fs::is_directory(test, ec)) {
      if (auto files = txt_files(test); !files.empty()) out.push_back({d, files});
    } else if (fs::is_regular_file(pkl, ec)) {
      out.push_back({d, {pkl.string()}, true});
    }
  }
  if (out.empty())
    error = path + " holds no .txt tracker files, eth/hotel/univ/zara1/zara2 test folders nor X_test.pkl files";
  return out;
}

Status read_scenes(const Dataset& ds, data::Derivative derivative, double dt, const std::vector<StateDim>& state,
                   std::vector<data::OwnedScene>& out) {
  for (const std::string& f : ds.files) {
    if (ds.pickle) {
      auto s = data::read_trajectron_pickle(f);
      if (!s.ok()) return s.status();
      for (data::OwnedScene& scene : *s) out.push_back(std::move(scene));
    } else {
      auto s = data::read_eth_ucy(f, derivative, dt, state);
      if (!s.ok()) return s.status();
      out.push_back(std::move(s).value());
    }
  }
  return Status::Ok();
}

}  // namespace trajrt::eval
