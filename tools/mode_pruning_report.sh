#!/usr/bin/env bash
# Measurements behind docs/results/mode_pruning.md (latent-mode pruning):
#   1. kept-mode counts at eps = 1e-2, 1e-3, 1e-4 on the five ETH/UCY test sets
#      (attention_radius_3 models, ML pass);
#   2. metric deltas pruned vs unpruned on eth and hotel, and the sampling noise of the
#      unpruned metrics (reruns with other seeds);
#   3. end-to-end latency for 25-mode output, pruned vs unpruned, from one bench run.
# Writes raw JSON into build/mode_pruning/.
set -euo pipefail
cd "$(dirname "$0")/.."
shared=${TRAJRT_SHARED_DIR:-../shared}
out=${TRAJRT_PRUNING_OUT:-build/mode_pruning}
bin=${TRAJRT_BIN:-build/bin/trajrt}  # a copy keeps a long run independent of rebuilds
mkdir -p "$out"
eval_json() {  # name args...
  local name=$1; shift
  [[ -s "$out/$name.json" ]] || "$bin" eval --json "$@" | tail -n 1 > "$out/$name.json"
}
for eps in 1e-2 1e-3 1e-4; do
  eval_json "kept_$eps" --model "build/models/{dataset}_attention_radius_3.trajrt" --data "$shared/trajectron/raw" \
    --derivative central --metrics ml --prune-mass "$eps"
done
for d in eth hotel; do
  for seed in 0 1 2; do
    eval_json "${d}_full_seed$seed" --model "build/models/${d}_attention_radius_3.trajrt" \
      --data "$shared/trajectron/raw/$d/test" --derivative central --seed "$seed"
  done
  for eps in 1e-2 1e-3 1e-4; do
    eval_json "${d}_pruned_$eps" --model "build/models/${d}_attention_radius_3.trajrt" \
      --data "$shared/trajectron/raw/$d/test" --derivative central --seed 0 --prune-mass "$eps"
  done
done
# One bench run: every eps back to back on the same scenes (50 synthetic pedestrians, and
# the ETH test scene at its busiest step), 25-mode output, two threads.
for eps in 0 1e-4 1e-3 1e-2; do
  "$bin" bench --model build/models/eth_attention_radius_3.trajrt --agents 50 --output modes \
    --threads 2 --iterations 400 --prune-mass "$eps" --json | tail -n 1 > "$out/bench_$eps.json"
  "$bin" bench --model build/models/eth_attention_radius_3.trajrt --data "$shared/trajectron/raw/eth/test/biwi_eth.txt" \
    --t 960 --output modes --threads 2 --iterations 1000 --prune-mass "$eps" --json | tail -n 1 > "$out/bench_eth_t960_$eps.json"
done
echo "raw results in $out"
