#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Learning curves from train_pendulum's tidy CSV (one row per algorithm, seed, episode).

Draws the evaluation return against the episode: per algorithm (pggpm, ddpg, and ddpg_r<N>,
DDPG at PGGPM's N updates per real step) the median over seeds
and the interquartile band (25th-75th percentile), with the "good control" threshold as
a dashed line. Writes PNG and SVG. Several CSVs (e.g. the per-run files of a sweep) are
concatenated first; a repeated (algorithm, seed, episode) row is an error. With
--summary, also prints (and with --summary-json writes) the per-algorithm summary of
episodes to the threshold, as train_pendulum computes it (a seed that never reaches the
threshold counts as infinity). With --x steps the x axis is real steps instead: each
evaluated row at floor(env_steps / BIN)·BIN (train_pendulum --eval_interval_steps BIN
evaluates once per BIN steps), for runs whose episodes have different lengths.

    tools/plot_learning_curves.py out/episodes.csv --out out/learning_curves
    tools/plot_learning_curves.py out/lunar_lander/episodes.csv --x steps --bin 10000 --threshold 200
    tools/plot_learning_curves.py sweep/*/episodes.csv --out sweep/curves --summary
"""
import argparse
import csv
import json
import math
import sys
from collections import defaultdict


def read_rows(paths):
    rows, seen, header = [], set(), None
    for path in paths:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            if header is None:
                header = reader.fieldnames
            elif reader.fieldnames != header:
                sys.exit(f"{path}: columns differ from {paths[0]}")
            for need in ("algorithm", "seed", "episode", "eval_mean"):
                if need not in (reader.fieldnames or []):
                    sys.exit(f"{path}: no '{need}' column (is this a train_pendulum tidy CSV?)")
            for r in reader:
                key = (r["algorithm"], int(r["seed"]), int(r["episode"]))
                if key in seen:
                    sys.exit(f"{path}: repeated row for {key}")
                seen.add(key)
                r["seed"], r["episode"] = key[1], key[2]
                r["eval_mean"] = float(r["eval_mean"])
                r["wall_seconds"] = float(r.get("wall_seconds", "nan"))
                r["env_steps"] = int(r.get("env_steps", 0))
                rows.append(r)
    if not rows:
        sys.exit("no rows")
    return rows


def percentile(values, q):
    """numpy.percentile's linear method, except that an infinite neighbour is not multiplied
    by a zero weight (numpy gives NaN there): include/pggpm/experiment/summary.hpp's percentile()."""
    v = sorted(values)
    if not v:
        return math.nan
    pos = q / 100 * (len(v) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(v) - 1)
    frac = pos - lo
    if frac == 0 or v[lo] == v[hi]:
        return float(v[lo])
    if math.isinf(v[hi]):
        return float(v[hi])
    return float(v[lo] + frac * (v[hi] - v[lo]))


def summary(rows, threshold):
    import numpy as np

    by = defaultdict(lambda: defaultdict(list))
    for r in rows:
        by[r["algorithm"]][r["seed"]].append(r)
    out = {"threshold": threshold, "algorithms": []}
    for algo in sorted(by):
        eps, secs, finals, per = [], [], [], []
        for seed in sorted(by[algo]):
            curve = sorted(by[algo][seed], key=lambda r: r["episode"])
            hit = next((r for r in curve if not math.isnan(r["eval_mean"]) and r["eval_mean"] >= threshold), None)
            eps.append(hit["episode"] if hit else math.inf)
            secs.append(hit["wall_seconds"] if hit else math.inf)
            evaluated = [r for r in curve if not math.isnan(r["eval_mean"])]
            finals.append(evaluated[-1]["eval_mean"] if evaluated else math.nan)
            per.append({"seed": seed, "episodes_to_threshold": hit["episode"] if hit else None})
        q = lambda v: [percentile(v, p) for p in (25, 50, 75)]
        e25, e50, e75 = q(eps)
        s25, s50, s75 = q(secs)
        out["algorithms"].append({
            "algorithm": algo, "seeds": len(eps), "reached": sum(1 for e in eps if e != math.inf),
            "episodes_to_threshold": {"median": e50, "q25": e25, "q75": e75},
            "wall_seconds_to_threshold": {"median": s50, "q25": s25, "q75": s75},
            "final_eval_mean": {"mean": float(np.nanmean(finals)), "median": float(np.nanmedian(finals))},
            "per_seed": per})
    return out


def label(algo):
    """train_pendulum's algorithm names, spelled out: ddpg_r<N> (td3_r<N>) is DDPG (TD3) at N updates per real step."""
    for agent, name in (("ddpg", "DDPG"), ("td3", "TD3")):
        if algo.startswith(agent + "_r") and algo[len(agent) + 2:].isdigit():
            return f"{name}, {algo[len(agent) + 2:]} updates per real step ({algo})"
    return {"pggpm": "PGGPM", "ddpg": "DDPG, 1 update per real step (ddpg)",
            "td3": "TD3, 1 update per real step (td3)"}.get(algo, algo)


def plot(rows, threshold, out, title, x_axis="episode", bin_steps=10000):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    by = defaultdict(lambda: defaultdict(dict))
    for r in rows:
        if x_axis == "steps":
            if math.isnan(r["eval_mean"]):
                continue
            by[r["algorithm"]][r["env_steps"] // bin_steps * bin_steps][r["seed"]] = r["eval_mean"]
        else:
            by[r["algorithm"]][r["episode"]][r["seed"]] = r["eval_mean"]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for algo in sorted(by):
        episodes = sorted(by[algo])
        values = [np.array([v for v in by[algo][e].values() if not math.isnan(v)]) for e in episodes]
        keep = [i for i, v in enumerate(values) if v.size]
        x = np.array([episodes[i] for i in keep])
        med = np.array([np.median(values[i]) for i in keep])
        lo = np.array([np.percentile(values[i], 25) for i in keep])
        hi = np.array([np.percentile(values[i], 75) for i in keep])
        seeds = len({s for e in by[algo] for s in by[algo][e]})
        (line,) = ax.plot(x, med, label=f"{label(algo)}, median of {seeds} seeds")
        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.25, linewidth=0)
    ax.axhline(threshold, color="k", linestyle="--", linewidth=1, label=f"threshold {threshold:g}")
    ax.set_xlabel("real steps" if x_axis == "steps" else "episode (200 real steps each)")
    ax.set_ylabel("evaluation return (mean over fixed starts)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(f"{out}.{ext}", dpi=150)
    plt.close(fig)
    return [f"{out}.png", f"{out}.svg"]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", nargs="+", help="tidy CSV file(s) from train_pendulum")
    p.add_argument("--out", default="learning_curves", help="output path without extension (default: %(default)s)")
    p.add_argument("--threshold", type=float, default=-200.0, help="good-control line (default: %(default)s)")
    p.add_argument("--title", default="Pendulum-v1: evaluation return, median and IQR over seeds")
    p.add_argument("--summary", action="store_true", help="print the per-algorithm summary as JSON")
    p.add_argument("--summary-json", help="also write the summary to this file")
    p.add_argument("--no-plot", action="store_true", help="only the summary")
    p.add_argument("--x", choices=("episode", "steps"), default="episode", help="x axis (default: %(default)s)")
    p.add_argument("--bin", type=int, default=10000, help="with --x steps: real steps per point (default: %(default)s)")
    a = p.parse_args(argv)
    rows = read_rows(a.csv)
    if not a.no_plot:
        if a.bin < 1:
            sys.exit("--bin must be at least 1")
        for f in plot(rows, a.threshold, a.out, a.title, a.x, a.bin):
            print(f"wrote {f}", file=sys.stderr)
    if a.summary or a.summary_json:
        s = summary(rows, a.threshold)
        text = json.dumps(s, indent=2, default=str).replace("Infinity", '"inf"')
        if a.summary:
            print(text)
        if a.summary_json:
            with open(a.summary_json, "w") as f:
                f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
