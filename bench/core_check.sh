#!/usr/bin/env bash
# bench/core_check.sh [--model eth_vel] [--agents 50] [--rounds 2] [--build DIR] [--json FILE]
# Whether this machine's cores are alike right now. On each CPU the process may use, pinned
# with taskset: the minimum of 15 kernels_benchmark runs of the FMA probe, the recurrent
# product (384x128 at 250 rows), the GRU cell and the GMM heads; then a one-thread
# `trajrt bench --output modes` at --agents agents with its floor_ratio. Rounds alternate
# the CPUs. The table gives each CPU's times and their ratio to the fastest CPU's.
#
# Why: on a shared host one vCPU can lose 10-20 % on every kernel that reads its operands from
# cache while its register-resident FMA probe loses nothing (another tenant's work on the
# same physical core contends for the load ports and the L1, not for the FMA pipes). bench's
# floor is that probe, as issue [5/5] defines it, so a two-thread floor_ratio then rises by
# half that loss with no change in trajrt. Run this beside a floor window to tell the two apart.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$PWD/build
model=eth_vel
agents=50
rounds=2
json=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --model) model=$2; shift 2 ;;
    --agents) agents=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --build) build=$(realpath -m "$2"); shift 2 ;;
    --json) json=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "core_check.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -n $json ]] || json=$build/core_check.json
kernels=$build/bin/kernels_benchmark
trajrt=$build/bin/trajrt
model_file=$build/models/$model.trajrt
for f in "$kernels" "$trajrt" "$model_file"; do
  [[ -e $f ]] || { echo "core_check.sh: $f is missing (run tools/test.sh first)" >&2; exit 2; }
done
command -v taskset > /dev/null || { echo "core_check.sh: taskset (util-linux) is needed" >&2; exit 2; }
# The CPUs this process may run on, as a list (taskset prints ranges such as 0-1,4).
cpus=$(taskset -pc $$ | sed 's/.*: //' | tr ',' '\n' |
  awk -F- '{ if (NF == 2) for (c = $1; c <= $2; ++c) print c; else print $1 }')
# The kernel path runtime dispatch picks on this CPU (avx512 on the Zen 5 kind, avx2 on CPUs
# without AVX-512): the kernels are timed on that path, the one the bench call runs.
path=$("$trajrt" bench --model "$model_file" --agents 1 --threads 1 --iterations 1 --json | tail -1 |
  /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["kernel_path"])')
filter="^(fma_peak|linear_packed_384x128|gru_cell_hoisted_h128|gmm_heads_6x128)/$path(/250)?\$"
lines=$(mktemp)
trap 'rm -f "$lines"' EXIT
load_before=$(uptime)
for r in $(seq "$rounds"); do
  for c in $cpus; do
    k=$(taskset -c "$c" "$kernels" --benchmark_filter="$filter" --benchmark_min_time=0.05 \
      --benchmark_repetitions=15 --benchmark_format=json 2> /dev/null |
      /usr/bin/python3 -c 'import json, sys; print(json.dumps(json.load(sys.stdin)))')
    b=$(taskset -c "$c" "$trajrt" bench --model "$model_file" --agents "$agents" --threads 1 --output modes \
      --iterations 40 --json | tail -1)
    printf '{"cpu": %s, "round": %s, "kernels": %s, "bench": %s}\n' "$c" "$r" "$k" "$b" >> "$lines"
  done
done
load_after=$(uptime)
/usr/bin/python3 - "$lines" "$json" "$load_before" "$load_after" "$path" << 'EOF'
import collections, json, sys
lines, out, before, after, path = sys.argv[1:]
runs = [json.loads(l) for l in open(lines)]
kmin = collections.defaultdict(lambda: collections.defaultdict(list))  # cpu -> kernel -> times
gflops = collections.defaultdict(lambda: collections.defaultdict(list))  # cpu -> kernel -> rates
ratio = collections.defaultdict(list)
for r in runs:
    for b in r["kernels"]["benchmarks"]:
        if b.get("run_type") == "iteration":
            name = b["run_name"].split("/")[0]
            kmin[r["cpu"]][name].append(b["real_time"])
            if "GFLOP/s" in b:
                gflops[r["cpu"]][name].append(b["GFLOP/s"])
    ratio[r["cpu"]].append(r["bench"]["floor_ratio"])
names = ["fma_peak", "linear_packed_384x128", "gru_cell_hoisted_h128", "gmm_heads_6x128"]
for c in kmin:
    missing = [n for n in names if not kmin[c][n]]
    if missing:  # the CPUs differ in the kernel paths they can run
        sys.exit(f"core_check.sh: no {path} run of {', '.join(missing)} on CPU {c}")
best = {n: min(min(kmin[c][n]) for c in kmin) for n in names}
rows = []
for c in sorted(kmin):
    t = {n: min(kmin[c][n]) for n in names}
    # The recurrent product's best rate against the probe's on the same CPU: about 0.96 on a
    # core of its own here, lower when the core's load ports or L1 are shared.
    share = max(gflops[c]["linear_packed_384x128"]) / max(gflops[c]["fma_peak"])
    rows.append({"cpu": c, "min_ns": t, "vs_fastest": {n: t[n] / best[n] for n in names},
                 "product_vs_probe": share, "one_thread_floor_ratio": sorted(ratio[c])})
json.dump({"load_before": before, "load_after": after, "kernel_path": path, "cpus": rows}, open(out, "w"), indent=1)
print(f"Kernel path {path}. Load at the start: `{before.strip()}`; at the end: `{after.strip()}`.\n")
print("| CPU | FMA probe | recurrent product | GRU cell | heads | product / probe, GFLOP/s | one-thread floor_ratio |")
print("|---|---|---|---|---|---|---|")
for row in rows:
    cells = " | ".join(f"{row['vs_fastest'][n]:.2f}" for n in names)
    fr = "–".join(f"{x:.2f}" for x in (row["one_thread_floor_ratio"][0], row["one_thread_floor_ratio"][-1]))
    print(f"| {row['cpu']} | {cells} | {row['product_vs_probe']:.2f} | {fr} |")
print("\nKernel times as a multiple of the fastest CPU's (minimum of 15 runs each); product / probe:")
print("the recurrent product's best rate over the FMA probe's on that CPU.")
EOF
