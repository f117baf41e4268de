#!/usr/bin/python3
"""bench/render_floor_table.py RUNS.jsonl: the floor table of docs/performance.md ("Against the
FMA-peak floor") from `trajrt bench --output modes --threads 2 --precision fp32|bf16 --json`
last lines, fp32 and bf16 back to back at each agent count, any number of rounds. Per agent
count: the median over the rounds of µs per agent, and the range over the rounds of
floor_ratio, of bf16 / fp32 (each round's bf16 call over the fp32 call just before it) and of
the FMA peak the runs measured. Runs are grouped by the precision asked for
(`precision_requested`): on a CPU without avx512_bf16 a bf16 request runs fp32, and the table
says so under it instead of leaving the bf16 columns out."""
import collections
import json
import sys


def main():
    rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    by = collections.defaultdict(list)
    for r in rows:
        by[(r["agents"], r.get("precision_requested", r["precision"]))].append(r)
    print("| agents | fp32 µs/agent | fp32 floor_ratio | bf16 µs/agent | bf16 floor_ratio | bf16 / fp32 | FMA peak GFLOP/s |")
    print("|---|---|---|---|---|---|---|")
    med = lambda xs: sorted(xs)[len(xs) // 2]
    rng = lambda xs: f"{min(xs):.2f}–{max(xs):.2f}"
    for n in sorted({k[0] for k in by}):
        f, b = by[(n, "fp32")], by[(n, "bf16")]
        ratio = [bb["median_us"] / ff["median_us"] for ff, bb in zip(f, b)]
        peaks = [r["fma_peak_gflops"] for r in f + b]
        cells = lambda runs: [f"{med([r['median_us_per_agent'] for r in runs]):.1f}",
                              rng([r["floor_ratio"] for r in runs])] if runs else ["–", "–"]
        row = [str(n)] + cells(f) + cells(b) + [rng(ratio) if ratio else "–", f"{min(peaks):.0f}–{max(peaks):.0f}"]
        print("| " + " | ".join(row) + " |")
    fell_back = sorted({r["kernel_path"] for r in rows if r.get("precision_requested") == "bf16" and r["precision"] != "bf16"})
    if fell_back:
        print(f"\nThe bf16 columns ran fp32: kernel path {', '.join(fell_back)} has no bf16 product (no avx512_bf16).")


if __name__ == "__main__":
    main()
