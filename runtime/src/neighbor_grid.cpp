#include "trajrt/neighbor_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "trajrt/scene_inputs.h"

namespace trajrt {
namespace {

constexpr double kMaxCellIndex = 1 << 30;  // beyond: a far position (see the header)

size_t power_of_two_at_least(size_t n) {
  size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

}  // namespace

void NeighborGrid::reserve(size_t max_agents, size_t max_steps) {
  max_agents_ = max_agents;
  max_steps_ = max_steps;
  const size_t items = max_agents * max_steps;
  cell_of_.assign(items, Cell{});
  bucket_start_.assign(power_of_two_at_least(2 * std::max<size_t>(items, 1)) + 1, 0);
  item_bucket_.assign(items, 0);
  item_agent_.assign(items, 0);
  sorted_.assign(items, 0);
  far_.assign(items, 0);
  far_start_.assign(max_steps + 1, 0);
  stamp_.assign(max_agents, 0);
  generation_ = 0;
  candidates_.assign(max_agents, 0);
  built_ = false;
}

size_t NeighborGrid::bucket_of(size_t step, int32_t x, int32_t y) const {
  const uint64_t h = static_cast<uint64_t>(static_cast<uint32_t>(x)) * 0x9E3779B97F4A7C15ull ^
                     static_cast<uint64_t>(static_cast<uint32_t>(y)) * 0xC2B2AE3D27D4EB4Full ^
                     static_cast<uint64_t>(step) * 0x165667B19E3779F9ull;
  return static_cast<size_t>(h ^ (h >> 29)) & bucket_mask_;
}

void NeighborGrid::build(const Scene& scene, int t, const int* offsets, size_t num_offsets, double cell_width) {
  agents_ = scene.agents;
  num_agents_ = scene.num_agents;
  t_ = t;
  cached_node_ = SIZE_MAX;
  built_ = scene.num_agents <= max_agents_ && num_offsets <= max_steps_;
  if (!built_) return;
  // An infinite width maps every finite position to cell 0.
  const double inv_width = std::isinf(cell_width) ? 0.0 : 1.0 / cell_width;
  size_t items = 0, far = 0;
  num_steps_ = 0;
  for (size_t k = 0; k < num_offsets; ++k) {
    const int s = t - offsets[k];
    if (s < 0) continue;  // edge_scaling skips steps before 0 too
    far_start_[num_steps_] = far;
    Cell* cells = &cell_of_[num_steps_ * max_agents_];
    for (size_t i = 0; i < num_agents_; ++i) {
      Cell& c = cells[i];
      c.kind = Kind::Absent;
      const AgentTrack& a = scene.agents[i];
      if (!SceneInputs::present(a, s)) continue;
      const double* p = SceneInputs::state_at(a, s);
      const float fx = static_cast<float>(p[0]), fy = static_cast<float>(p[1]);
      if (!std::isfinite(fx) || !std::isfinite(fy)) continue;  // never adjacent
      const double gx = std::floor(static_cast<double>(fx) * inv_width);
      const double gy = std::floor(static_cast<double>(fy) * inv_width);
      if (!(std::fabs(gx) <= kMaxCellIndex && std::fabs(gy) <= kMaxCellIndex)) {
        c.kind = Kind::Far;
        far_[far++] = i;
        continue;
      }
      c = Cell{static_cast<int32_t>(gx), static_cast<int32_t>(gy), Kind::Near};
      item_agent_[items++] = i;
    }
    ++num_steps_;
  }
  far_start_[num_steps_] = far;

  // Counting sort of the near items into buckets (at least twice as many as items).
  bucket_mask_ = power_of_two_at_least(2 * std::max<size_t>(items, 1)) - 1;
  const size_t buckets = bucket_mask_ + 1;
  std::fill(bucket_start_.begin(), bucket_start_.begin() + static_cast<long>(buckets + 1), 0);
  size_t item = 0;
  for (size_t si = 0; si < num_steps_; ++si)
    for (size_t i = 0; i < num_agents_; ++i) {
      const Cell& c = cell_of_[si * max_agents_ + i];
      if (c.kind != Kind::Near) continue;
      item_bucket_[item] = bucket_of(si, c.x, c.y);
      ++bucket_start_[item_bucket_[item]];
      ++item;
    }
  for (size_t b = 1; b < buckets; ++b) bucket_start_[b] += bucket_start_[b - 1];
  bucket_start_[buckets] = items;
  for (size_t k = items; k-- > 0;) sorted_[--bucket_start_[item_bucket_[k]]] = item_agent_[k];
}

void NeighborGrid::add_candidate(size_t agent) {
  if (stamp_[agent] == generation_) return;
  stamp_[agent] = generation_;
  candidates_[num_candidates_++] = agent;
}

void NeighborGrid::add_bucket(size_t step, int32_t x, int32_t y) {
  const size_t b = bucket_of(step, x, y);
  // A bucket may hold other cells' agents too (hash collisions): extra candidates only.
  for (size_t k = bucket_start_[b]; k < bucket_start_[b + 1]; ++k) add_candidate(sorted_[k]);
}

NeighborGrid::Candidates NeighborGrid::candidates(size_t node) {
  if (!built_ || node >= num_agents_) return {};
  if (node == cached_node_) return {candidates_.data(), num_candidates_};
  if (++generation_ == 0) {  // wrapped: old stamps could collide with the new generation
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    generation_ = 1;
  }
  num_candidates_ = 0;
  for (size_t si = 0; si < num_steps_; ++si) {
    const Cell* cells = &cell_of_[si * max_agents_];
    const Cell& c = cells[node];
    if (c.kind == Kind::Absent) continue;
    if (c.kind == Kind::Far) {  // a far node: every agent indexed at this step
      for (size_t i = 0; i < num_agents_; ++i)
        if (cells[i].kind != Kind::Absent) add_candidate(i);
      continue;
    }
    for (int32_t dy = -1; dy <= 1; ++dy)
      for (int32_t dx = -1; dx <= 1; ++dx) add_bucket(si, c.x + dx, c.y + dy);
    for (size_t k = far_start_[si]; k < far_start_[si + 1]; ++k) add_candidate(far_[k]);
  }
  std::sort(candidates_.begin(), candidates_.begin() + static_cast<long>(num_candidates_));
  cached_node_ = node;
  return {candidates_.data(), num_candidates_};
}

}  // namespace trajrt
