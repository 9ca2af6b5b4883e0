#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Plot fit_pendulum_model's CSV: held-out MSE against samples seen (the paper's Figs. 1
and 2), averaged over runs, one line per setting; plus basis size and update time.

    python3 tools/plot_model_fit.py out/model_fit/model_fit.csv [--out out/model_fit/model_fit]

Writes <out>.png and <out>.svg. Needs matplotlib (tools/requirements.txt); reads the CSV
with the standard library only. If model_fit_summary.json sits beside the CSV, the exact
GP's MSE is drawn as a dashed line per output.
"""
import argparse
import csv
import json
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUTPUTS = [("mse_cos", "cos θ′"), ("mse_sin", "sin θ′"), ("mse_thetadot", "θ̇′"), ("mse_reward", "reward")]
EXTRA = [("basis_transition", "transition basis size"), ("update_us_transition", "transition update (µs)")]


def load(path):
    # (setting, samples) -> column -> list over runs
    data = defaultdict(lambda: defaultdict(list))
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["setting"], int(row["samples"]))
            for col, _ in OUTPUTS + EXTRA:
                data[key][col].append(float(row[col]))
    return data


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--out", default=None, help="output path without extension (default: beside the CSV)")
    args = ap.parse_args()
    out = args.out or os.path.splitext(args.csv)[0]
    data = load(args.csv)
    order = ["paper", "default", "best", "learned"]
    settings = sorted({s for s, _ in data}, key=lambda s: order.index(s) if s in order else 99)
    summary_path = os.path.join(os.path.dirname(args.csv), "model_fit_summary.json")
    exact = None
    if os.path.exists(summary_path):
        with open(summary_path) as f:
            exact = json.load(f).get("exact_gp")

    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    panels = OUTPUTS + EXTRA
    for ax, (col, label) in zip(axes.flat, panels):
        for s in settings:
            xs = sorted(n for (t, n) in data if t == s)
            ys = [sum(data[(s, n)][col]) / len(data[(s, n)][col]) for n in xs]
            ax.plot(xs, ys, label=s)
        if exact and col.startswith("mse"):
            value = exact["mse_reward"] if col == "mse_reward" else exact["mse"][[o for o, _ in OUTPUTS].index(col)]
            ax.axhline(value, color="k", linestyle="--", linewidth=1, label="exact GP, all points")
        if col.startswith("mse") or col.startswith("update"):
            ax.set_yscale("log")
        ax.set_title(("held-out MSE: " if col.startswith("mse") else "") + label)
        ax.set_xlabel("samples seen")
        ax.grid(True, which="both", alpha=0.3)
    runs = max(len(v["mse_cos"]) for v in data.values())
    axes.flat[0].legend()
    fig.suptitle(f"Pendulum-v1 model fitting, mean over {runs} runs (paper Figs. 1, 2)")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(f"{out}.{ext}", dpi=110)
    print(f"wrote {out}.png and {out}.svg")


if __name__ == "__main__":
    main()
