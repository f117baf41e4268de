// ArenaPlanner: places buffers with known lifetimes into one arena.
//
// Each buffer has a size in bytes and a lifetime [first_use, last_use] in
// execution steps (inclusive). Two buffers whose lifetimes overlap never share
// bytes; buffers whose lifetimes are disjoint may. Placement is greedy, largest
// buffer first, each at the lowest offset (aligned) that does not collide with
// an already placed, lifetime-overlapping buffer (the scheme of TFLite Micro's
// GreedyMemoryPlanner). It is not optimal, but deterministic and O(n^2).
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
  explicit ArenaPlanner(size_t alignment = 64) : alignment_(alignment) {}

  // Returns the buffer's id (0, 1, ...). Sizes of 0 are allowed (offset 0).
  int add_buffer(size_t bytes, int first_use, int last_use);

  // Computes offsets; call after the last add_buffer.
  void plan();

  size_t offset(int id) const { return offsets_[static_cast<size_t>(id)]; }
  size_t arena_bytes() const { return arena_bytes_; }
  size_t num_buffers() const { return buffers_.size(); }

  // True if two buffers with overlapping lifetimes overlap in memory (for tests).
  bool any_buffers_overlap() const;

 private:
  struct Buffer {
    size_t bytes;
    int first_use, last_use;
  };
  size_t alignment_;
  std::vector<Buffer> buffers_;
  std::vector<size_t> offsets_;
  size_t arena_bytes_ = 0;
};

}  // namespace trajrt
