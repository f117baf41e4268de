"""The 1 -> 2 worker speed-up of trajrt.dask.evaluate on a LocalCluster (docs/python.md).

    PYTHONPATH=build/python-package /usr/bin/python3 bench/dask_speedup.py \
        [--model build/models/eth_vel.trajrt] [--data ../shared/trajectron/raw/eth/test] \
        [--metrics kde] [--workers 1 2] [--runs 2]

For each worker count: a LocalCluster of that many single-threaded worker processes, one
warm-up call (every worker loads the model and the scenes), then `--runs` timed calls.
Prints one markdown row per run and the 1-minute load average before and after, which
says how far a shared machine's figures can be trusted. Each run of the defaults (eth,
364 node-timesteps, KDE with 2000 samples) takes about half a minute per worker count
on an idle 2-core machine.
"""
import argparse
import os
import time

from distributed import Client, LocalCluster

import trajrt.dask


def timed_runs(workers, args):
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None)
    with cluster, Client(cluster) as client:
        metrics = tuple(args.metrics.split(","))
        trajrt.dask.evaluate(args.model, args.data, client, metrics=metrics)  # warm-up: loads on every worker
        times = []
        for _ in range(args.runs):
            start = time.perf_counter()
            trajrt.dask.evaluate(args.model, args.data, client, metrics=metrics)
            times.append(time.perf_counter() - start)
    return times


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", default="build/models/eth_vel.trajrt")
    p.add_argument("--data", default="../shared/trajectron/raw/eth/test")
    p.add_argument("--metrics", default="kde")
    p.add_argument("--workers", type=int, nargs=2, default=[1, 2])
    p.add_argument("--runs", type=int, default=2)
    args = p.parse_args()
    load_before = os.getloadavg()[0]
    one, two = (timed_runs(w, args) for w in args.workers)
    load_after = os.getloadavg()[0]
    print(f"| metrics | {args.workers[0]} worker(s) | {args.workers[1]} workers | speed-up |")
    print("|---|---|---|---|")
    for run, (a, b) in enumerate(zip(one, two), 1):
        print(f"| `{args.metrics}`, run {run} | {a:.2f} s | {b:.2f} s | {a / b:.2f}x |")
    print(f"1-minute load average: {load_before:.1f} before, {load_after:.1f} after ({os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main()
