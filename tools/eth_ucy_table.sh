#!/usr/bin/env bash
# Writes docs/results/eth_ucy.md, all of it: the 10 released pedestrian models on their
# five test sets, ML / best-of-20 / KDE NLL, with the central derivative (what the weights
# expect, next to the published numbers) and the causal one (what an online system has).
#   tools/eth_ucy_table.sh [--metrics ml,bo20,kde] [--causal-metrics ml,bo20,kde] [--precision fp32|bf16]
# Each (derivative, family, data set, metric) is one `trajrt eval` run whose JSON is kept
# in build/eth_ucy/ and reused when present (delete it to rerun); a run cut short leaves
# nothing, so the script can be stopped and restarted. The two model families run in
# parallel, one per core; within a family the cheap runs come first and the KDE NLL
# (2000 decoded samples per node-timestep; univ is 70 % of the node-timesteps) last.
# What has not been run shows as "not run" on the page.
# --precision bf16 runs the same evals with the opt-in bf16 decoder (`trajrt eval
# --precision bf16`) into build/eth_ucy_bf16/ and renders that page there, not into docs/:
# the published table is the fp32 contract; tools/bf16_report.sh compares the two runs.
set -euo pipefail
cd "$(dirname "$0")/.."
metrics=ml,bo20,kde
causal_metrics=ml,bo20,kde
precision=fp32
while [[ $# -gt 0 ]]; do
  case "$1" in
    --metrics) metrics=$2; shift 2 ;;
    --causal-metrics) causal_metrics=$2; shift 2 ;;
    --precision) precision=$2; shift 2 ;;
    *) echo "usage: $0 [--metrics LIST] [--causal-metrics LIST] [--precision fp32|bf16]" >&2; exit 2 ;;
  esac
done
shared=${TRAJRT_SHARED_DIR:-../shared}
bin=${TRAJRT_BIN:-build/bin/trajrt}  # a copy keeps a long run independent of rebuilds
tools/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j2 --target trajrt trajrt_schema_generate > /dev/null
tests/convert_all.sh build "$shared"
case "$precision" in
  fp32) out=build/eth_ucy page=docs/results/eth_ucy.md ;;
  bf16) out=build/eth_ucy_bf16 page=build/eth_ucy_bf16/eth_ucy.md ;;
  *) echo "eth_ucy_table: --precision must be fp32 or bf16" >&2; exit 2 ;;
esac
mkdir -p "$out"

wanted() {  # derivative metric: is the metric asked for with this derivative?
  local list=$metrics
  [[ $1 == causal ]] && list=$causal_metrics
  [[ ",$list," == *",$2,"* ]]
}

run() {  # derivative family dataset metric
  local name="$1_$2_$3_$4" json="$out/$1_$2_$3_$4.json"
  wanted "$1" "$4" || return 0
  [[ -s "$json" ]] && return 0
  local start=$SECONDS
  "$bin" eval --model "build/models/$3_$2.trajrt" --data "$shared/trajectron/raw/$3/test" \
    --derivative "$1" --metrics "$4" --seed 0 --precision "$precision" --json > "$out/$name.txt"
  tail -n 1 "$out/$name.txt" > "$json.tmp"
  [[ $(head -c 1 "$json.tmp") == "{" ]] || { echo "eth_ucy_table: $name: no JSON" >&2; return 1; }
  mv "$json.tmp" "$json"
  echo "eth_ucy_table: $name: $((SECONDS - start)) s"
}

family_runs() {  # family: every run of one model family, cheapest first
  local f=$1 d m ds
  for m in ml bo20; do
    for d in central causal; do
      for ds in eth hotel univ zara1 zara2; do run "$d" "$f" "$ds" "$m"; done
    done
  done
  for ds in eth hotel zara1 zara2 univ; do
    for d in central causal; do run "$d" "$f" "$ds" kde; done
  done
}

family_runs attention_radius_3 &
attention=$!
family_runs vel &
vel=$!
wait "$attention"
wait "$vel"
# Rendered to a temporary file first: a renderer that fails leaves the page as it was.
/usr/bin/python3 tools/render_eth_ucy.py "$out" "$shared/docs/published.md" > "$out/eth_ucy.md.tmp"
mv "$out/eth_ucy.md.tmp" "$page"
echo "wrote $page"
