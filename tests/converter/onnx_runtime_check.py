"""Runs the ONNX exports with onnxruntime-node and checks them against the original's goldens
(eth_vel and zara1_attention_radius_3: p(z|x), most likely, every mode) and against trajrt itself
on the inputs `trajrt bench --dump-inputs` writes (p(z|x), mode paths, GMM parameters).

Exit 0 pass, 1 fail, 77 skip (ctest SKIP_RETURN_CODE) when node or onnxruntime-node is missing.
onnxruntime-node is looked for in $TRAJRT_ORT_DIR/node_modules (default $TRAJRT_BUILD_DIR/ort;
tools/ort_install.sh installs the pinned version there; tools/test.sh and bench/side_by_side.sh call it).
Environment: TRAJRT_BUILD_DIR (bin/trajrt, models/eth_vel.trajrt), TRAJRT_SHARED_DIR, PYTHONPATH
with the converter.
"""
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

from trajrt_convert.bench_io import golden_inputs, model_files, read_tensors, write_tensors
from trajrt_convert.onnx_export import VARIANTS, export_onnx

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
BUILD = os.environ.get("TRAJRT_BUILD_DIR", os.path.join(REPO, "build"))
SHARED = os.environ.get("TRAJRT_SHARED_DIR", os.path.join(REPO, "..", "shared"))
ORT_DIR = os.environ.get("TRAJRT_ORT_DIR", os.path.join(BUILD, "ort"))
ORT_BENCH = os.path.join(REPO, "bench", "ort_bench.js")
SKIP = 77
PZ_TOL, POS_TOL, TRAJRT_TOL = 1e-5, 2e-5, 1e-4


def skip(why):
    print(f"SKIP: {why}")
    sys.exit(SKIP)


def run_ort(onnx_path, inputs_path, outputs_path):
    env = dict(os.environ, NODE_PATH=os.path.join(ORT_DIR, "node_modules"))
    r = subprocess.run(["node", ORT_BENCH, "--model", onnx_path, "--inputs", inputs_path, "--iterations", "1",
                        "--warmup", "0", "--write-outputs", outputs_path], capture_output=True, text=True, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"ort_bench.js failed: {r.stderr}")
    return read_tensors(outputs_path)[1]


def main():
    if shutil.which("node") is None:
        skip("node is not installed")
    if not os.path.isdir(os.path.join(ORT_DIR, "node_modules", "onnxruntime-node")):
        skip(f"onnxruntime-node is not installed in {ORT_DIR}/node_modules "
             f"(tools/ort_install.sh {os.path.dirname(ORT_DIR)})")
    failures = []

    def check(label, diff, tol):
        ok = diff <= tol
        print(f"  {label:58s} max abs diff {diff:.3g} {'ok' if ok else f'FAIL (> {tol:g})'}")
        if not ok:
            failures.append(label)

    with tempfile.TemporaryDirectory() as d:
        # 1. Goldens.
        for model in ("eth_vel", "zara1_attention_radius_3"):
            ckpt, config, goldens = model_files(SHARED, model)
            if ckpt is None or not goldens:
                print(f"{model}: no checkpoint or goldens under {SHARED}")
                failures.append(model)
                continue
            inputs, expected = golden_inputs(goldens[0])
            inp = os.path.join(d, f"{model}_golden.bin")
            write_tensors(inp, inputs, agents=len(inputs["first_history_index"]))
            print(f"{model} ({os.path.basename(goldens[0])}, {len(inputs['first_history_index'])} cases) vs goldens:")
            for variant in VARIANTS:
                for output in ("modes", "ml"):
                    onnx = os.path.join(d, f"{model}_{variant}_{output}.onnx")
                    export_onnx(ckpt, config, "eth_ucy", onnx, variant, output)
                    out = run_ort(onnx, inp, os.path.join(d, "out.bin"))
                    check(f"{variant}/{output} p(z|x)", float(np.abs(out["pz"] - expected["pz"]).max()), PZ_TOL)
                    check(f"{variant}/{output} positions",
                          float(np.abs(out["positions"] - expected[output]).max()), POS_TOL)

        # 2. trajrt on the bench scene's inputs.
        trajrt = os.path.join(BUILD, "bin", "trajrt")
        model_file = os.path.join(BUILD, "models", "eth_vel.trajrt")
        ckpt, config, _ = model_files(SHARED, "eth_vel")
        if not (os.path.exists(trajrt) and os.path.exists(model_file)):
            print(f"no {trajrt} or {model_file}: build and convert first")
            failures.append("trajrt")
        else:
            dump = os.path.join(d, "bench50.bin")
            subprocess.run([trajrt, "bench", "--model", model_file, "--agents", "50", "--output", "modes",
                            "--iterations", "1", "--dump-inputs", dump], check=True, stdout=subprocess.DEVNULL)
            _, ref = read_tensors(dump)
            print("eth_vel on trajrt bench --dump-inputs (50 agents) vs trajrt:")
            for variant in VARIANTS:
                for output in ("modes", "ml"):
                    onnx = os.path.join(d, f"eth_vel_{variant}_{output}.onnx")
                    export_onnx(ckpt, config, "eth_ucy", onnx, variant, output)
                    out = run_ort(onnx, dump, os.path.join(d, "out.bin"))
                    check(f"{variant}/{output} p(z|x)", float(np.abs(out["pz"] - ref["trajrt/pz"]).max()), PZ_TOL)
                    check(f"{variant}/{output} positions",
                          float(np.abs(out["positions"] - ref[f"trajrt/{output}/positions"]).max()), TRAJRT_TOL)
                    if output == "modes":
                        for k in ("mus", "log_sigmas", "corrs"):
                            check(f"{variant}/{output} {k}",
                                  float(np.abs(out[k] - ref[f"trajrt/modes/{k}"]).max()), TRAJRT_TOL)
    if failures:
        print(f"FAILED: {', '.join(failures)}")
        return 1
    print("all ONNX Runtime checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
