"""trajrt vs ONNX Runtime vs PyTorch eager on exactly the same inputs (run by bench/side_by_side.sh,
which sets the thread environment and installs onnxruntime-node).

For each agent count N: `trajrt bench --dump-inputs` writes the synthetic bench scene's encoder inputs
(as predict() builds them) and trajrt's outputs; standard-normal / uniform noise is added for the
samples graphs. Then, per output (modes, ml, samples) it times
  trajrt      trajrt bench --json (threads 2, 1 for a lone agent): whole predict() calls, scene graph
              and encoder-input building included; fp32, then --precision bf16 (the opt-in decoder);
  ORT         bench/ort_bench.js on the gathered, hoisted and plain exports (CPU EP, 2 intra-op
              threads, graph optimizations all): the graph only, inputs prepared; the table compares
              trajrt with the fastest export at each agent count and output, and names it;
  PyTorch     the plain export module evaluated eagerly (torch.set_num_threads(2), inference_mode);
checks each engine's outputs against trajrt's (modes/ml: p(z|x) and paths; samples: p(z|x) vs trajrt,
paths vs the PyTorch run on the same noise, since trajrt samples from its own generator), prints a
table of microseconds per agent with ratios to trajrt, and writes everything as JSON.
"""
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "converter"))

from trajrt_convert.bench_io import model_files, read_tensors, write_tensors  # noqa: E402
from trajrt_convert.onnx_export import VARIANTS, build_module, export_onnx, input_names  # noqa: E402

TOL = 1e-4  # m / probability; the engines agree to ~1e-6


def log(msg):
    print(msg, flush=True)


def iterations_for(n, k):
    """Fewer timed calls for large scenes (calls there take tens of ms)."""
    return int(max(10, min(k, round(k * 10 / n))))


def percentile(sorted_us, q):
    return sorted_us[min(len(sorted_us) - 1, int(q * len(sorted_us)))]


