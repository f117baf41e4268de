#!/usr/bin/env python3
"""Writes docs/results/bf16.md, every sentence of it, from the runs of tools/bf16_report.sh.

usage: render_bf16.py REPORT_DIR FP32_EVAL_DIR BF16_EVAL_DIR > bf16.md

REPORT_DIR holds goldens.jsonl (`trajrt check-golden --json`, fp32 then bf16 per golden
file), and, when the bench ran, bench.jsonl (`trajrt bench --json`) and bench_load.txt
(`uptime` before and after). The eval dirs hold eth_ucy_table.sh's
central_<family>_<dataset>_<ml|bo20>.json, fp32 and bf16.
"""
import json
import math
import os
import sys

DATASETS = ["eth", "hotel", "univ", "zara1", "zara2"]
FAMILIES = ["attention_radius_3", "vel"]
METRICS = [("ml_ade", "ML ADE", "ml"), ("ml_fde", "ML FDE", "ml"), ("bo20_ade", "best-of-20 ADE", "bo20"),
           ("bo20_fde", "best-of-20 FDE", "bo20")]
SE_TARGET = 0.1  # issue 18: |bf16 - fp32| under 0.1 of the standard error


def read_jsonl(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def fmt(v):
    return "inf" if v >= 1e299 else f"{v:.1e}"


def golden_section(rows):
    out = ["## Error against the goldens", "",
           "`trajrt check-golden --precision bf16 --json` on every offline golden file of "
           "`../shared/trajectron/goldens` (the goldens are the fp32 contract: bf16 is expected to exceed "
           "their tolerances on the decoder's outputs). Per field that bf16 changes: the largest and the "
           "99th-percentile error of bf16, and fp32's largest error and tolerance from the same check. Metres "
           "for paths, relative for covariances, as `check-golden` reports them.", "",
           "| model | golden | field | values | bf16 max | bf16 p99 | fp32 max | tolerance |",
           "|---|---|---|--:|--:|--:|--:|--:|"]
    fp32 = {(r["model"], r["golden"]): r for r in rows if r["precision"] == "fp32"}
    unchanged, paths = set(), set()
    for r in rows:
        if r["precision"] != "bf16":
            continue
        paths.add(r["kernel_path"])
        ref = fp32.get((r["model"], r["golden"]), {"fields": {}})
        for name, f in r["fields"].items():
            g = ref["fields"].get(name, {})
            if f["max_error"] == g.get("max_error"):
                unchanged.add(name)
                continue
            out.append(f"| {os.path.basename(r['model'])} | {os.path.basename(r['golden'])} | {name} | "
                       f"{f['compared']} | {fmt(f['max_error'])} | {fmt(f['p99_error'])} | "
                       f"{fmt(g.get('max_error', float('nan')))} | {f['tolerance']:.0e} |")
    fp32_ok = all(r["ok"] for r in fp32.values())
    out += ["", "Fields whose bf16 error equals fp32's on every file that has them (the encoders, the scene "
            "graph: computed before the decoder): " + (", ".join(sorted(unchanged)) or "none") + ".",
            f"Kernel path of the bf16 runs: {', '.join(sorted(paths)) or 'none (no bf16 run)'}. "
            f"Every golden passes in fp32 in the same run: {'yes' if fp32_ok else 'NO'}."]
    return out


def load_eval(d, family, dataset, group):
    path = os.path.join(d, f"central_{family}_{dataset}_{group}.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def eval_section(fp32_dir, bf16_dir):
    out = ["## ETH/UCY: bf16 against fp32", "",
           "The published-table script run both ways: `tools/eth_ucy_table.sh` (fp32, `build/eth_ucy/`) and "
           "`tools/eth_ucy_table.sh --metrics ml,bo20 --causal-metrics none --precision bf16` "
           "(`build/eth_ucy_bf16/`), central derivative, seed 0 (best-of-20 draws the same z and samples "
           "both ways). Each cell: the bf16 value, and (bf16 - fp32) / SE with SE the fp32 standard error. "
           f"Target: |delta| < {SE_TARGET} SE on all five sets.", ""]
    worst, missing = 0.0, 0
    for family in FAMILIES:
        out += [f"### {family} models", "", "| metric | " + " | ".join(DATASETS) + " |",
                "|---|" + "---|" * len(DATASETS)]
        for key, label, group in METRICS:
            cells = []
            for ds in DATASETS:
                a, b = load_eval(fp32_dir, family, ds, group), load_eval(bf16_dir, family, ds, group)
                if a is None or b is None:
                    cells.append("not run")
                    missing += 1
                    continue
                delta = (b[key] - a[key]) / a[key + "_se"]
                worst = max(worst, abs(delta))
                cells.append(f"{b[key]:.4f} ({delta:+.3f} SE)")
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        out.append("")
    verdict = "met" if worst < SE_TARGET and missing == 0 else "NOT met"
    out.append(f"Largest |delta|: {worst:.3f} SE over the runs present ({missing} cells not run): target {verdict}.")
    return out


def bench_section(report):
    rows = read_jsonl(os.path.join(report, "bench.jsonl"))
    if not rows:
        return ["## One bench run", "", "Not run (`tools/bf16_report.sh --skip-bench`)."]
    with open(os.path.join(report, "bench_load.txt")) as f:
        load = [line.strip() for line in f if line.strip()]
    out = ["## One bench run (not a claim)", "",
           "`trajrt bench --model build/models/eth_vel.trajrt --agents A --output modes --threads 2 "
           "--iterations K --precision P --json`, fp32 and bf16 back to back. `uptime` before and after: "
           + "; ".join(f"`{line}`" for line in load)
           + ". The machine is shared (2 cores): read the ratio, not the times. The floor ratio is the call's "
           "median over the fp32 FMA-peak floor that `bench` measures in the same call (`floor_ratio`: the "
           "call's FLOPs at the peak of a register-resident FMA probe on its threads); below 1 is faster "
           "than any fp32 engine can be.", "",
           "| agents | fp32 us/agent | bf16 us/agent | bf16 / fp32 | fp32 floor ratio | bf16 floor ratio | kernels |",
           "|--:|--:|--:|--:|--:|--:|---|"]
    by = {(r["agents"], r["precision"]): r for r in rows}
    for agents in sorted({r["agents"] for r in rows}):
        a, b = by.get((agents, "fp32")), by.get((agents, "bf16"))
        if a and b:
            floor = [f"{r['floor_ratio']:.2f}" if "floor_ratio" in r else "—" for r in (a, b)]
            out.append(f"| {agents} | {a['median_us_per_agent']:.1f} | {b['median_us_per_agent']:.1f} | "
                       f"{b['median_us'] / a['median_us']:.2f} | {floor[0]} | {floor[1]} | {b['kernel_path']} |")
    return out


def main():
    report, fp32_dir, bf16_dir = sys.argv[1], sys.argv[2], sys.argv[3]
    lines = ["# The opt-in bf16 decoder", "",
             "This page is written, all of it, by `tools/bf16_report.sh` (renderer: `tools/render_bf16.py`); "
             "do not edit it by hand.", "",
             "`PredictorOptions::precision = Precision::bf16` (and `OnlineOptions::precision`; CLI "
             "`--precision bf16` on `predict`, `eval`, `bench` and `check-golden`) runs the decoder step's "
             "recurrent product W_hh·h on bf16 weights with fp32 accumulation (`VDPBF16PS`, "
             "`kernels/simd/avx512_bf16_kernels.cpp`). W_hh is rounded to bf16 (nearest, ties to even) once, "
             "at create; the hidden state is rounded to bf16 only as that product's input. Everything else "
             "stays fp32: the encoders, W_ih and the hoisted input products, the step-0 table, the gates and "
             "the cell update, the GMM heads and the dynamics.", "",
             "Where it runs: the `avx512` path on CPUs with `avx512_bf16` (checked once at start; `trajrt "
             "inspect` says whether this CPU has it), and the `scalar` path, whose bf16 product is a bit-exact "
             "emulation of the instruction (the reference `tests/kernels/bf16_kernel_test.cpp` holds the "
             "AVX-512 kernel to, bit for bit). Elsewhere the predictor runs fp32: `Predictor::precision()` "
             "says so, `precision_note()` says why, and the CLI prints that note on stderr. `bench --json`, "
             "`eval --json`, `check-golden --json` and `inspect --json` report the precision "
             "(`\"precision\"`).", "",
             "`tests/runtime/bf16_predictor_test.cpp` holds bf16 on the ETH scene to max 1e-2 m and p99 "
             "5e-3 m for the most-likely path and the modes (about twice the measured values below).", ""]
    lines += golden_section(read_jsonl(os.path.join(report, "goldens.jsonl")))
    lines += [""] + eval_section(fp32_dir, bf16_dir)
    lines += [""] + bench_section(report)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
