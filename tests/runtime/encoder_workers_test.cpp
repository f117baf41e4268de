// EncoderWorkers (encoder_workers.h): the encoder of a batch run in claims on the pool's
// threads gives the primary executor's outputs bit for bit, for any batch size and thread
// count, on models with edges and attention, a map, a robot and a bidirectional history
// LSTM. Every claim goes through a participant's own executor (the caller's too), so the
// row offsets of the copies in and out are exercised even when the helpers do not join.
#include "encoder_workers.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "trajrt/model.h"

namespace trajrt::detail {
namespace {

struct Arena {
  explicit Arena(size_t bytes) : p(static_cast<unsigned char*>(std::aligned_alloc(64, std::max<size_t>(64, bytes)))) {
    std::memset(p, 0, std::max<size_t>(64, bytes));
  }
  ~Arena() { std::free(p); }
  unsigned char* p;
};

// The graph inputs of rows [0, rows) with seeded values: states in [-3, 3], masks 0 or 1,
// first history indices anywhere in the history.
void fill_inputs(AgentRuntime& ar, size_t rows, int history, std::mt19937& rng) {
  std::uniform_real_distribution<float> value(-3.f, 3.f);
  for (int v : ar.encoder.graph().inputs) {
    float* dst = ar.encoder.value(v);
    if (!dst) continue;
    const bool mask = ar.encoder.graph().values[static_cast<size_t>(v)].role == ValueRole::EdgeMask;
    for (size_t i = 0; i < rows * ar.encoder.size(v); ++i) dst[i] = mask ? float(rng() % 2) : value(rng);
  }
  for (size_t r = 0; r < rows; ++r) ar.fhi[r] = static_cast<int>(rng() % static_cast<unsigned>(history));
}

std::vector<float> outputs_of(const GraphExecutor& e, size_t rows) {
  std::vector<float> all;
  for (int v : e.graph().outputs) all.insert(all.end(), e.value(v), e.value(v) + rows * e.size(v));
  return all;
}

class EncoderWorkersTest : public ::testing::TestWithParam<std::string> {};

TEST_P(EncoderWorkersTest, ClaimsOnEveryThreadGiveThePrimaryRunBitForBit) {
  auto model = Model::load(std::string(TRAJRT_TEST_MODELS_DIR) + "/" + GetParam() + ".trajrt");
  ASSERT_TRUE(model.ok()) << model.status().message();
  const kernels::KernelTable& k = *kernels::select_kernels(nullptr);
  constexpr size_t kMaxRows = 50;
  const int history = (*model)->hyperparameters.maximum_history_length + 1;
  for (size_t threads : {2, 3}) {
    std::vector<AgentRuntime> agents((*model)->graph().agents.size());
    size_t bytes = 0;
    for (size_t ai = 0; ai < agents.size(); ++ai) {
      ASSERT_TRUE(agents[ai].encoder.prepare((*model)->graph().agents[ai].encoder, kMaxRows, k).ok());
      agents[ai].fhi.assign(kMaxRows, 0);
      bytes += (agents[ai].encoder.arena_bytes() + 63) / 64 * 64;
    }
    EncoderWorkers workers;
    ASSERT_TRUE(workers.prepare(agents, threads, k).ok());
    size_t worker_bytes = 0;
    workers.for_each_executor([&](GraphExecutor& e) { worker_bytes += (e.arena_bytes() + 63) / 64 * 64; });
    Arena arena(bytes), worker_arena(worker_bytes);
    size_t at = 0;
    for (AgentRuntime& ar : agents) {
      ar.encoder.bind(arena.p + at);
      at += (ar.encoder.arena_bytes() + 63) / 64 * 64;
    }
    at = 0;
    workers.for_each_executor([&](GraphExecutor& e) {
      e.bind(worker_arena.p + at);
      at += (e.arena_bytes() + 63) / 64 * 64;
    });
    WorkerPool pool(threads);
    for (size_t ai = 0; ai < agents.size(); ++ai) {
      AgentRuntime& ar = agents[ai];
      for (size_t rows : {size_t{2}, size_t{7}, size_t{37}, kMaxRows}) {
        std::mt19937 rng(static_cast<unsigned>(rows * 31 + ai));
        fill_inputs(ar, rows, history, rng);
        ar.encoder.run(rows, ar.fhi.data());
        const std::vector<float> expected = outputs_of(ar.encoder, rows);
        for (int v : ar.encoder.graph().outputs)  // the claims must write every output row
          std::memset(ar.encoder.value(v), 0xff, rows * ar.encoder.size(v) * sizeof(float));
        ar.count = rows;
        workers.encode(ar, ai, pool);
        const std::vector<float> got = outputs_of(ar.encoder, rows);
        ASSERT_EQ(got.size(), expected.size());
        EXPECT_EQ(std::memcmp(got.data(), expected.data(), got.size() * sizeof(float)), 0)
            << GetParam() << " type " << ai << ", " << rows << " rows on " << threads << " threads";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EncoderWorkersTest,
                         ::testing::Values("eth_attention_radius_3", "ped_birnn", "robot", "veh_cnn_nodist",
                                           "birnn_two_edge_types"));

}  // namespace
}  // namespace trajrt::detail
