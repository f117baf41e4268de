// EncoderWorkers: the offline Predictor's encoders on every thread of its worker pool.
//
// The encoder of an agent type runs once per predict() on the batch of that type's agents,
// before the decoder: on one thread, the pool's helpers would wait through it (about 60 us
// at 50 agents; run in claims, the most-likely output on two threads went 320 -> 288 us, a
// 25-mode call gains under 1 %). Here the batch's rows are split into claims that any
// pool participant may take. Each participant has its own executor per agent type, of
// kClaimRows rows, that reads the primary executor's packed weights
// (GraphExecutor::share_weights_of): for its claim it copies the rows of every graph input
// from the primary executor (AgentRuntime::encoder, filled by the scene front end), runs,
// and copies the rows of every graph output back. Rows are independent through every op
// (LSTMs by their own first history index, attention over their own neighbours), so the
// outputs are bit-identical to the primary's own run on all rows, for any thread count.
//
// The online predictor keeps its encoder on one thread: its rows carry LSTM state between
// steps (OpState), which a claim's executor would have to take over too.
//
// Allocation: prepare() only; the executors work in the owner's arena (for_each_executor:
// PredictorCore lays them out with its other executors); encode() allocates nothing.
#pragma once

#include <cstddef>
#include <vector>

#include "agent_runtime.h"
#include "graph_executor.h"
#include "trajrt/kernels/kernel_table.h"
#include "trajrt/status.h"
#include "worker_pool.h"

namespace trajrt::detail {

class EncoderWorkers {
 public:
  // The most rows a claim takes. Larger claims make the executors' arenas larger; smaller
  // ones pay each op's fixed cost more often. 50 agents on two threads: 4 claims of 12 or 13.
  static constexpr size_t kClaimRows = 16;

  // One executor per agent type for each of `parts` pool participants, on the primary
  // executors' graphs and weights (after PredictorCore::prepare_agent). parts < 2: none,
  // and encode() runs the primary executor itself.
  Status prepare(const std::vector<AgentRuntime>& agents, size_t parts, const kernels::KernelTable& kernels);
  // f(executor) for each executor, to size and bind their arena regions.
  template <class F>
  void for_each_executor(F&& f) {
    for (std::vector<GraphExecutor>& part : parts_)
      for (GraphExecutor& e : part) f(e);
  }

  // ar.encoder's graph on rows [0, ar.count) with ar.fhi, its outputs in ar.encoder's
  // values; `agent_type` is ar's index in the agents prepare() was given.
  void encode(AgentRuntime& ar, size_t agent_type, WorkerPool& pool);

 private:
  // Copies `rows` rows of each value `which` lists, from row `from_row` of `from` to row
  // `to_row` of `to` (executors of one graph).
  static void copy_rows(const std::vector<int>& which, const GraphExecutor& from, size_t from_row, GraphExecutor& to,
                        size_t to_row, size_t rows);

  std::vector<std::vector<GraphExecutor>> parts_;  // [participant][agent type]
};

}  // namespace trajrt::detail
