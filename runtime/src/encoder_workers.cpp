#include "encoder_workers.h"

#include <algorithm>
#include <atomic>
#include <cstring>

#include "trajrt/dcheck.h"

namespace trajrt::detail {

Status EncoderWorkers::prepare(const std::vector<AgentRuntime>& agents, size_t parts,
                               const kernels::KernelTable& kernels) {
  parts_.clear();
  if (parts < 2) return Status::Ok();
  parts_.resize(parts);
  for (std::vector<GraphExecutor>& part : parts_) {
    part.resize(agents.size());
    for (size_t ai = 0; ai < agents.size(); ++ai) {
      const GraphExecutor& primary = agents[ai].encoder;
      TRAJRT_RETURN_IF_ERROR(part[ai].prepare(primary.graph(), kClaimRows, kernels));
      part[ai].share_weights_of(primary);
      TRAJRT_DCHECK(part[ai].shares_weights_with(primary));
    }
  }
  return Status::Ok();
}

void EncoderWorkers::copy_rows(const std::vector<int>& which, const GraphExecutor& from, size_t from_row,
                               GraphExecutor& to, size_t to_row, size_t rows) {
  for (int v : which) {
    const float* src = from.value(v);
    if (!src) continue;  // a value no op reads has no buffer
    const size_t n = from.size(v);
    std::memcpy(to.value(v) + to_row * n, src + from_row * n, rows * n * sizeof(float));
  }
}

void EncoderWorkers::encode(AgentRuntime& ar, size_t agent_type, WorkerPool& pool) {
  const size_t rows = ar.count;
  if (parts_.empty() || rows < 2) {
    ar.encoder.run(rows, ar.fhi.data());
    return;
  }
  TRAJRT_DCHECK(parts_.size() >= pool.threads() && agent_type < parts_[0].size());
  // Claims of at most kClaimRows rows, as many for each participant and as even as the rows
  // allow: claim i is rows [i R / n, (i + 1) R / n).
  const size_t parts = pool.threads();
  const size_t claims = std::min(rows, parts * ((rows + parts * kClaimRows - 1) / (parts * kClaimRows)));
  struct Claims {
    EncoderWorkers& self;
    AgentRuntime& ar;
    size_t agent_type, rows, count;
    std::atomic<size_t> next;                    // the next claim's index
    static size_t run(void* ctx, size_t part) {  // returns the rows this part encoded
      auto* c = static_cast<Claims*>(ctx);
      GraphExecutor& primary = c->ar.encoder;
      GraphExecutor& mine = c->self.parts_[part][c->agent_type];
      const GraphDef& g = primary.graph();
      size_t done = 0;
      for (;;) {
        const size_t claim = c->next.fetch_add(1, std::memory_order_relaxed);
        if (claim >= c->count) return done;
        const size_t begin = claim * c->rows / c->count, n = (claim + 1) * c->rows / c->count - begin;
        copy_rows(g.inputs, primary, begin, mine, 0, n);
        mine.run(n, c->ar.fhi.data() + begin);
        copy_rows(g.outputs, mine, 0, primary, begin, n);
        done += n;
      }
    }
  };
  Claims c{*this, ar, agent_type, rows, claims, {0}};
  pool.run(&Claims::run, &c, rows, claims);
}

}  // namespace trajrt::detail
