#include "datasets.h"

#include <algorithm>
#include <filesystem>

namespace trajrt::eval {

namespace fs = std::filesystem;

std::vector<Dataset> find_datasets(const std::string& path, std::string& error) {
  std::error_code ec;
  auto txt_files = [&](const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file() && e.path().extension() == ".txt") out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
  };
  auto name_of = [](const fs::path& dir) {
    return dir.filename() == "test" && dir.has_parent_path() ? dir.parent_path().filename().string()
                                                             : dir.filename().string();
  };
  const fs::path p(path);
  if (fs::is_regular_file(p, ec)) return {{name_of(p.parent_path()), {p.string()}}};
  if (!fs::is_directory(p, ec)) {
    error = "no such file or folder: " + path;
    return {};
  }
  if (auto files = txt_files(p); !files.empty()) return {{name_of(p), files}};
  std::vector<Dataset> out;
  for (const char* d : {"eth", "hotel", "univ", "zara1", "zara2"}) {
    const fs::path test = p / d / "test";
    if (fs::is_directory(test, ec))
      if (auto files = txt_files(test); !files.empty()) out.push_back({d, files});
  }
  if (out.empty()) error = path + " holds no .txt tracker files nor eth/hotel/univ/zara1/zara2 test folders";
  return out;
}

}  // namespace trajrt::eval
