"""trajrt bench --json's floor keys (fma_peak_gflops, flops_per_call, floor_us, floor_ratio):
present next to every older key, and consistent with each other and with the model. Never
asserts a time: only that the figures are positive, finite and agree.

usage: bench_floor.py TRAJRT_BINARY ETH_VEL_MODEL"""
import json
import math
import subprocess
import sys

OLD_KEYS = ["median_us", "p99_us", "median_us_per_agent", "agents", "threads", "kernel_path", "output",
            "iterations", "prune_mass", "prune_topk", "precision", "page_faults", "spin_us", "median_cpu_us",
            "median_cpu_us_per_agent"]


def bench(binary, model, output, precision="fp32"):
    cmd = [binary, "bench", "--model", model, "--agents", "3", "--output", output, "--iterations", "5",
           "--threads", "2", "--precision", precision, "--json"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def check(j):
    for key in OLD_KEYS + ["fma_peak_gflops", "fma_peak_median_gflops", "fma_peak_path", "fma_peak_samples", "flops_per_call", "floor_us",
                           "floor_ratio"]:
        assert key in j, f"missing key {key}: {j}"
    for key in ["fma_peak_gflops", "fma_peak_median_gflops", "floor_us", "floor_ratio"]:
        assert math.isfinite(j[key]) and j[key] > 0, f"{key} = {j[key]}"
    assert j["fma_peak_median_gflops"] <= j["fma_peak_gflops"], j  # the peak is the best sample
    assert j["fma_peak_samples"] >= 10, j  # up to 10 before the timed calls (fewer warm-up calls), 10 after
    assert isinstance(j["flops_per_call"], int) and j["flops_per_call"] > 0, j
    floor = j["flops_per_call"] / (j["fma_peak_gflops"] * 1e3)
    assert math.isclose(j["floor_us"], floor, rel_tol=1e-9), (j["floor_us"], floor)
    assert math.isclose(j["floor_ratio"], j["median_us"] / j["floor_us"], rel_tol=1e-9), j


def main():
    binary, model = sys.argv[1], sys.argv[2]
    modes = bench(binary, model, "modes")
    check(modes)
    # eth_vel, 25 modes: 28.8 MFLOP per agent after the rewrites (docs/performance.md).
    per_agent = modes["flops_per_call"] / modes["agents"]
    assert 28.7e6 < per_agent < 28.9e6, per_agent
    ml = bench(binary, model, "ml")
    check(ml)
    assert ml["flops_per_call"] * 10 < modes["flops_per_call"], (ml["flops_per_call"], modes["flops_per_call"])
    # The floor is the fp32 FMA peak's whatever the precision: the same FLOPs, the same path.
    bf16 = bench(binary, model, "modes", "bf16")
    check(bf16)
    assert bf16["flops_per_call"] == modes["flops_per_call"], (bf16, modes)
    assert bf16["fma_peak_path"] == modes["fma_peak_path"], (bf16, modes)
    # What was asked for, beside what ran: a CPU without avx512_bf16 runs a bf16 request in fp32.
    assert modes["precision_requested"] == "fp32" and modes["precision"] == "fp32", modes
    assert bf16["precision_requested"] == "bf16", bf16
    has_bf16 = "avx512_bf16" in open("/proc/cpuinfo").read().split()
    assert bf16["precision"] == ("bf16" if has_bf16 and bf16["kernel_path"] == "avx512" else "fp32"), bf16
    print("bench floor keys: ok", modes["fma_peak_path"], modes["fma_peak_gflops"], "GFLOP/s")


if __name__ == "__main__":
    main()
