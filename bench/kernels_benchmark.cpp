// Kernel throughput per dispatch path, at the shapes the decoder uses:
// the recurrent product C[M, 384] = h[M, 128] * W_hh^T, and the GRU cell.
// Reports GFLOP/s (kIsRate) so paths compare against the machine's FMA peak.
#include <benchmark/benchmark.h>

#include <random>
#include <type_traits>
#include <vector>

#include "trajrt/kernels/kernel_table.h"

namespace {

using trajrt::kernels::KernelTable;

std::vector<float> random_vec(size_t n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

// C[M, N] = x[M, K] * W^T + b with W packed for the path, in fp32 (Packed = float:
// pack_linear, linear_packed) or bf16 (uint16_t: the bf16 entries); GFLOP/s and rows/s.
template <class Packed = float>
void run_linear(benchmark::State& state, const KernelTable* k, size_t M, size_t K, size_t N) {
  constexpr bool bf16 = std::is_same_v<Packed, uint16_t>;
  auto x = random_vec(M * K), W = random_vec(N * K), b = random_vec(N);
  std::vector<Packed> packed(bf16 ? k->packed_bf16_words(N, K) : k->packed_floats(N, K));
  std::vector<float> y(M * N);
  if constexpr (bf16)
    k->pack_linear_bf16(W.data(), N, K, packed.data());
  else
    k->pack_linear(W.data(), N, K, packed.data());
  for (auto _ : state) {
    if constexpr (bf16)
      k->linear_packed_bf16(x.data(), K, M, K, packed.data(), b.data(), N, y.data(), N, false);
    else
      k->linear_packed(x.data(), K, M, K, packed.data(), b.data(), N, y.data(), N, false);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * M * K * N * 1e-9 * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(M) * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_LinearPacked(benchmark::State& state, const KernelTable* k) {
  run_linear(state, k, static_cast<size_t>(state.range(0)), 128, 384);
}

// The fused GMM heads: C[M, 6] = h[M, 128] * W^T (one narrow panel).
void BM_Heads(benchmark::State& state, const KernelTable* k) {
  run_linear(state, k, static_cast<size_t>(state.range(0)), 128, 6);
}

void BM_GruCell(benchmark::State& state, const KernelTable* k) {
  const size_t M = static_cast<size_t>(state.range(0)), H = 128;
  auto gi = random_vec(M * 3 * H), gh = random_vec(M * 3 * H), h = random_vec(M * H);
  for (auto _ : state) {
    k->gru_cell(gi.data(), gh.data(), M, H, h.data());
    benchmark::DoNotOptimize(h.data());
  }
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(M) * state.iterations(), benchmark::Counter::kIsRate);
}

// The decoder's per-step cell: gi from the hoisted part plus the 2-column action.
void BM_GruCellHoisted(benchmark::State& state, const KernelTable* k) {
  const size_t M = static_cast<size_t>(state.range(0)), H = 128;
  auto base = random_vec(M * 3 * H), a = random_vec(M * 2), Wa = random_vec(2 * 3 * H), gh = random_vec(M * 3 * H),
       h = random_vec(M * H);
  for (auto _ : state) {
    k->gru_cell_hoisted(base.data(), a.data(), 2, Wa.data(), gh.data(), M, H, h.data(), h.data());
    benchmark::DoNotOptimize(h.data());
  }
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(M) * state.iterations(), benchmark::Counter::kIsRate);
}

// The bf16 product at the recurrent shape (paths with linear_packed_bf16 only): x rounded
// to bf16 per call as the decoder does, W packed once.
void BM_LinearPackedBf16(benchmark::State& state, const KernelTable* k) {
  run_linear<uint16_t>(state, k, static_cast<size_t>(state.range(0)), 128, 384);
}

// The fp32 FMA peak of one core (KernelTable::fma_probe: register-resident chains), the
// rate the products above are compared to and `trajrt bench`'s floor is computed from.
void BM_FmaPeak(benchmark::State& state, const KernelTable* k) {
  uint64_t flops = 0;
  float sink = 0.f;
  for (auto _ : state) {
    flops += k->fma_probe(100000, &sink);
    benchmark::DoNotOptimize(sink);
  }
  state.counters["GFLOP/s"] = benchmark::Counter(static_cast<double>(flops) * 1e-9, benchmark::Counter::kIsRate);
}

// One registration per available path (unavailable paths are not listed).
int register_all() {
  size_t n = 0;
  const KernelTable* const* t = trajrt::kernels::available_kernels(&n);
  for (size_t i = 0; i < n; ++i) {
    benchmark::RegisterBenchmark((std::string("linear_packed_384x128/") + t[i]->name).c_str(), BM_LinearPacked, t[i])
        ->Arg(25)
        ->Arg(250)
        ->Arg(1000);
    benchmark::RegisterBenchmark((std::string("gru_cell_h128/") + t[i]->name).c_str(), BM_GruCell, t[i])->Arg(250);
    benchmark::RegisterBenchmark((std::string("gru_cell_hoisted_h128/") + t[i]->name).c_str(), BM_GruCellHoisted, t[i])
        ->Arg(250);
    benchmark::RegisterBenchmark((std::string("gmm_heads_6x128/") + t[i]->name).c_str(), BM_Heads, t[i])->Arg(250);
    benchmark::RegisterBenchmark((std::string("fma_peak/") + t[i]->name).c_str(), BM_FmaPeak, t[i]);
    if (t[i]->linear_packed_bf16)
      benchmark::RegisterBenchmark((std::string("linear_packed_bf16_384x128/") + t[i]->name).c_str(),
                                   BM_LinearPackedBf16, t[i])
          ->Arg(25)
          ->Arg(250)
          ->Arg(1000);
  }
  return 0;
}
const int registered = register_all();

}  // namespace

BENCHMARK_MAIN();
