// Helpers shared by the graph tests: where the converted models are and how
// to read them into memory. TRAJRT_TEST_MODELS_DIR is set by
// tests/CMakeLists.txt to ${CMAKE_BINARY_DIR}/models (filled by the
// convert_models fixture).
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace trajrt::testing {

inline std::string models_dir() { return TRAJRT_TEST_MODELS_DIR; }
inline std::string model_path(const std::string& name) { return models_dir() + "/" + name + ".trajrt"; }

// File contents in 8-byte aligned storage (enough for every FlatBuffers scalar).
class Bytes {
 public:
  Bytes() = default;
  explicit Bytes(size_t n) : words_((n + 7) / 8), size_(n) {}
  uint8_t* data() { return reinterpret_cast<uint8_t*>(words_.data()); }
  const uint8_t* data() const { return reinterpret_cast<const uint8_t*>(words_.data()); }
  size_t size() const { return size_; }
  uint8_t& operator[](size_t i) { return data()[i]; }
  bool empty() const { return size_ == 0; }

 private:
  std::vector<uint64_t> words_;
  size_t size_ = 0;
};

inline Bytes read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Bytes out(raw.size());
  if (!raw.empty()) std::memcpy(out.data(), raw.data(), raw.size());
  return out;
}

}  // namespace trajrt::testing
