// ModelFile: the bytes of one .trajrt file, checked and kept alive.
//
// Opening runs every load-time check in order and returns the first failure:
//   1. size and file identifier ("TRJT"), file size within kMaxModelFileBytes
//      and a multiple of 64 (the writer pads the file to its 64-byte alignment)
//   2. flatbuffers::Verifier (every offset in bounds, depth and table limits)
//   3. schema_version == kSchemaVersion
//   4. semantic validation (validate_model.h): buffers aligned and in range,
//      tensor shapes match their bytes, environment/hyperparameters sane,
//      every graph well formed (see the rules there).
// After a successful open, root() may be read without further bounds checks.
//
// Memory: open() maps the file read-only (MAP_PRIVATE); nothing is copied and
// the mapping lives as long as the ModelFile. from_bytes() copies into a
// 64-byte aligned heap buffer it owns. Cost of the checks: linear in the
// number of tables, not in the weight bytes.
//
// Thread-safety: immutable after construction; concurrent readers are fine.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "trajrt/status.h"

namespace trajrt {
namespace fb {
struct Model;
}

// Larger files are refused before verification (FlatBuffers' own limit is 2 GiB).
inline constexpr size_t kMaxModelFileBytes = size_t{1} << 30;
// Alignment of every weight buffer relative to the start of the file.
inline constexpr size_t kBufferAlignment = 64;

class ModelFile {
 public:
  static Result<std::unique_ptr<ModelFile>> open(const std::string& path);
  static Result<std::unique_ptr<ModelFile>> from_bytes(const void* data, size_t size);

  // Runs all checks on caller-owned bytes without copying or keeping them.
  // For tests and fuzzers; `data` should be at least 8-byte aligned.
  static Status check_bytes(const void* data, size_t size);

  ~ModelFile();
  ModelFile(const ModelFile&) = delete;
  ModelFile& operator=(const ModelFile&) = delete;

  const fb::Model& root() const { return *root_; }
  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }
  // Path given to open(), or "<memory>" for from_bytes().
  const std::string& source() const { return source_; }

 private:
  enum class Storage { mapped, heap };
  ModelFile(Storage storage, const uint8_t* data, size_t size, std::string source);
  // Frees the storage when a check fails or the object dies.
  void release();

  Storage storage_;
  const uint8_t* data_;
  size_t size_;
  std::string source_;
  const fb::Model* root_ = nullptr;
};

}  // namespace trajrt
