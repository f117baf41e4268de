#!/usr/bin/env bash
# bench/cost_vs_agents.sh [--model eth_vel] [--agents "1 2 5 10 20 50 100 200 500 1000"]
#                         [--outputs "ml modes"] [--series NAME=ARGS]... [--threads 1] [--iterations K]
#                         [--build DIR] [--json FILE] [--no-docs]
# Cost per agent against the number of agents: `trajrt bench --json` on the synthetic scene
# (pedestrians 1.6 m apart, so the neighbours per agent do not grow with N) at each agent
# count, for each output and each series, then bench/render_cost_vs_agents.py writes
# docs/results/cost_vs_agents.svg and the generated section of docs/performance.md
# (unless --no-docs). A series is a name and extra bench arguments, e.g.
#   --series fp32=  --series "bf16=--precision bf16"
# (default: one series, fp32, no extra arguments). The machine's load (`uptime`) before and
# after the run goes into the JSON (default BUILD/cost_vs_agents.json) and the table.
# Timing: K calls for N <= 10 agents, max(10, K*10/N) for more (default K = 200), after a warm-up.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
build=$repo/build
model=eth_vel
agents="1 2 5 10 20 50 100 200 500 1000"
outputs="ml modes"
threads=1
iterations=200
json=""
docs=1
series=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --model) model=$2; shift 2 ;;
    --agents) agents=$2; shift 2 ;;
    --outputs) outputs=$2; shift 2 ;;
    --series) series+=("$2"); shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --iterations) iterations=$2; shift 2 ;;
    --build) build=$(realpath -m "$2"); shift 2 ;;
    --json) json=$2; shift 2 ;;
    --no-docs) docs=0; shift ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "cost_vs_agents.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ ${#series[@]} -gt 0 ]] || series=("fp32=")
json=${json:-$build/cost_vs_agents.json}
trajrt=$build/bin/trajrt
model_file=$build/models/$model.trajrt
[[ -x $trajrt ]] || { echo "cost_vs_agents.sh: $trajrt missing (build the trajrt target)" >&2; exit 1; }
[[ -f $model_file ]] || { echo "cost_vs_agents.sh: $model_file missing (tests/convert_all.sh $build ../shared)" >&2; exit 1; }

lines=$(mktemp)
trap 'rm -f "$lines"' EXIT
load_start=$(uptime)
for s in "${series[@]}"; do
  name=${s%%=*}
  read -r -a extra <<< "${s#*=}"
  for out in $outputs; do
    for n in $agents; do
      k=$iterations
      (( n > 10 )) && k=$(( iterations * 10 / n > 10 ? iterations * 10 / n : 10 ))
      echo "== $name $out $n agents ($k calls)" >&2
      row=$("$trajrt" bench --model "$model_file" --agents "$n" --output "$out" --threads "$threads" \
              --iterations "$k" "${extra[@]}" --json | tail -n 1)
      printf '{"series": "%s", "bench": %s}\n' "$name" "$row" >> "$lines"
    done
  done
done
load_end=$(uptime)

/usr/bin/python3 - "$lines" "$json" "$model" "$load_start" "$load_end" <<'EOF'
import json, sys
lines, out, model, start, end = sys.argv[1:6]
rows = []
for line in open(lines):
    r = json.loads(line)
    rows.append(dict(r["bench"], series=r["series"]))
json.dump({"model": model, "uptime_start": start.strip(), "uptime_end": end.strip(), "results": rows},
          open(out, "w"), indent=1)
EOF
echo "cost_vs_agents.sh: wrote $json" >&2
if (( docs )); then
  /usr/bin/python3 bench/render_cost_vs_agents.py "$json" docs/results/cost_vs_agents.svg docs/performance.md
fi
