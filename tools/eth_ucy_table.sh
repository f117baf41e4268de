#!/usr/bin/env bash
# The full ETH/UCY table (docs/results/eth_ucy.md): the 10 released pedestrian models on
# their five test sets, ML / best-of-20 / KDE NLL, with the central derivative (what the
# weights expect) and the causal one, next to the published numbers.
#   tools/eth_ucy_table.sh [--metrics ml,bo20,kde] [--causal-metrics ml]
# Takes long (the KDE NLL decodes 2000 samples per node-timestep: ~70M decoder rows per
# model family); runs the two model families in parallel, one per core. Results are kept
# in build/eth_ucy/ and reused when present (delete them to rerun).
set -euo pipefail
cd "$(dirname "$0")/.."
metrics=ml,bo20,kde
causal_metrics=ml,bo20,kde
while [[ $# -gt 0 ]]; do
  case "$1" in
    --metrics) metrics=$2; shift 2 ;;
    --causal-metrics) causal_metrics=$2; shift 2 ;;
    *) echo "usage: $0 [--metrics LIST] [--causal-metrics LIST]" >&2; exit 2 ;;
  esac
done
shared=${TRAJRT_SHARED_DIR:-../shared}
tools/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j2 --target trajrt trajrt_schema_generate > /dev/null
tests/convert_all.sh build "$shared"
out=build/eth_ucy
mkdir -p "$out"

run() {  # derivative family metrics
  local json="$out/$1_$2.json"
  [[ -s "$json" ]] && return 0
  build/bin/trajrt eval --model "build/models/{dataset}_$2.trajrt" --data "$shared/trajectron/raw" \
    --derivative "$1" --metrics "$3" --seed 0 --csv "$out/$1_$2.csv" --json > "$out/$1_$2.txt"
  tail -n 1 "$out/$1_$2.txt" > "$json"
}
for d in central causal; do
  m=$metrics
  [[ $d == causal ]] && m=$causal_metrics
  run "$d" attention_radius_3 "$m" &
  run "$d" vel "$m" &
  wait
done
/usr/bin/python3 tools/render_eth_ucy.py "$out" "$shared/docs/published.md" > docs/results/eth_ucy.md
echo "wrote docs/results/eth_ucy.md"
