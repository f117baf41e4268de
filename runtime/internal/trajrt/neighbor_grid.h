// NeighborGrid: a spatial hash of the agents' positions at the few timesteps the
// edge scaling reads, so that finding the agents that may be connected to a node
// costs the size of its neighbourhood, not the size of the scene.
//
// Contract. After build(scene, t, ...), candidates(node) lists in ascending scene
// order, without repeats, a superset of every agent b that is adjacent to `node`
// at one of the indexed steps s: both present at s, float32 positions finite and
// float32 distance <= the largest attention radius. Only those agents can have a
// non-zero edge scaling (SceneInputs::edge_scaling skips steps without adjacency),
// so SceneInputs runs its exact scaling over this list and gets the neighbour sets,
// their order and every value of the full scan, bit for bit.
//
// Why the 3 x 3 cells around the node's cell are enough: cells are 1.01 x the largest
// radius wide, indices are floor(float32 position / width) computed in double (error
// < 1e-6 cell below |index| 2^30). Adjacent agents differ by at most radius x (1 + 3e-7)
// in each coordinate (four float32 roundings in the distance), less than one cell, so
// their indices differ by at most 1. Positions that are not finite in float32 (NaN, inf,
// or doubles beyond float range) are never adjacent (the distance is NaN or inf) and are
// not indexed. Finite positions whose cell index would pass +-2^30 are "far": every query
// at that step also visits them, and a far node visits every agent of the step. An
// infinite radius (width inf) puts everybody in one cell.
//
// Cost: build() is O(agents x steps) (a counting sort into 2^k >= 2 x items buckets);
// candidates() is O(c log c) for c candidates, and caches the last node's list.
// Allocation: reserve() only. Not thread-safe: one grid per thread (queries reuse scratch).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "trajrt/scene.h"

namespace trajrt {

class NeighborGrid {
 public:
  // The candidates of one node: scene indices, ascending.
  struct Candidates {
    const size_t* index = nullptr;
    size_t count = 0;
    const size_t* begin() const { return index; }
    const size_t* end() const { return index + count; }
  };

  // Sizes every table for scenes of up to `max_agents` agents indexed at up to
  // `max_steps` timesteps. The only call that allocates.
  void reserve(size_t max_agents, size_t max_steps);

  // Indexes `scene` at the steps t - offsets[i] that are >= 0, with cells `cell_width`
  // metres wide (> 0; inf: one cell). A scene larger than reserve()'s sizes leaves the
  // grid unbuilt (indexes() is false), never overruns.
  void build(const Scene& scene, int t, const int* offsets, size_t num_offsets, double cell_width);

  // True when the last build() indexed this very scene (same agent array and count) at t.
  bool indexes(const Scene& scene, int t) const {
    return built_ && scene.agents == agents_ && scene.num_agents == num_agents_ && t == t_;
  }

  // The agents that may be adjacent to `node` at an indexed step (the node itself
  // included when present). Valid until the next candidates() or build().
  Candidates candidates(size_t node);

 private:
  enum class Kind : uint8_t { Absent, Near, Far };
  struct Cell {
    int32_t x = 0, y = 0;
    Kind kind = Kind::Absent;
  };
  size_t bucket_of(size_t step, int32_t x, int32_t y) const;
  void add_candidate(size_t agent);
  void add_bucket(size_t step, int32_t x, int32_t y);

  size_t max_agents_ = 0, max_steps_ = 0;
  const AgentTrack* agents_ = nullptr;
  size_t num_agents_ = 0;
  int t_ = 0;
  bool built_ = false;
  size_t num_steps_ = 0;
  size_t bucket_mask_ = 0;            // buckets this build - 1 (a power of two)
  std::vector<Cell> cell_of_;         // [step][agent]
  std::vector<size_t> bucket_start_;  // [buckets + 1] into sorted_
  std::vector<size_t> item_bucket_;   // [items] scratch of the counting sort
  std::vector<size_t> item_agent_;    // [items]
  std::vector<size_t> sorted_;        // [items] agents grouped by bucket
  std::vector<size_t> far_;           // [items] far agents grouped by step
  std::vector<size_t> far_start_;     // [steps + 1] into far_
  std::vector<uint32_t> stamp_;       // [agent] == generation_: already a candidate
  uint32_t generation_ = 0;
  std::vector<size_t> candidates_;  // [max_agents]
  size_t num_candidates_ = 0;
  size_t cached_node_ = SIZE_MAX;
};

}  // namespace trajrt
