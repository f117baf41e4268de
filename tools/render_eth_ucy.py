#!/usr/bin/env python3
"""Writes docs/results/eth_ucy.md, every sentence of it, from the runs of tools/eth_ucy_table.sh.

usage: render_eth_ucy.py RESULTS_DIR PUBLISHED_MD > eth_ucy.md

RESULTS_DIR holds <derivative>_<family>_<dataset>_<metric>.json, each the last line of
`trajrt eval --data raw/<dataset>/test --derivative <derivative> --metrics <metric> --json`
(keys: the metric's means, "<key>_se" their standard errors, "n"). PUBLISHED_MD is
../shared/docs/published.md: the published tables and the original's own causal run.
Targets: ML ADE/FDE equal to the published four digits (within half a unit of the last
digit plus 1e-5 for float32, as tests/eval/eth_ucy_ml_test.cpp holds them in CI); the
sampled metrics within 2 standard errors of the published value.
"""
import json
import math
import os
import re
import sys

DATASETS = ["eth", "hotel", "univ", "zara1", "zara2"]
FAMILIES = [("attention_radius_3", "attention_radius_3 models (dynamics integration)"), ("vel", "vel models")]
DERIVATIVES = ["central", "causal"]
# (JSON key, row label as in published.md, metric group: the `--metrics` run that gives it)
METRICS = [("ml_ade", "ML ADE", "ml"), ("ml_fde", "ML FDE", "ml"), ("bo20_ade", "best-of-20 ADE", "bo20"),
           ("bo20_fde", "best-of-20 FDE", "bo20"), ("kde_nll", "KDE NLL", "kde")]
ARGMAX_Z = [("mlz_ade", "argmax-z ADE"), ("mlz_fde", "argmax-z FDE")]
ML_TOLERANCE = 0.5e-4 + 1e-5
RUN_FILE = re.compile(r"^(central|causal)_(attention_radius_3|vel)_(eth|hotel|univ|zara1|zara2)_(ml|bo20|kde)\.json$")


def published_tables(text):
    """{family: {row label: {dataset: value}}} from the "## <family> models" tables."""
    out = {}
    family, columns = None, []
    for line in text.splitlines():
        if line.startswith("## "):
            m = re.match(r"^## (\S+) models\b", line)
            family, columns = (m.group(1) if m else None), []
            continue
        if family is None or not line.startswith("|"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] == "metric":
            columns = cells[1:]
        elif columns:
            values = {d: float(c) for d, c in zip(columns, cells[1:]) if re.match(r"^-?\d+\.\d+$", c)}
            if values:
                out.setdefault(family, {})[cells[0]] = values
    return out


def published_causal_eth(text):
    """The original's own central -> causal run of eth_attention_radius_3: {key: (central, causal, digits)}."""
    num = r"\s+(-?\d+\.\d+)\s+->\s+(-?\d+\.\d+)"
    m = re.search(r"eth_attention_radius_3\s+ML ADE" + num + r",\s+FDE" + num + r",\s+KDE NLL" + num, text)
    if not m:
        return {}
    g = [m.group(i) for i in range(1, 7)]
    digits = lambda s: len(s.split(".")[1])
    return {key: (float(g[2 * i]), float(g[2 * i + 1]), digits(g[2 * i + 1]))
            for i, key in enumerate(["ml_ade", "ml_fde", "kde_nll"])}


def load_runs(results):
    """{(derivative, family, dataset): {key: value}} merged over the metric runs present."""
    runs = {}
    for name in sorted(os.listdir(results)) if os.path.isdir(results) else []:
        m = RUN_FILE.match(name)
        if m:
            with open(os.path.join(results, name)) as f:
                runs.setdefault(m.groups()[:3], {}).update(json.load(f))
    return runs


def average(runs, derivative, family, key):
    """(mean of the five data sets' means, its standard error), or None unless all five were run."""
    per = [runs.get((derivative, family, d), {}) for d in DATASETS]
    if any(key not in p for p in per):
        return None
    se = math.sqrt(sum(p[key + "_se"] ** 2 for p in per)) / len(per)
    return sum(p[key] for p in per) / len(per), se


def fmt(v, digits=4):
    return "—" if v is None else f"{v:.{digits}f}"


