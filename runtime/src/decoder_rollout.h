// DecoderRollout: one worker's decoder — for a range of agents of one type it
// runs the decoder initial graph and the step body over rows = agents x modes
// (GMM mean fed back) or agents x samples, tile by tile, then the dynamics, and
// writes the outputs into the Prediction.
//
// Each worker thread owns one DecoderRollout (its own executors, arena region and
// row scratch) and reads the step-0 tables (decoder_step0.h) and the packed weights all
// rollouts of a predictor share, built once at create and read-only after; several rollouts read the same encoder
// outputs and write disjoint agents' outputs, so they run concurrently without locks. A row's result does not depend on
// which tile or worker computes it (the kernels treat rows independently; random streams are keyed by (seed, agent,
// sample)), so outputs are identical for any thread count and tile size.
//
// Allocation: prepare() only; decode() allocates nothing.
#pragma once

#include <memory>
#include <vector>

#include "agent_runtime.h"
#include "deadline.h"
#include "decoder_step0.h"
#include "random.h"
#include "trajrt/precision.h"
#include "trajrt/prediction.h"
#include "trajrt/scene.h"

namespace trajrt::detail {

struct DecodeJob {
  size_t agent_type = 0;
  RowKind kind = RowKind::mode;
  size_t per_agent = 0;               // rows per agent
  size_t row_begin = 0, row_end = 0;  // the rows of one claim (agent-major; see decode_on_workers)
  bool all_modes = false;             // rows are the joint modes 0..K^N-1 (else the most likely, for kind == mode)
  bool table = false;                 // mode rows from the mode table (AgentRuntime::table_*)
  // Under a deadline: no claim starts after it has passed, except of the table's
  // required rows (the most likely modes).
  const Deadline* deadline = nullptr;
  const PredictRequest* request = nullptr;
  const Scene* scene = nullptr;
  int t = 0;
};

class DecoderRollout {
 public:
  // step0: built by build_decoder_step0 for `agents`, shared with the other rollouts.
  // `precision` bf16: the step graph's recurrent products in bf16 (GraphExecutor::prepare;
  // the caller has checked the path has them, choose_precision).
  // `share_weights`: an already prepared rollout of the same predictor whose packed
  // weights this one reads too (GraphExecutor::share_weights_of), or null.
  Status prepare(const std::vector<AgentRuntime>& agents, std::shared_ptr<const DecoderStep0> step0, size_t tile_rows,
                 int horizon, const kernels::KernelTable& kernels, Precision precision = Precision::fp32,
                 const DecoderRollout* share_weights = nullptr);
  size_t arena_bytes() const { return arena_bytes_; }
  size_t tile_rows() const { return tile_; }
  void bind(unsigned char* arena);

  void decode(const std::vector<AgentRuntime>& agents, const DecodeJob& job, float dt, Prediction& out);

 private:
  struct Executors {
    GraphExecutor initial, step;
  };
  // Rows [group_begin_[g], group_begin_[g + 1]) of a tile belong to one agent.
  size_t group_rows(size_t rows);
  // decode()'s phases, once per tile of `rows` rows.
  void set_up_rows(const AgentRuntime& ar, const DecodeJob& job, size_t first, size_t rows, GraphExecutor& init,
                   Prediction& out);
  void start_step_loop(const AgentRuntime& ar, const DecodeJob& job, size_t rows, Executors& exec);
  void roll_steps(const AgentRuntime& ar, const DecodeJob& job, size_t rows, GraphExecutor& step_body);
  void write_outputs(const AgentRuntime& ar, const DecodeJob& job, size_t rows, float dt, Prediction& out);

  std::vector<Executors> exec_;                // per agent type
  std::shared_ptr<const DecoderStep0> step0_;  // per agent type; shared read-only
  std::vector<size_t> offsets_;
  size_t arena_bytes_ = 0;
  size_t tile_ = 0;
  int horizon_ = 0;
  const kernels::KernelTable* kernels_ = nullptr;
  std::vector<StepGaussian> step_gmm_;   // [tile][PH]
  std::vector<float> actions_;           // [tile][PH][2]
  std::vector<size_t> row_agent_;        // batch entry per row
  std::vector<int> row_z_, row_sample_;  // row_z_: the joint mode
  std::vector<int> row_hot_;             // [tile][N]: where joint mode row_z_ has its ones in z
  std::vector<RowRandom> row_rng_;
  std::vector<size_t> group_begin_;               // [tile + 1]
  std::vector<float> group_x_, group_sum_, gh0_;  // [tile][X], [tile][3H], [tile][3H]
};

class WorkerPool;

// Rows one claim takes at most under a deadline: the deadline is checked between claims,
// so this bounds the overrun (about 16 rows' decoder time per thread), while keeping the
// GEMM's row blocking.
constexpr size_t kDeadlineClaimRows = 8;

// Runs `job` for its type's `count` batch entries. The pool's threads (one rollout each)
// claim the job's rows in chunks from a shared counter until none is left: rows, not
// agents, so that a lone agent's modes also use both cores, and claimed, not split in
// advance, so that a thread the scheduler has not run yet leaves its share to the others.
// Returns how many rows were decoded: all of them, or under job.deadline a prefix of the
// mode table (claims are handed out in table order and every claim made is finished).
size_t decode_on_workers(std::vector<DecoderRollout>& rollouts, WorkerPool& pool,
                         const std::vector<AgentRuntime>& agents, const DecodeJob& job, size_t count, float dt,
                         Prediction& out);

}  // namespace trajrt::detail
