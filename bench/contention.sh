#!/usr/bin/env bash
# bench/contention.sh [--model M.trajrt] [--agents "1 10 50"] [--iterations K] [--rounds R] [--baseline OLD_TRAJRT]
#                     [--baseline-model OLD.trajrt] [--build DIR] [--json FILE]
# Two decoder threads against one, on an idle machine and with one CPU hog (a busy loop that
# this script starts and stops itself): `trajrt bench --output modes` at each agent count on
# 1 and 2 threads, with the ratio 2 threads / 1 thread. On a machine of two cores the hog
# takes one of them, which is the normal case on a robot's computer. With --baseline, the
# two-thread latency of another trajrt binary (e.g. the previous commit's), idle and busy, is
# measured in the same run, interleaved, for an old/new comparison (--baseline-model: the same model
# converted for that binary, when its schema differs). The conditions are interleaved
# round by round (R rounds, default 3; the median of the rounds is reported, and the range of
# the per-round ratios, since one round's ratio moves by several percent on a shared VM) so
# that a change in the machine's background load affects them alike; the load average is
# printed with the table.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$PWD/build
model=""
agents="1 10 50"
iterations=300
rounds=3
baseline=""
baseline_model=""
json=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --model) model=$2; shift 2 ;;
    --agents) agents=$2; shift 2 ;;
    --iterations) iterations=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --baseline) baseline=$(realpath "$2"); shift 2 ;;
    --baseline-model) baseline_model=$(realpath "$2"); shift 2 ;;
    --build) build=$(realpath -m "$2"); shift 2 ;;
    --json) json=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "contention.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [[ ! -x $build/bin/trajrt ]]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" -j"${TRAJRT_JOBS:-2}" --target trajrt trajrt_schema_generate >/dev/null
fi
if [[ -z $model ]]; then
  model=$build/models/eth_vel.trajrt
  [[ -f $model ]] || tests/convert_all.sh "$build" "${TRAJRT_SHARED_DIR:-../shared}" >/dev/null
fi
json=${json:-$build/contention.json}
baseline_model=${baseline_model:-$model}

hog_pid=""
start_hog() { (while :; do :; done) & hog_pid=$!; sleep 0.5; }
stop_hog() {
  if [[ -n $hog_pid ]]; then
    kill "$hog_pid" 2>/dev/null || true
    wait "$hog_pid" 2>/dev/null || true  # killed: non-zero by design
  fi
  hog_pid=""
}
trap stop_hog EXIT

bench() {  # binary model agents threads -> median us
  "$1" bench --model "$2" --agents "$3" --output modes --threads "$4" --iterations "$iterations" --json |
    tail -n 1 | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["median_us"])'
}

results=$(mktemp)
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for ((round = 1; round <= rounds; ++round)); do
  for n in $agents; do
    for t in 1 2; do
      echo "idle $n $t $(bench "$build/bin/trajrt" "$model" "$n" "$t")" >> "$results"
      if [[ -n $baseline && $t == 2 ]]; then
        echo "baseline $n $t $(bench "$baseline" "$baseline_model" "$n" "$t")" >> "$results"
      fi
    done
    start_hog
    for t in 1 2; do echo "hog $n $t $(bench "$build/bin/trajrt" "$model" "$n" "$t")" >> "$results"; done
    if [[ -n $baseline ]]; then
      echo "baselinehog $n 2 $(bench "$baseline" "$baseline_model" "$n" 2)" >> "$results"
    fi
    stop_hog
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)" >&2

/usr/bin/python3 - "$results" "$json" "$(cut -d' ' -f1-3 /proc/loadavg)" <<'PY'
import json, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    cond, n, t, us = line.split()
    rows.setdefault((cond, int(n), int(t)), []).append(float(us))
med = {k: statistics.median(v) for k, v in rows.items()}
agents = sorted({n for _, n, _ in med})
has_base = any(c == "baseline" for c, _, _ in med)
head = ("| agents | idle 1 thread | idle 2 threads | idle 2/1 | busy 1 thread | busy 2 threads | busy 2/1 |"
        " busy 2/1 per round |")
sep = "|---|---|---|---|---|---|---|---|"
if has_base:
    head += " baseline idle 2 threads | new/baseline idle | baseline busy 2 threads | new/baseline busy |"
    sep += "---|---|---|---|"
rounds = len(rows[("idle", agents[0], 1)])
def ratio_range(a, b):  # per-round a/b: "min-max"
    r = [x / y for x, y in zip(rows[a], rows[b])]
    return min(r), max(r)
print(f"25-mode `trajrt bench`, median of {rounds} interleaved rounds, us per call; busy = one CPU hog running")
print(head)
print(sep)
out = []
for n in agents:
    i1, i2, h1, h2 = (med[(c, n, t)] for c, t in (("idle", 1), ("idle", 2), ("hog", 1), ("hog", 2)))
    lo, hi = ratio_range(("hog", n, 2), ("hog", n, 1))
    line = f"| {n} | {i1:.0f} | {i2:.0f} | {i2 / i1:.2f} | {h1:.0f} | {h2:.0f} | {h2 / h1:.2f} | {lo:.2f}-{hi:.2f} |"
    rec = {"agents": n, "idle_1": i1, "idle_2": i2, "busy_1": h1, "busy_2": h2,
           "idle_ratio": i2 / i1, "busy_ratio": h2 / h1, "busy_ratio_per_round": [lo, hi], "rounds": rounds}
    if has_base:
        b, bh = med[("baseline", n, 2)], med[("baselinehog", n, 2)]
        line += f" {b:.0f} | {i2 / b:.2f} | {bh:.0f} | {h2 / bh:.2f} |"
        rec.update(baseline_idle_2=b, new_over_baseline=i2 / b, baseline_busy_2=bh, new_over_baseline_busy=h2 / bh)
    print(line)
    out.append(rec)
json.dump({"rows": out, "load_after": sys.argv[3]}, open(sys.argv[2], "w"), indent=1)
PY
rm -f "$results"
