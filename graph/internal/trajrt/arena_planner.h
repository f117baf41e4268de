// ArenaPlanner: places buffers with known lifetimes into one arena.
//
// Each buffer has a size in bytes and a lifetime [first_use, last_use] in
// execution steps (inclusive). Two buffers whose lifetimes overlap never share
// bytes; buffers whose lifetimes are disjoint may. Placement is greedy, largest
// buffer first, each at the lowest offset (aligned) that does not collide with
// an already placed, lifetime-overlapping buffer (the scheme of TFLite Micro's
// GreedyMemoryPlanner). It is not optimal, but deterministic and O(n^2).
//
// Red zones (sanitizer builds): with red_zone > 0, every buffer gets bytes of its own,
// followed by red_zone bytes that no buffer uses, and poison_red_zones() marks those
// poisoned for AddressSanitizer once the arena exists. An op that writes past its buffer
// then hits poisoned memory and ASan reports it, although the whole arena is one heap
// block. Buffers do not share bytes in this mode (a red zone shared with a buffer of
// another lifetime could not stay poisoned), so the arena is larger. The default is on
// exactly when the build has AddressSanitizer.
//
// Planning happens once when a predictor is built; it allocates its own small
// vectors then, never afterwards. The arena itself is allocated by the caller
// with arena_bytes(). Not thread-safe; use from one thread, then read freely.
#pragma once

#include <cstddef>
#include <vector>

namespace trajrt {

class ArenaPlanner {
 public:
  static const size_t kDefaultRedZone;  // 64 bytes under AddressSanitizer, else 0

  explicit ArenaPlanner(size_t alignment = 64, size_t red_zone = kDefaultRedZone)
      : alignment_(alignment), red_zone_(red_zone) {}

  // Returns the buffer's id (0, 1, ...). Sizes of 0 are allowed (offset 0).
  int add_buffer(size_t bytes, int first_use, int last_use);

  // Computes offsets; call after the last add_buffer.
  void plan();

  size_t offset(int id) const { return offsets_[static_cast<size_t>(id)]; }
  size_t arena_bytes() const { return arena_bytes_; }
  size_t num_buffers() const { return buffers_.size(); }

  // True if two buffers with overlapping lifetimes overlap in memory (for tests).
  bool any_buffers_overlap() const;

  // Poisons every red zone of `arena` (arena_bytes() bytes); a no-op without red zones or
  // without ASan. Freeing the arena afterwards is fine: ASan's allocator resets a block's
  // poisoning when it hands the block out again.
  void poison_red_zones(unsigned char* arena) const;

 private:
  struct Buffer {
    size_t bytes;
    int first_use, last_use;
  };
  void plan_shared();
  void plan_apart();
  size_t alignment_;
  size_t red_zone_;
  std::vector<Buffer> buffers_;
  std::vector<size_t> offsets_;
  size_t arena_bytes_ = 0;
};

}  // namespace trajrt