def time_torch(module, args, iterations):
    import torch

    warmup = max(5, iterations // 10)
    us = []
    with torch.inference_mode():
        # 0.5 s of calls first, as `trajrt bench` does (kSettle in tools/cli/bench_command.cpp).
        until = time.perf_counter() + 0.5
        while time.perf_counter() < until:
            module(*args)
        for i in range(warmup + iterations):
            a = time.perf_counter()
            out = module(*args)
            b = time.perf_counter()
            if i >= warmup:
                us.append((b - a) * 1e6)
    us.sort()
    return [t.numpy() for t in out], us[len(us) // 2], percentile(us, 0.99), len(us)


def torch_blas():
    import torch

    torch.randn(64, 64) @ torch.randn(64, 64)  # loads the BLAS
    with open("/proc/self/maps") as f:
        libs = sorted({line.split()[-1] for line in f if "blas" in line.lower() and "/" in line})
    cfg = torch.__config__.show()
    blas = re.search(r"BLAS_INFO=([^,\s]+)", cfg)
    lapack = re.search(r"LAPACK_INFO=([^,\s]+)", cfg)
    return {"torch": torch.__version__, "blas": blas.group(1) if blas else "unknown",
            "lapack": lapack.group(1) if lapack else "unknown",
            "blas_library": libs,
            "blas_loaded": ("OpenBLAS" if any("openblas" in x for x in libs) else
                            "reference BLAS (netlib, Debian libblas3)" if any("/blas/libblas" in x for x in libs)
                            else ", ".join(libs) or "unknown"),
            "config": cfg.strip().splitlines()}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build", default=os.path.join(REPO, "build"))
    p.add_argument("--shared", default=os.environ.get("TRAJRT_SHARED_DIR", os.path.join(REPO, "..", "shared")))
    p.add_argument("--model", default="eth_vel")
    p.add_argument("--agents", default="1 10 50 200")
    p.add_argument("--outputs", default="modes ml samples")
    p.add_argument("--samples", type=int, default=20)
    p.add_argument("--iterations", type=int, default=200,
                   help="timed calls for N <= 10 agents; N agents get max(10, K * 10 / N)")
    p.add_argument("--threads", type=int, default=2, help="threads per engine (1 for a lone agent)")
    p.add_argument("--json", default=None, help="results file (default BUILD/side_by_side.json)")
    args = p.parse_args()

    import torch

    torch.set_num_threads(args.threads)
    build = os.path.abspath(args.build)
    work = os.path.join(build, "side_by_side")
    os.makedirs(work, exist_ok=True)
    trajrt = os.path.join(build, "bin", "trajrt")
    ort_dir = os.environ.get("TRAJRT_ORT_DIR", os.path.join(build, "ort"))
    # Children (trajrt, node) run without the PyTorch-only BLAS path.
    child_env = dict(os.environ)
    blas_dir = os.environ.get("TRAJRT_TORCH_BLAS_DIR")
    if blas_dir:
        rest = [d for d in os.environ.get("LD_LIBRARY_PATH", "").split(":") if d and d != blas_dir]
        child_env["LD_LIBRARY_PATH"] = ":".join(rest)
    node_env = dict(child_env, NODE_PATH=os.path.join(ort_dir, "node_modules"))
    agents = [int(a) for a in args.agents.split()]
    outputs = args.outputs.split()
    ckpt, config, _ = model_files(args.shared, args.model)
    if ckpt is None:
        sys.exit(f"side_by_side: no checkpoint for {args.model} under {args.shared}")

    # The trajrt model and the ONNX exports.
    model_file = os.path.join(build, "models", f"{args.model}.trajrt")
    if not os.path.exists(model_file):
        os.makedirs(os.path.dirname(model_file), exist_ok=True)
        subprocess.run([os.path.join(build, "bin", "trajrt-convert"), ckpt, config, "--env", "eth_ucy",
                        "-o", model_file, "-q"], check=True, env=child_env)
    onnx = {}
    log(f"exporting {args.model} to ONNX ({', '.join(VARIANTS)} x {', '.join(outputs)})")
    for variant in VARIANTS:
        for output in outputs:
            path = os.path.join(work, f"{args.model}_{variant}_{output}.onnx")
            export_onnx(ckpt, config, "eth_ucy", path, variant, output, args.samples)
            onnx[variant, output] = path
    torch_modules = {o: build_module(ckpt, config, "eth_ucy", "plain", o, args.samples) for o in outputs}

    info = {"model": args.model, "samples": args.samples, "threads": args.threads,
            "started": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
            "machine": {"cpu": platform.processor() or "", "nproc": os.cpu_count(),
                        "loadavg_start": os.getloadavg()},
            "env": {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_CORETYPE")},
            "torch": torch_blas()}
    try:
        with open("/proc/cpuinfo") as f:
            m = re.search(r"model name\s*:\s*(.*)", f.read())
            info["machine"]["cpu"] = m.group(1) if m else info["machine"]["cpu"]
    except OSError:
        pass
    log(f"torch {info['torch']['torch']}, BLAS_INFO={info['torch']['blas']}, loaded: {info['torch']['blas_loaded']} "
        f"({', '.join(info['torch']['blas_library'])}), "
        f"{args.threads} threads; OPENBLAS_NUM_THREADS={info['env']['OPENBLAS_NUM_THREADS']} "
        f"OMP_NUM_THREADS={info['env']['OMP_NUM_THREADS']}")

    results, checks = [], []
    rng = np.random.RandomState(0)
    for n in agents:
        dump = os.path.join(work, f"inputs_{n}.bin")
        subprocess.run([trajrt, "bench", "--model", model_file, "--agents", str(n), "--output", "modes",
                        "--iterations", "1", "--dump-inputs", dump], check=True, stdout=subprocess.DEVNULL,
                       env=child_env)
        header, tensors = read_tensors(dump)
        PH = header["prediction_horizon"]
        tensors["z_uniform"] = rng.uniform(size=(n, args.samples)).astype(np.float32)
        tensors["eps_action"] = rng.standard_normal((n, args.samples, PH, 2)).astype(np.float32)
        tensors["eps_output"] = rng.standard_normal((n, args.samples, PH, 2)).astype(np.float32)
        feeds = os.path.join(work, f"feeds_{n}.bin")
        write_tensors(feeds, tensors, agents=n, model=args.model)
        iters = iterations_for(n, args.iterations)
        for output in outputs:
            # One thread for a lone agent, for every engine (a 2-thread pool only adds hand-off cost there,
            # and on a loaded machine torch's OpenMP regions stall for milliseconds waiting for a thread).
            threads = 1 if n == 1 else args.threads
            torch.set_num_threads(threads)
            # trajrt, fp32 (variant "") and the opt-in bf16 decoder (variant "bf16")
            for precision, variant in (("fp32", ""), ("bf16", "bf16")):
                r = subprocess.run([trajrt, "bench", "--model", model_file, "--agents", str(n), "--output", output,
                                    "--samples", str(args.samples), "--threads", str(threads),
                                    "--iterations", str(iters), "--precision", precision, "--json"], check=True,
                                   capture_output=True, text=True, env=child_env)
                j = json.loads(r.stdout.strip().splitlines()[-1])
                results.append({"engine": "trajrt", "variant": variant, "output": output, "agents": n,
                                "threads": threads, "kernel_path": j["kernel_path"],
                                "precision": j.get("precision", precision), "median_us": j["median_us"],
                                "p99_us": j["p99_us"], "iterations": j["iterations"]})
            # PyTorch eager, plain graph
            module, spec = torch_modules[output]
            targs = [torch.from_numpy(np.ascontiguousarray(tensors[k])) for k in input_names(spec, output)]
            torch_out, med, p99, it = time_torch(module, targs, iters)
            results.append({"engine": "pytorch", "variant": "plain", "output": output, "agents": n,
                            "threads": threads, "median_us": med, "p99_us": p99, "iterations": it})
            torch_named = dict(zip(["pz", "positions", "mus", "log_sigmas", "corrs"], torch_out))
            engines_out = {("pytorch", "plain"): torch_named}
            # ONNX Runtime
            for variant in VARIANTS:
                out_path = os.path.join(work, f"ort_out_{variant}_{output}_{n}.bin")
                r = subprocess.run(["node", os.path.join(HERE, "ort_bench.js"), "--model", onnx[variant, output],
                                    "--inputs", feeds, "--iterations", str(iters), "--threads", str(threads),
                                    "--write-outputs", out_path], check=True, capture_output=True, text=True,
                                   env=node_env)
                j = json.loads(r.stdout.strip().splitlines()[-1])
                results.append({"engine": "onnxruntime", "variant": variant, "output": output, "agents": n,
                                "threads": threads, "version": j["version"], "run": j["run"],
                                "median_us": j["median_us"], "p99_us": j["p99_us"], "iterations": j["iterations"]})
                engines_out["onnxruntime", variant] = read_tensors(out_path)[1]
            # Numerical checks
            for (engine, variant), o in engines_out.items():
                c = {"engine": engine, "variant": variant, "output": output, "agents": n,
                     "pz_vs_trajrt": float(np.abs(o["pz"] - tensors["trajrt/pz"]).max())}
                if output in ("modes", "ml"):
                    c["positions_vs_trajrt"] = float(np.abs(o["positions"] - tensors[f"trajrt/{output}/positions"]).max())
                    if output == "modes":
                        for k in ("mus", "log_sigmas", "corrs"):
                            c[f"{k}_vs_trajrt"] = float(np.abs(o[k] - tensors[f"trajrt/modes/{k}"]).max())
                elif engine != "pytorch":
                    c["positions_vs_pytorch_same_noise"] = float(np.abs(o["positions"] - torch_named["positions"]).max())
                c["ok"] = all(v <= TOL for k, v in c.items() if k.endswith(("_trajrt", "_noise")))
                checks.append(c)
                diffs = ", ".join(f"{k} {v:.2g}" for k, v in c.items() if k.endswith(("_trajrt", "_noise")))
                log(f"  N={n:<4d} {output:8s} {engine + ('/' + variant if engine != 'pytorch' else ''):20s} "
                    f"max abs diff: {diffs}{'' if c['ok'] else '  MISMATCH'}")

    for r in results:
        r["median_us_per_agent"] = r["median_us"] / r["agents"]
        r["p99_us_per_agent"] = r["p99_us"] / r["agents"]
    info["machine"]["loadavg_end"] = os.getloadavg()
    info["results"] = results
    info["checks"] = checks
    info["all_checks_ok"] = all(c["ok"] for c in checks)

    # Table
    def find(engine, variant, output, n):
        for r in results:
            if r["engine"] == engine and r["variant"] == variant and r["output"] == output and r["agents"] == n:
                return r
        return None

    ratios = []
    lines = [f"us per agent (median; p99 in the JSON), {args.model}, {info['machine']['cpu']}, "
             f"load {info['machine']['loadavg_start'][0]:.1f}; {args.threads} threads (1 for N = 1); "
             f"trajrt times whole predict() calls, ORT and PyTorch the graph only; "
             f"ORT-best is the fastest export at that N (named), all ratios from this one run",
             f"{'output':11s} {'N':>4s} {'trajrt':>9s} {'bf16':>7s} {'ORT-best':>18s} {'ORT-gath':>9s} {'ORT-hoist':>10s} "
             f"{'ORT-plain':>10s} {'torch':>9s} {'best/trt':>9s} {'best/bf16':>9s} {'plain/trt':>9s} {'torch/trt':>9s}"]
    for output in outputs:
        for n in agents:
            t = find("trajrt", "", output, n)
            ort = {v: find("onnxruntime", v, output, n) for v in VARIANTS}
            best = min(VARIANTS, key=lambda v: ort[v]["median_us"])
            pt = find("pytorch", "plain", output, n)
            base = t["median_us_per_agent"]
            t16 = find("trajrt", "bf16", output, n)
            rr = {"output": output, "agents": n, "ort_best_variant": best,
                  "ort_best_over_trajrt": ort[best]["median_us"] / t["median_us"],
                  "ort_best_over_trajrt_bf16": ort[best]["median_us"] / t16["median_us"],
                  "trajrt_bf16_over_fp32": t16["median_us"] / t["median_us"],
                  "torch_over_trajrt": pt["median_us"] / t["median_us"]}
            for v in VARIANTS:
                rr[f"ort_{v}_over_trajrt"] = ort[v]["median_us"] / t["median_us"]
            ratios.append(rr)
            label = f"{output}" + (f"({args.samples})" if output == "samples" else "")
            best_cell = f"{ort[best]['median_us_per_agent']:.1f} ({best})"
            lines.append(f"{label:11s} {n:4d} {base:9.1f} {t16['median_us_per_agent']:7.1f} {best_cell:>18s} "
                         f"{ort['gathered']['median_us_per_agent']:9.1f} {ort['hoisted']['median_us_per_agent']:10.1f} "
                         f"{ort['plain']['median_us_per_agent']:10.1f} {pt['median_us_per_agent']:9.1f} "
                         f"{rr['ort_best_over_trajrt']:9.2f} {rr['ort_best_over_trajrt_bf16']:9.2f} "
                         f"{rr['ort_plain_over_trajrt']:9.2f} "
                         f"{rr['torch_over_trajrt']:9.2f}")
    info["ratios"] = ratios
    info["table"] = lines
    log("")
    for line in lines:
        log(line)
    out_json = args.json or os.path.join(build, "side_by_side.json")
    with open(out_json, "w") as f:
        json.dump(info, f, indent=1)
    log(f"\nall outputs match trajrt: {'yes' if info['all_checks_ok'] else 'NO'}; wrote {out_json}")
    return 0 if info["all_checks_ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