def with_se(v, se, digits=4):
    return "not run" if v is None else f"{v:.{digits}f} ± {se:.{digits}f}"


class Verdicts:
    """Every comparison with a published value; what missed its target and what was not run."""

    def __init__(self):
        self.compared, self.misses = 0, []

    def check(self, what, key, ours, se, published):
        if ours is None:
            return ""
        self.compared += 1
        if key.startswith("ml_"):
            ok = abs(ours - published) <= ML_TOLERANCE
            if not ok:
                self.misses.append(f"{what}: {ours:.6f}, published {published:.4f} (ML: deterministic)")
        else:
            ok = abs(ours - published) <= 2 * se
            if not ok:
                self.misses.append(f"{what}: {ours:.4f} ± {se:.4f}, published {published:.4f}, "
                                   f"{abs(ours - published) / se:.1f} standard errors away")
        return "ok" if ok else "**off**"


def intro():
    print("# ETH/UCY: the released Trajectron++ models run by trajrt\n")
    print("This page is written, all of it, by `tools/eth_ucy_table.sh` (renderer: `tools/render_eth_ucy.py`); "
          "do not edit it by hand. Each value is one run of `trajrt eval --model "
          "build/models/<dataset>_<family>.trajrt --data ../shared/trajectron/raw/<dataset>/test "
          "--derivative central|causal --metrics ml|bo20|kde --seed 0 --json`: every node-timestep with 7 history "
          "and 12 future steps of the data set's raw test split, as the original `evaluate.py` "
          "(`../shared/docs/published.md`). Metres; KDE NLL in nats. Each value is the mean over node-timesteps "
          "± its standard error; the average column is the mean of the five data sets (as the paper's table), "
          "its standard error combined from theirs.\n")
    tolerance = f"{ML_TOLERANCE:.0e}".replace("e-0", "e-")  # 6e-5, not 6e-05
    print(f"Targets: ML ADE/FDE are deterministic and must equal the published four digits (within "
          f"{tolerance} m: half a unit of the last printed digit plus 1e-5 for float32 arithmetic; "
          "`tests/eval/eth_ucy_ml_test.cpp` holds all 10 models to it in CI); best-of-20 and KDE NLL are "
          "sampled and must lie within 2 standard errors of the published value.\n")


def table_header():
    print("| metric | " + " | ".join(DATASETS) + " | average |")
    print("|---|" + "---|" * (len(DATASETS) + 1))


def node_timesteps_row(runs, derivative, family):
    print("| node-timesteps | " + " | ".join(str(runs.get((derivative, family, d), {}).get("n", "—"))
                                           for d in DATASETS) + " |  |\n")


def central_table(runs, pub, family, title, verdicts):
    print(f"## {title}, central derivative (as the weights were trained)\n")
    table_header()
    for key, label, _ in METRICS:
        cells = []
        for d in DATASETS:
            r = runs.get(("central", family, d), {})
            p = pub[family][label][d]
            verdict = verdicts.check(f"{d}_{family} {label}", key, r.get(key), r.get(key + "_se"), p)
            cells.append(f"{with_se(r.get(key), r.get(key + '_se'))}<br>published {fmt(p)} {verdict}")
        avg = average(runs, "central", family, key)
        avg_pub = sum(pub[family][label].values()) / len(pub[family][label])
        cells.append(f"{with_se(*(avg or (None, None)))}<br>published {fmt(avg_pub)}")
        print(f"| {label} | " + " | ".join(cells) + " |")
    for key, label in ARGMAX_Z:
        avg = average(runs, "central", family, key)
        print(f"| {label} | " + " | ".join(fmt(runs.get(("central", family, d), {}).get(key)) for d in DATASETS) +
              f" | {fmt(avg and avg[0])} |")
    node_timesteps_row(runs, "central", family)


def causal_table(runs, family):
    print(f"### {family}: central → causal\n")
    table_header()
    for key, label, _ in METRICS:
        cells = []
        for d in DATASETS:
            c, k = runs.get(("central", family, d), {}), runs.get(("causal", family, d), {})
            cells.append(f"{fmt(c.get(key), 3)} → {with_se(k.get(key), k.get(key + '_se'), 3)}")
        c, k = average(runs, "central", family, key), average(runs, "causal", family, key)
        cells.append(f"{fmt(c and c[0], 3)} → {with_se(*(k or (None, None)), 3)}")
        print(f"| {label} | " + " | ".join(cells) + " |")
    node_timesteps_row(runs, "causal", family)


