#!/usr/bin/env bash
# Writes docs/results/bf16.md, all of it (renderer: tools/render_bf16.py), from:
#   1. `trajrt check-golden --precision bf16 --json` (and fp32, for the contract column) on
#      every offline golden file of ../shared/trajectron/goldens: max and p99 error per field;
#   2. the published-table script run both ways: tools/eth_ucy_table.sh (fp32, its cached
#      runs in build/eth_ucy/; run it first) and tools/eth_ucy_table.sh --precision bf16
#      (build/eth_ucy_bf16/), ML and best-of-20, central derivative: the bf16 - fp32 deltas
#      in units of the fp32 standard error (the target: under 0.1 on all five sets);
#   3. one bench run, fp32 and bf16 back to back at 10, 50 and 200 agents, 25 modes, two
#      threads, with `uptime` before and after (a loaded machine: read the ratio), and each
#      call's time over the fp32 FMA-peak floor measured in the same call (floor_ratio).
#   tools/bf16_report.sh [--skip-bench | --bench-only]
# --bench-only runs step 3 alone (in a quiet window) and renders nothing; a later
# --skip-bench run renders the page with that bench run (bench.jsonl is kept, not rerun).
# Raw JSON goes to build/bf16_report/ (golden checks rerun each time; the evals are cached
# as eth_ucy_table.sh caches them).
set -euo pipefail
cd "$(dirname "$0")/.."
bench=1 only_bench=0
[[ "${1:-}" == --skip-bench ]] && bench=0
[[ "${1:-}" == --bench-only ]] && only_bench=1
shared=${TRAJRT_SHARED_DIR:-../shared}
out=build/bf16_report
bin=build/bin/trajrt
cmake --build build -j2 --target trajrt > /dev/null
tests/convert_all.sh build "$shared" > /dev/null
# On a CPU without avx512_bf16 every bf16 run falls back to fp32: the page would report fp32
# against itself as bf16's error and speed. The runtime's own dispatch says what a bf16 run runs.
ran=$("$bin" bench --model build/models/eth_vel.trajrt --agents 1 --threads 1 --iterations 1 --precision bf16 \
  --json 2> /dev/null | tail -n 1 | /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["precision"])')
if [[ $ran != bf16 ]]; then
  echo "bf16_report.sh: --precision bf16 runs $ran on this CPU (no avx512_bf16); run it on one that has" >&2
  exit 2
fi
mkdir -p "$out"

# 3. One bench run (first: it is the part a busy machine spoils).
if ((bench)); then
  uptime > "$out/bench_load.txt"
  : > "$out/bench.jsonl"
  for agents in 10 50 200; do
    for p in fp32 bf16; do
      "$bin" bench --model build/models/eth_vel.trajrt --agents "$agents" --output modes --threads 2 \
        --iterations "$((agents > 50 ? 50 : 200))" --precision "$p" --json | tail -n 1 >> "$out/bench.jsonl"
    done
  done
  uptime >> "$out/bench_load.txt"
fi
((only_bench)) && { echo "wrote $out/bench.jsonl"; exit 0; }

# 1. The goldens, offline files only (the online ones are the online predictor's).
: > "$out/goldens.jsonl"
for golden in "$shared"/trajectron/goldens/*/*.json; do
  model=$(basename "$(dirname "$golden")")
  for p in fp32 bf16; do
    line=$("$bin" check-golden --model "build/models/$model.trajrt" --golden "$golden" --precision "$p" --json |
      tail -n 1) || true  # exit 1: bf16 exceeds the fp32 tolerances, as expected
    [[ $(head -c 1 <<< "$line") == "{" ]] || { echo "bf16_report: $model $golden $p: no JSON" >&2; exit 1; }
    echo "$line" >> "$out/goldens.jsonl"
  done
done

# 2. The ETH/UCY table both ways (ML and best-of-20, central).
for d in eth hotel univ zara1 zara2; do
  for f in attention_radius_3 vel; do
    for m in ml bo20; do
      [[ -s "build/eth_ucy/central_${f}_${d}_${m}.json" ]] ||
        { echo "bf16_report: build/eth_ucy/central_${f}_${d}_${m}.json missing: run tools/eth_ucy_table.sh" >&2; exit 1; }
    done
  done
done
tools/eth_ucy_table.sh --metrics ml,bo20 --causal-metrics none --precision bf16

/usr/bin/python3 tools/render_bf16.py "$out" build/eth_ucy build/eth_ucy_bf16 > "$out/bf16.md.tmp"
mv "$out/bf16.md.tmp" docs/results/bf16.md
echo "wrote docs/results/bf16.md"
