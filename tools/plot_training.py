#!/usr/bin/python3
"""Draws the paper's training graph for one rampmerge run folder, or several overlaid.

For each agent (the ego on the merge network, the front merge vehicle in the full scene, and
the traffic vehicles on the traffic network) it plots the episode returns' moving mean and
cumulative average against the episode, from RUN_DIR/metrics.csv, into RUN_DIR/training.png.
With several run folders (an exploration study, seeds) every label gets its colour and one
legend entry (a run's label is its folder name, or its name in --labels; runs with the same label,
e.g. the seeds of one variant, share them), moving mean solid and cumulative average dashed, in
one PNG given by --out. The y axes leave out the first 2 % of each run, where an untrained start
would squash the rest. Every folder must hold a metrics.csv; none is drawn otherwise.

Usage: tools/plot_training.py RUN_DIR [--out FILE] [--window N]
       tools/plot_training.py RUN_DIR RUN_DIR... --out FILE [--labels A,B,...] [--window N]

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
    ap.add_argument("run_dirs", nargs="+", metavar="RUN_DIR", help="training run folder (holds metrics.csv)")
    ap.add_argument("--out", help="PNG to write (default RUN_DIR/training.png; required for several runs)")
    ap.add_argument("--labels", help="comma-separated legend names, one per run (default: folder names)")
    ap.add_argument("--window", type=int, default=0,
                    help="moving-mean window in episodes (default: 1%% of the run, at least 10)")
    args = ap.parse_args()
    if len(args.run_dirs) > 1 and not args.out:
        sys.exit("plot_training: several runs need --out FILE")
    labels = [os.path.basename(os.path.abspath(d)) for d in args.run_dirs]
    if args.labels:
        labels = args.labels.split(",")
        if len(labels) != len(args.run_dirs):
            sys.exit(f"plot_training: --labels has {len(labels)} names for {len(args.run_dirs)} runs")
    runs = []
    for d in args.run_dirs:
        metrics = os.path.join(d, "metrics.csv")
        if not os.path.isfile(metrics):
            sys.exit(f"plot_training: {metrics} does not exist")
        cols = read_metrics(metrics)
        if not cols.get("episode"):
            sys.exit(f"plot_training: {metrics} has no episodes yet")
        runs.append(cols)
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = [("merge network: ego", "ego_return"), ("traffic network: traffic vehicles", "traffic_return")]
    if any("front_return" in c and any(float(v) != 0.0 for v in c["front_return"]) for c in runs):
        series.insert(1, ("merge network: front merge vehicle", "front_return"))
    fig, axes = plt.subplots(len(series), 1, figsize=(10, 3.2 * len(series)), sharex=True, squeeze=False)
    several = len(runs) > 1
    groups = list(dict.fromkeys(labels))  # the legend entries, in order of first appearance
    titles = []
    shown = {key: [] for _, key in series}  # each axis's plotted values past each run's start
    windows = set()
    for cols, label in zip(runs, labels):
        ep = np.array(cols["episode"], dtype=float)
        n = len(ep)
        window = args.window or max(10, n // 100)
        w = min(window, n)
        windows.add(w)
        color = f"C{groups.index(label) % 10}"
        skip = n // 50
        for ax, (title, key) in zip(axes[:, 0], series):
            if key not in cols:
                continue
            r = np.array(cols[key], dtype=float)
            cum = np.cumsum(r) / np.arange(1, n + 1)
            mov = np.convolve(r, np.ones(w) / w, mode="valid")
            shown[key] += [cum[skip:], mov[max(0, skip - (n - len(mov))):]]
            if several:
                ax.plot(ep[n - len(mov):], mov, lw=0.9, color=color)
                ax.plot(ep, cum, lw=1.6, ls="--", color=color)
            else:
                ax.plot(ep[n - len(mov):], mov, lw=1.0, label=f"moving mean ({w} episodes)")
                ax.plot(ep, cum, lw=1.6, label="cumulative average")
        coll = 100.0 * sum(o == "collision" for o in cols["outcome"]) / n
        titles.append(f"{label}: {n} episodes, {coll:.1f}% ego collisions")
    for ax, (title, key) in zip(axes[:, 0], series):
        ax.set_title(title)
        ax.set_ylabel("return (paper units)")
        ax.grid(alpha=0.3)
        values = np.concatenate(shown[key]) if shown[key] else np.array([])
        if values.size:
            lo, hi = float(values.min()), float(values.max())
            pad = 0.05 * (hi - lo) if hi > lo else 1.0
            ax.set_ylim(lo - pad, hi + pad)
        if several:
            from matplotlib.lines import Line2D
            handles = [Line2D([], [], color=f"C{i % 10}", lw=2) for i in range(len(groups))]
            ax.legend(handles, groups, loc="lower right", fontsize=8,
                      ncol=max(1, (len(groups) + 5) // 6))
        else:
            ax.legend(loc="lower right", fontsize=8)
    axes[-1, 0].set_xlabel("episode")
    if several:
        w = "/".join(str(v) for v in sorted(windows))
        fig.suptitle(f"{len(runs)} runs, {len(groups)} labels: solid moving mean ({w} episodes), "
                     "dashed cumulative average")
    else:
        fig.suptitle("; ".join(titles))
    fig.tight_layout()
    out = args.out or os.path.join(args.run_dirs[0], "training.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)
    print(f"{out}: {len(runs)} run{'s' if len(runs) > 1 else ''}, "
          f"{len(groups)} label{'s' if len(groups) > 1 else ''}")


if __name__ == "__main__":
    main()
