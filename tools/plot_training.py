#!/usr/bin/python3
"""Draws the paper's training graph for a rampmerge run folder.

For each agent (the ego on the merge network, the front merge vehicle in the full scene, and
the traffic vehicles on the traffic network) it plots the episode returns' moving mean and
cumulative average against the episode, from RUN_DIR/metrics.csv, into RUN_DIR/training.png.

Usage: tools/plot_training.py RUN_DIR [--out FILE] [--window N]

Runs with Debian's python3 (python3-matplotlib, python3-numpy).
"""
import argparse
import csv
import os
import sys


def read_metrics(path):
    cols = {}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        required = {"episode", "ego_return", "traffic_return", "outcome"}
        missing = required - set(reader.fieldnames or [])
        if missing:
            sys.exit(f"plot_training: {path} lacks columns {sorted(missing)}")
        for row in reader:
            if None in row.values():  # a row cut short by a kill
                continue
            for k, v in row.items():
                cols.setdefault(k, []).append(v)
    return cols


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", help="training run folder (holds metrics.csv)")
    ap.add_argument("--out", help="PNG to write (default RUN_DIR/training.png)")
    ap.add_argument("--window", type=int, default=0,
                    help="moving-mean window in episodes (default: 1%% of the run, at least 10)")
    args = ap.parse_args()

    metrics = os.path.join(args.run_dir, "metrics.csv")
    if not os.path.isfile(metrics):
        sys.exit(f"plot_training: {metrics} does not exist")
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = read_metrics(metrics)
    if not cols.get("episode"):
        sys.exit(f"plot_training: {metrics} has no episodes yet")
    ep = np.array(cols["episode"], dtype=float)
    n = len(ep)
    window = args.window or max(10, n // 100)
    series = [("merge network: ego", "ego_return"), ("traffic network: traffic vehicles", "traffic_return")]
    if "front_return" in cols and any(float(v) != 0.0 for v in cols["front_return"]):
        series.insert(1, ("merge network: front merge vehicle", "front_return"))

    fig, axes = plt.subplots(len(series), 1, figsize=(10, 3.2 * len(series)), sharex=True, squeeze=False)
    for ax, (title, key) in zip(axes[:, 0], series):
        r = np.array(cols[key], dtype=float)
        cum = np.cumsum(r) / np.arange(1, n + 1)
        kernel = np.ones(min(window, n)) / min(window, n)
        mov = np.convolve(r, kernel, mode="valid")
        ax.plot(ep[len(ep) - len(mov):], mov, lw=1.0, label=f"moving mean ({min(window, n)} episodes)")
        ax.plot(ep, cum, lw=1.6, label="cumulative average")
        ax.set_title(title)
        ax.set_ylabel("return (paper units)")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    axes[-1, 0].set_xlabel("episode")
    outcomes = cols["outcome"]
    coll = 100.0 * sum(o == "collision" for o in outcomes) / n
    fig.suptitle(f"{os.path.basename(os.path.abspath(args.run_dir))}: {n} episodes, {coll:.1f}% ego collisions")
    fig.tight_layout()
    out = args.out or os.path.join(args.run_dir, "training.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)
    print(out)


if __name__ == "__main__":
    main()
