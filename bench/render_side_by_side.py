#!/usr/bin/python3
"""bench/render_side_by_side.py [BUILD/side_by_side.json]: the side-by-side results as the
markdown tables of docs/performance.md (µs per agent, median and p99, and the ratios; the
ratios' columns are "X / trajrt" for every engine but trajrt fp32, so trajrt bf16's is its
time over fp32's). Runs without a bf16 row render it as "—"; where the bf16 runs fell back to
fp32 (a CPU without avx512_bf16), the heading says so.

bench/render_side_by_side.py --summary RUN.json [RUN.json ...]: one line per run for the 25-mode
output at 10 / 50 / 200 agents (the best export's and trajrt fp32's µs per agent, and their
ratio), the table that compares runs."""
import json
import os
import sys
import time


def summary(paths, agents=(10, 50, 200)):
    print("| run (UTC) | load at the start / end | best ORT export, µs per agent | trajrt fp32, µs per agent | "
          "best ORT / trajrt fp32 |")
    print("|---|---|---|---|---|")
    for path in paths:
        j = json.load(open(path))
        med = {(r["engine"], r["variant"], r["agents"]): r["median_us_per_agent"] for r in j["results"]
               if r["output"] == "modes"}
        best = [min(v for (e, _, n), v in med.items() if e == "onnxruntime" and n == a) for a in agents]
        ours = [med[("trajrt", "", a)] for a in agents]
        m = j["machine"]
        when = j.get("started") or time.strftime("%H:%M", time.gmtime(os.path.getmtime(path))) + " (file time, the end)"
        print(f"| {when} | {m['loadavg_start'][0]:.2f} / {m['loadavg_end'][0]:.2f} | "
              + " / ".join(f"{b:.0f}" for b in best) + " | " + " / ".join(f"{t:.1f}" for t in ours) + " | "
              + " / ".join(f"{b / t:.2f}×" for b, t in zip(best, ours)) + " |")


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--summary":
        return summary(sys.argv[2:])
    path = sys.argv[1] if len(sys.argv) > 1 else "build/side_by_side.json"
    j = json.load(open(path))
    cols = [("trajrt", ""), ("trajrt", "bf16"), ("onnxruntime", "gathered"), ("onnxruntime", "hoisted"), ("onnxruntime", "plain"),
            ("pytorch", "plain")]
    names = ["trajrt", "trajrt bf16", "ORT gathered", "ORT hoisted", "ORT plain", "PyTorch eager"]
    ort_cols = [c for c in cols if c[0] == "onnxruntime"]
    by = {}
    for r in j["results"]:
        by[(r["output"], r["agents"], r["engine"], r["variant"])] = r
    outputs = []
    for r in j["results"]:
        if r["output"] not in outputs:
            outputs.append(r["output"])
    agents = sorted({r["agents"] for r in j["results"]})
    m = j["machine"]
    paths = sorted({r["kernel_path"] for r in j["results"] if r["engine"] == "trajrt" and "kernel_path" in r})
    print(f"Model {j['model']}; {m['cpu']}, {m['nproc']} cores, trajrt kernel path {', '.join(paths) or '?'}, load average {m['loadavg_start'][0]:.2f} at the start "
          f"and {m['loadavg_end'][0]:.2f} at the end; PyTorch {j['torch']['torch']} on {j['torch']['blas_loaded']}; "
          f"all outputs match trajrt: {'yes' if j['all_checks_ok'] else 'NO'}.\n")
    if any(r["engine"] == "trajrt" and r["variant"] == "bf16" and r.get("precision") != "bf16" for r in j["results"]):
        print("The \"trajrt bf16\" runs ran fp32: this CPU has no avx512_bf16, so bf16 falls back to fp32 "
              "(with a note) and those columns are a second fp32 run.\n")
    for out in outputs:
        label = out if out != "samples" else f"samples ({j['samples']})"
        print(f"**{label}**: µs per agent, median (p99)\n")
        print("| agents | threads | " + " | ".join(names) + " | best ORT export | best ORT / trajrt | best ORT / trajrt bf16 | "
              + " | ".join(f"{n} / trajrt" for n in names[1:]) + " |")
        print("|---|---|" + "---|" * (2 * len(names) + 2))
        for n in agents:
            cells, med = [], {}
            threads = ""
            for (engine, variant) in cols:
                r = by.get((out, n, engine, variant))
                if not r:
                    cells.append("—")
                    continue
                med[(engine, variant)] = r["median_us_per_agent"]
                threads = threads or str(r["threads"])
                cells.append(f"{r['median_us_per_agent']:.1f} ({r['p99_us_per_agent']:.1f})")
            base = med.get(("trajrt", ""))
            ratios = [f"{med[c] / base:.2f}×" if base and c in med else "—" for c in cols[1:]]
            present = [c for c in ort_cols if c in med]
            best = min(present, key=lambda c: med[c]) if present else None
            b16 = med.get(("trajrt", "bf16"))
            best_cells = ([best[1], f"**{med[best] / base:.2f}×**" if base else "—",
                           f"**{med[best] / b16:.2f}×**" if b16 else "—"] if best else ["—", "—", "—"])
            print(f"| {n} | {threads} | " + " | ".join(cells + best_cells + ratios) + " |")
        print()


if __name__ == "__main__":
    main()
