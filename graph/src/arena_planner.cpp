#include "trajrt/arena_planner.h"

#include <algorithm>
#include <numeric>

#if defined(__SANITIZE_ADDRESS__)
#define TRAJRT_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TRAJRT_ASAN 1
#endif
#endif
#ifdef TRAJRT_ASAN
#include <sanitizer/asan_interface.h>
#endif

namespace trajrt {

#ifdef TRAJRT_ASAN
const size_t ArenaPlanner::kDefaultRedZone = 64;
#else
const size_t ArenaPlanner::kDefaultRedZone = 0;
#endif

int ArenaPlanner::add_buffer(size_t bytes, int first_use, int last_use) {
  buffers_.push_back({bytes, first_use, std::max(first_use, last_use)});
  return static_cast<int>(buffers_.size() - 1);
}

void ArenaPlanner::plan() {
  if (red_zone_ > 0)
    plan_apart();
  else
    plan_shared();
}

// Each buffer in bytes of its own, a red zone after it.
void ArenaPlanner::plan_apart() {
  auto round_up = [&](size_t v) { return (v + alignment_ - 1) / alignment_ * alignment_; };
  offsets_.assign(buffers_.size(), 0);
  arena_bytes_ = 0;
  for (size_t id = 0; id < buffers_.size(); ++id) {
    offsets_[id] = arena_bytes_;
    arena_bytes_ = round_up(arena_bytes_ + buffers_[id].bytes + red_zone_);
  }
}

void ArenaPlanner::plan_shared() {
  const size_t n = buffers_.size();
  offsets_.assign(n, 0);
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return buffers_[a].bytes > buffers_[b].bytes; });
  auto round_up = [&](size_t v) { return (v + alignment_ - 1) / alignment_ * alignment_; };

  std::vector<size_t> placed;                    // ids already placed
  std::vector<std::pair<size_t, size_t>> taken;  // [begin, end) of lifetime-overlapping placed buffers
  arena_bytes_ = 0;
  for (size_t id : order) {
    const Buffer& b = buffers_[id];
    taken.clear();
    for (size_t other : placed) {
      const Buffer& o = buffers_[other];
      if (o.bytes == 0 || o.last_use < b.first_use || b.last_use < o.first_use) continue;
      taken.emplace_back(offsets_[other], offsets_[other] + o.bytes);
    }
    std::sort(taken.begin(), taken.end());
    size_t candidate = 0;
    for (const auto& [begin, end] : taken) {
      if (candidate + b.bytes <= begin) break;
      candidate = std::max(candidate, round_up(end));
    }
    offsets_[id] = candidate;
    arena_bytes_ = std::max(arena_bytes_, round_up(candidate + b.bytes));
    placed.push_back(id);
  }
}

void ArenaPlanner::poison_red_zones([[maybe_unused]] unsigned char* arena) const {
#ifdef TRAJRT_ASAN
  if (red_zone_ == 0) return;
  // ASan poisons in 8-byte granules: a zone starts at the first whole granule after the
  // buffer, so a buffer whose size is not a multiple of 8 keeps up to 7 bytes unguarded.
  for (size_t id = 0; id < buffers_.size(); ++id) {
    const size_t begin = (offsets_[id] + buffers_[id].bytes + 7) / 8 * 8;
    const size_t end = id + 1 < buffers_.size() ? offsets_[id + 1] : arena_bytes_;
    if (end > begin) ASAN_POISON_MEMORY_REGION(arena + begin, end - begin);
  }
#endif
}

bool ArenaPlanner::any_buffers_overlap() const {
  for (size_t a = 0; a < buffers_.size(); ++a)
    for (size_t b = a + 1; b < buffers_.size(); ++b) {
      const Buffer &x = buffers_[a], &y = buffers_[b];
      if (x.bytes == 0 || y.bytes == 0) continue;
      const bool live_together = !(x.last_use < y.first_use || y.last_use < x.first_use);
      const bool share_bytes = offsets_[a] < offsets_[b] + y.bytes && offsets_[b] < offsets_[a] + x.bytes;
      if (live_together && share_bytes) return true;
    }
  return false;
}

}  // namespace trajrt
