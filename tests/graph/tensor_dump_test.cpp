// Bit-exactness of the stored weights: for every converted model, the
// converter's TRJDUMP1 side file (written straight from the checkpoint's
// tensors) must match the model's tensors name for name, shape for shape and
// byte for byte.
//
// Dump format (little endian): magic "TRJDUMP1", u32 count, then per tensor
// u32 name_len, name (utf-8), u32 ndim, i32 dims[ndim], u64 nbytes, raw fp32.
#include <gtest/gtest.h>

#include <dirent.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <optional>

#include "test_files.h"
#include "trajrt/model_graph.h"

namespace trajrt {
namespace {

struct DumpTensor {
  std::vector<int> shape;
  std::vector<uint8_t> bytes;
};

// Reads a dump or explains in `error` why not.
class DumpReader {
 public:
  explicit DumpReader(const testing::Bytes& b) : b_(b) {}

  std::optional<std::vector<std::pair<std::string, DumpTensor>>> read(std::string& error) {
    std::vector<std::pair<std::string, DumpTensor>> out;
    if (b_.size() < 12 || std::memcmp(b_.data(), "TRJDUMP1", 8) != 0) return fail(error, "bad magic");
    pos_ = 8;
    uint32_t count = 0;
    if (!get(count)) return fail(error, "truncated count");
    for (uint32_t i = 0; i < count; ++i) {
      uint32_t name_len = 0, ndim = 0;
      uint64_t nbytes = 0;
      if (!get(name_len) || name_len > remaining()) return fail(error, "truncated name");
      std::string name(reinterpret_cast<const char*>(b_.data() + pos_), name_len);
      pos_ += name_len;
      if (!get(ndim) || ndim > 16) return fail(error, "bad ndim of " + name);
      DumpTensor t;
      for (uint32_t d = 0; d < ndim; ++d) {
        int32_t dim = 0;
        if (!get(dim)) return fail(error, "truncated dims of " + name);
        t.shape.push_back(dim);
      }
      if (!get(nbytes) || nbytes > remaining()) return fail(error, "truncated data of " + name);
      t.bytes.assign(b_.data() + pos_, b_.data() + pos_ + nbytes);
      pos_ += nbytes;
      out.emplace_back(std::move(name), std::move(t));
    }
    if (pos_ != b_.size()) return fail(error, "trailing bytes after the last tensor");
    return out;
  }

 private:
  template <typename T>
  bool get(T& v) {
    if (remaining() < sizeof(T)) return false;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));  // x86-64 is little endian, as the format
    pos_ += sizeof(T);
    return true;
  }
  size_t remaining() const { return b_.size() - pos_; }
  static std::nullopt_t fail(std::string& error, const std::string& why) {
    error = why;
    return std::nullopt;
  }

  const testing::Bytes& b_;
  size_t pos_ = 0;
};

std::vector<std::string> converted_models() {
  std::vector<std::string> names;
  if (DIR* dir = opendir(testing::models_dir().c_str())) {
    while (const dirent* e = readdir(dir)) {
      const std::string file = e->d_name;
      const std::string ext = ".trajrt";
      if (file.size() > ext.size() && file.compare(file.size() - ext.size(), ext.size(), ext) == 0) {
        names.push_back(file.substr(0, file.size() - ext.size()));
      }
    }
    closedir(dir);
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(TensorDumpTest, EveryModelMatchesItsDump) {
  const std::vector<std::string> names = converted_models();
  ASSERT_FALSE(names.empty()) << "no models in " << testing::models_dir();
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    auto model = Model::load(testing::model_path(name));
    ASSERT_TRUE(model.ok()) << model.status();
    const testing::Bytes raw = testing::read_bytes(testing::models_dir() + "/" + name + ".dump");
    ASSERT_FALSE(raw.empty()) << "no dump for " << name;
    std::string error;
    auto dump = DumpReader(raw).read(error);
    ASSERT_TRUE(dump) << error;

    std::map<std::string, const DumpTensor*> by_name;
    for (const auto& [tname, t] : *dump) ASSERT_TRUE(by_name.emplace(tname, &t).second) << "duplicate " << tname;
    const auto& tensors = (*model)->graph().tensors;
    EXPECT_EQ(tensors.size(), dump->size());
    for (const TensorView& t : tensors) {
      auto it = by_name.find(t.name);
      ASSERT_NE(it, by_name.end()) << "tensor " << t.name << " is not in the dump";
      const DumpTensor& d = *it->second;
      EXPECT_EQ(t.shape, d.shape) << t.name;
      ASSERT_EQ(t.size * sizeof(float), d.bytes.size()) << t.name;
      EXPECT_EQ(std::memcmp(t.data, d.bytes.data(), d.bytes.size()), 0) << t.name << " differs from the checkpoint";
    }
  }
}

}  // namespace
}  // namespace trajrt