def original_causal_check(runs, original, verdicts):
    """trajrt's causal eth_attention_radius_3 next to the original's own causal run."""
    if not original:
        print("(`../shared/docs/published.md` gives no causal run of the original to compare with.)\n")
        return
    print("The original's own run of eth_attention_radius_3 with causal inputs (`../shared/docs/published.md`), "
          "next to trajrt's. The original's numbers are printed to fewer digits: the ML target here is half a unit "
          "of its last printed digit (plus 1e-5), the KDE NLL target 2 standard errors more:\n")
    print("| metric | original central → causal | trajrt central → causal | |")
    print("|---|---|---|---|")
    for key, (central, causal, digits) in original.items():
        label = dict((k, l) for k, l, _ in METRICS)[key]
        c = runs.get(("central", "attention_radius_3", "eth"), {})
        k = runs.get(("causal", "attention_radius_3", "eth"), {})
        ours, se = k.get(key), k.get(key + "_se")
        rounding = 0.5 * 10 ** -digits
        if ours is None:
            verdict = "not run"
        else:
            slack = rounding + 1e-5 + (0 if key.startswith("ml_") else 2 * se)
            ok = abs(ours - causal) <= slack
            verdicts.compared += 1
            if not ok:
                verdicts.misses.append(f"causal eth_attention_radius_3 {label}: {ours:.4f}, the original {causal}")
            verdict = "ok" if ok else "**off**"
            if not key.startswith("ml_"):
                verdict += f" ({abs(ours - causal) / se:.2f} standard errors apart)"
        print(f"| {label} | {central:.{digits}f} → {causal:.{digits}f} | "
              f"{fmt(c.get(key), digits)} → {fmt(ours, digits)} | {verdict} |")
    print()


def missing_runs(runs):
    """The runs of tools/eth_ucy_table.sh not present, named as their JSON files."""
    first_key = {"ml": "ml_ade", "bo20": "bo20_ade", "kde": "kde_nll"}
    return [f"{d}_{f}_{ds}_{g}" for d in DERIVATIVES for f, _ in FAMILIES for ds in DATASETS
            for g, key in first_key.items() if key not in runs.get((d, f, ds), {})]


def summary(verdicts, missing):
    print("## Verdict\n")
    if verdicts.misses:
        print(f"{len(verdicts.misses)} of {verdicts.compared} comparisons with a published value miss their target:\n")
        for m in verdicts.misses:
            print(f"- {m}")
        print()
    elif verdicts.compared:
        print(f"All {verdicts.compared} comparisons with a published value meet their target.\n")
    else:
        print("Nothing has been run yet.\n")
    if missing:
        print(f"Not run yet, {len(missing)} of {len(DERIVATIVES) * len(FAMILIES) * len(DATASETS) * 3} runs "
              "(`tools/eth_ucy_table.sh` runs what is missing): " + ", ".join(f"`{m}`" for m in missing) + ".")
    else:
        print("Every run is present: both derivatives, both families, five data sets, three metric groups.")


def main():
    results, published_md = sys.argv[1], sys.argv[2]
    text = open(published_md).read()
    pub = published_tables(text)
    runs = load_runs(results)
    verdicts = Verdicts()
    intro()
    for family, title in FAMILIES:
        central_table(runs, pub, family, title, verdicts)
    print("## The derivative leak: the same weights fed causal (backward-difference) inputs\n")
    print("The released weights were trained with `np.gradient`, whose velocity at t uses the position at t+1. "
          "An online system cannot know it; fed causal velocities and accelerations (backward differences, "
          "`--derivative causal`) the same weights lose much of their accuracy. Each cell: central → causal "
          "± the causal value's standard error. No published number exists for these; the original's own "
          "causal run is the check.\n")
    for family, _ in FAMILIES:
        causal_table(runs, family)
    original_causal_check(runs, published_causal_eth(text), verdicts)
    summary(verdicts, missing_runs(runs))


if __name__ == "__main__":
    main()
