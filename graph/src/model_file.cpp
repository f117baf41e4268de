#include "trajrt/model_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

#include "trajrt/schema_version.h"
#include "trajrt_generated.h"
#include "validate_model.h"

namespace trajrt {
namespace {

// Generous for Trajectron++ (a nuScenes model has a few thousand tables) while
// bounding the verifier's work on hostile input.
constexpr flatbuffers::uoffset_t kVerifierMaxDepth = 32;
constexpr flatbuffers::uoffset_t kVerifierMaxTables = 1u << 20;

// root offset + file identifier
constexpr size_t kHeaderBytes = sizeof(flatbuffers::uoffset_t) + flatbuffers::kFileIdentifierLength;

Status truncated_status(size_t size) {
  return Status::CorruptModel("truncated file: " + std::to_string(size) + " bytes, a model file has at least " +
                              std::to_string(kHeaderBytes));
}

Status too_large_status(size_t size) {
  return Status::Unsupported("file of " + std::to_string(size) + " bytes exceeds the limit of " +
                             std::to_string(kMaxModelFileBytes));
}

Status check_structure(const uint8_t* data, size_t size) {
  if (size < kHeaderBytes) return truncated_status(size);
  if (!fb::ModelBufferHasIdentifier(data)) {
    std::string got(reinterpret_cast<const char*>(data) + sizeof(flatbuffers::uoffset_t),
                    flatbuffers::kFileIdentifierLength);
    for (char& c : got) {
      if (c < 0x20 || c > 0x7e) c = '?';
    }
    return Status::CorruptModel(std::string("wrong file identifier '") + got + "', expected '" + fb::ModelIdentifier() +
                                "' (not a trajrt model)");
  }
  if (size > kMaxModelFileBytes) return too_large_status(size);
  if (size % kBufferAlignment != 0) {
    return Status::CorruptModel("truncated file: size " + std::to_string(size) + " is not a multiple of " +
                                std::to_string(kBufferAlignment));
  }
  flatbuffers::Verifier::Options options;
  options.max_depth = kVerifierMaxDepth;
  options.max_tables = kVerifierMaxTables;
  options.check_alignment = true;
  flatbuffers::Verifier verifier(data, size, options);
  if (!fb::VerifyModelBuffer(verifier)) {
    return Status::CorruptModel(
        "FlatBuffers verification failed (truncated or damaged file, "
        "an offset points outside the " +
        std::to_string(size) + " bytes)");
  }
  const fb::Model* model = fb::GetModel(data);
  if (model->schema_version() != kSchemaVersion) {
    return Status::Unsupported("unsupported schema version " + std::to_string(model->schema_version()) +
                               ", this build reads version " + std::to_string(kSchemaVersion));
  }
  return validate_model(*model, data, size);
}

void free_aligned(const uint8_t* p) { ::operator delete(const_cast<uint8_t*>(p), std::align_val_t(kBufferAlignment)); }

}  // namespace

ModelFile::ModelFile(Storage storage, const uint8_t* data, size_t size, std::string source)
    : storage_(storage), data_(data), size_(size), source_(std::move(source)) {}

ModelFile::~ModelFile() { release(); }

void ModelFile::release() {
  if (data_ == nullptr) return;
  if (storage_ == Storage::mapped) {
    ::munmap(const_cast<uint8_t*>(data_), size_);
  } else {
    free_aligned(data_);
  }
  data_ = nullptr;
  root_ = nullptr;
}

Status ModelFile::check_bytes(const void* data, size_t size) {
  if (data == nullptr && size != 0) return Status::InvalidArgument("null data");
  return check_structure(static_cast<const uint8_t*>(data), size);
}

Result<std::unique_ptr<ModelFile>> ModelFile::from_bytes(const void* data, size_t size) {
  if (data == nullptr && size != 0) return Status::InvalidArgument("null data");
  // Check the header before allocating so garbage input cannot make us allocate a lot.
  if (size < kHeaderBytes) return truncated_status(size);
  if (size > kMaxModelFileBytes) return too_large_status(size);
  auto* copy = static_cast<uint8_t*>(::operator new(size, std::align_val_t(kBufferAlignment), std::nothrow));
  if (copy == nullptr) return Status::CapacityExceeded("cannot allocate " + std::to_string(size) + " bytes");
  std::memcpy(copy, data, size);
  std::unique_ptr<ModelFile> file(new ModelFile(Storage::heap, copy, size, "<memory>"));
  Status status = check_structure(file->data_, file->size_);
  if (!status.ok()) return status;
  file->root_ = fb::GetModel(file->data_);
  return file;
}

Result<std::unique_ptr<ModelFile>> ModelFile::open(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    int err = errno;
    std::string msg = "cannot open '" + path + "': " + std::strerror(err);
    return err == ENOENT ? Status::NotFound(msg) : Status::IoError(msg);
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    int err = errno;
    ::close(fd);
    return Status::IoError("cannot stat '" + path + "': " + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::InvalidArgument("'" + path + "' is not a regular file");
  }
  const size_t size = static_cast<size_t>(st.st_size);
  if (size < kHeaderBytes || size > kMaxModelFileBytes) {
    ::close(fd);
    return (size < kHeaderBytes ? truncated_status(size) : too_large_status(size)).with_context(path);
  }
  void* mapping = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  int map_err = errno;
  ::close(fd);  // the mapping keeps the file alive
  if (mapping == MAP_FAILED) {
    return Status::IoError("cannot mmap '" + path + "': " + std::strerror(map_err));
  }
  std::unique_ptr<ModelFile> file(new ModelFile(Storage::mapped, static_cast<const uint8_t*>(mapping), size, path));
  Status status = check_structure(file->data_, file->size_);
  if (!status.ok()) return status.with_context(path);
  file->root_ = fb::GetModel(file->data_);
  return file;
}

}  // namespace trajrt
