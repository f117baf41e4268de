#!/usr/bin/python3
"""bench/render_floor_table.py RUNS.jsonl: the floor table of docs/performance.md ("Against the
FMA-peak floor") from `trajrt bench --output modes --threads 2 --precision fp32|bf16 --json`
last lines, fp32 and bf16 back to back at each agent count, any number of rounds. Per agent
count: the median over the rounds of µs per agent, and the range over the rounds of
floor_ratio, of bf16 / fp32 (each round's bf16 call over the fp32 call just before it) and of
the FMA peak the runs measured."""
import collections
import json
import sys


def main():
    rows = [json.loads(line) for line in open(sys.argv[1]) if line.strip()]
    by = collections.defaultdict(list)
    for r in rows:
        by[(r["agents"], r["precision"])].append(r)
    print("| agents | fp32 µs/agent | fp32 floor_ratio | bf16 µs/agent | bf16 floor_ratio | bf16 / fp32 | FMA peak GFLOP/s |")
    print("|---|---|---|---|---|---|---|")
    med = lambda xs: sorted(xs)[len(xs) // 2]
    rng = lambda xs: f"{min(xs):.2f}–{max(xs):.2f}"
    for n in sorted({k[0] for k in by}):
        f, b = by[(n, "fp32")], by[(n, "bf16")]
        ratio = [bb["median_us"] / ff["median_us"] for ff, bb in zip(f, b)]
        peaks = [r["fma_peak_gflops"] for r in f + b]
        print(f"| {n} | {med([r['median_us_per_agent'] for r in f]):.1f} | {rng([r['floor_ratio'] for r in f])} | "
              f"{med([r['median_us_per_agent'] for r in b]):.1f} | {rng([r['floor_ratio'] for r in b])} | "
              f"{rng(ratio)} | {min(peaks):.0f}–{max(peaks):.0f} |")


if __name__ == "__main__":
    main()
