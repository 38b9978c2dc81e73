#!/usr/bin/python3
"""Draws the paper's standard-test plots for a rampmerge test or run folder.

Collision tables (from DIR/collisions.csv, written by `rampmerge test`): one PNG per gap with
the policies mixed and one panel per traffic policy, plus one PNG of the mixed tables of every
gap. Ramp length runs vertically, the start differential horizontally, cells are collision
frequencies in %. Cells the ideal tables mark unavoidable (DIR/ideal.csv, or --ideal FILE, as
written by `rampmerge ideal`) are hatched (cooperative ideal) or boxed (only against constant
traffic, ego_vs_constant). A folder holding only ideal.csv gets plots of the ideal tables.

Excess plot (from DIR/bounds.csv, written by `rampmerge test` beside collisions.csv): one panel
per gap of the controller's collisions above the best achievable (the fewest any merge
controller can have in the cell), the cells where some collisions are unavoidable for everyone
dotted.

Safety plot (from DIR/safety.csv, written by `rampmerge test` beside collisions.csv): one panel
per gap of the share of merges in RSS violation right after the merge, in %, all policies mixed
(docs/model.md §8, Safety).

Checkpoint plot (from DIR/selection.csv, or --selection FILE; columns at least
checkpoint,episode,collisions,mean_accel,mean_decel,accel_steps,decel_steps): bars of the mean
acceleration and deceleration per checkpoint, the line of the acceleration-minus-deceleration
occurrence difference (accel_steps - decel_steps), and total collisions on a secondary axis.

Usage: tools/plot_tables.py DIR [--out OUT_DIR] [--ideal FILE] [--selection FILE]

Subfolders of DIR that hold a collisions.csv are drawn too, into OUT_DIR/<subfolder>/.
PNG files go to OUT_DIR (default DIR/plots). Runs with Debian's python3 (python3-matplotlib,
python3-numpy).
"""
import argparse
import csv
import os
import sys

COLLISION_COLUMNS = ["gap", "ramp_length", "differential", "policy", "episodes", "collisions", "stalls",
                     "mean_accel", "mean_decel", "accel_steps", "decel_steps"]
IDEAL_COLUMNS = ["table", "gap", "ramp_length", "differential", "unavoidable"]
MARK_COLOUR = "tab:blue"  # ideal-unavoidable marks, visible on white and on dark red
BOUNDS_COLUMNS = ["gap", "ramp_length", "differential", "episodes", "best_achievable", "collisions", "excess"]
SAFETY_COLUMNS = ["gap", "ramp_length", "differential", "policy", "merges", "rss_violations_at_merge"]
SELECTION_COLUMNS = ["checkpoint", "episode", "collisions", "mean_accel", "mean_decel", "accel_steps",
                     "decel_steps"]


def fail(msg):
    sys.exit(f"plot_tables: {msg}")


def read_csv(path, required):
    """Rows of a CSV as dicts; exits naming the file if a required column is missing."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in required if c not in (reader.fieldnames or [])]
            if "speed" in (reader.fieldnames or []) and "gap" in required:
                # a speed axis (test.speeds_mps): the cells of one (gap, L, d) repeat per speed
                fail(f"{path} has a speed column (test.speeds_mps with several speeds); these plots "
                     "draw one speed: test one speed per folder, or use tables.md's per-speed tables")
            if missing:
                fail(f"{path} lacks the columns {missing} (has {reader.fieldnames})")
            rows = [r for r in reader if None not in r.values()]
    except OSError as e:
        fail(f"cannot read {path}: {e.strerror}")
    if not rows:
        fail(f"{path} has no rows")
    return rows


def num(text, path, col):
    try:
        return float(text)
    except ValueError:
        fail(f"{path}: column {col}: '{text}' is not a number")


def label(v):
    return f"{v:g}"


def read_collisions(path):
    """{(gap, L, d, policy): (episodes, collisions)} and the sorted axes and policies."""
    cells = {}
    policies = []
    for r in read_csv(path, COLLISION_COLUMNS):
        key = (num(r["gap"], path, "gap"), num(r["ramp_length"], path, "ramp_length"),
               num(r["differential"], path, "differential"), r["policy"])
        cells[key] = (int(num(r["episodes"], path, "episodes")), int(num(r["collisions"], path, "collisions")))
        if r["policy"] not in policies:
            policies.append(r["policy"])
    gaps = sorted({k[0] for k in cells})
    lengths = sorted({k[1] for k in cells})
    diffs = sorted({k[2] for k in cells})
    return cells, gaps, lengths, diffs, policies


def read_ideal(path):
    """{"cooperative": {(gap, L, d): bool}, "ego_vs_constant": {...}}."""
    tables = {"cooperative": {}, "ego_vs_constant": {}}
    for r in read_csv(path, IDEAL_COLUMNS):
        if r["table"] not in tables:
            fail(f"{path}: unknown table '{r['table']}'")
        key = (num(r["gap"], path, "gap"), num(r["ramp_length"], path, "ramp_length"),
               num(r["differential"], path, "differential"))
        tables[r["table"]][key] = r["unavoidable"] == "1"
    return tables


def heatmap(ax, plt, values, lengths, diffs, title, marks=None, ylabel=True):
    """One collision table: values[i][j] in % (None: no data), rows = lengths, cols = diffs."""
    import numpy as np
    data = np.array([[np.nan if v is None else v for v in row] for row in values], dtype=float)
    im = ax.imshow(data, cmap="Reds", vmin=0, vmax=100, origin="upper", aspect="auto")
    ax.set_xticks(range(len(diffs)), [label(d) for d in diffs], fontsize=7)
    ax.set_yticks(range(len(lengths)), [label(L) for L in lengths], fontsize=7)
    ax.set_xlabel("start differential d (m)", fontsize=8)
    if ylabel:
        ax.set_ylabel("ramp length L (m)", fontsize=8)
    ax.set_title(title, fontsize=9)
    for i in range(len(lengths)):
        for j in range(len(diffs)):
            v = data[i, j]
            if not np.isnan(v):
                ax.text(j, i, f"{v:.0f}", ha="center", va="center", fontsize=6,
                        color="white" if v > 60 else "black")
            kind = marks[i][j] if marks else None
            if kind == "cooperative":
                ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="///",
                                           edgecolor=MARK_COLOUR, linewidth=0.0))
            elif kind == "ego_vs_constant":
                ax.add_patch(plt.Rectangle((j - 0.42, i - 0.42), 0.84, 0.84, fill=False,
                                           edgecolor=MARK_COLOUR, linewidth=1.4))
    return im


def marks_for(ideal, gap, lengths, diffs):
    if not ideal:
        return None
    out = []
    for L in lengths:
        row = []
        for d in diffs:
            k = (gap, L, d)
            if ideal["cooperative"].get(k):
                row.append("cooperative")
            elif ideal["ego_vs_constant"].get(k):
                row.append("ego_vs_constant")
            else:
                row.append(None)
        out.append(row)
    return out


def percent_table(cells, gap, lengths, diffs, policies):
    table = []
    for L in lengths:
        row = []
        for d in diffs:
            eps = col = 0
            for p in policies:
                e, c = cells.get((gap, L, d, p), (0, 0))
                eps += e
                col += c
            row.append(100.0 * col / eps if eps else None)
        table.append(row)
    return table


def legend_note(fig, ideal):
    if ideal:
        fig.suptitle("hatched: unavoidable in the cooperative ideal; boxed: unavoidable only against constant "
                     "traffic (ego_vs_constant)", fontsize=8)


def gap_grid(plt, n, extra_width=1.0):
    """A figure with one panel per gap, three to a row; panels past n are blanked."""
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols + extra_width, 4.0 * rows), squeeze=False,
                             constrained_layout=True)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    return fig, [axes[k // cols][k % cols] for k in range(n)], axes.ravel().tolist()


def plot_collisions(path, out_dir, ideal, plt):
    cells, gaps, lengths, diffs, policies = read_collisions(path)
    written = []
    # one PNG per gap: the policies mixed, then each policy
    for gap in gaps:
        panels = [("all policies", policies)] + [(p, [p]) for p in policies]
        fig, axes = plt.subplots(1, len(panels), figsize=(4.0 * len(panels) + 1.0, 4.2), squeeze=False,
                                 constrained_layout=True)
        for k, (ax, (name, pols)) in enumerate(zip(axes[0], panels)):
            im = heatmap(ax, plt, percent_table(cells, gap, lengths, diffs, pols), lengths, diffs,
                         f"gap {label(gap)} m: {name}", marks_for(ideal, gap, lengths, diffs), ylabel=k == 0)
        fig.colorbar(im, ax=list(axes[0]), label="collisions (%)", shrink=0.9)
        legend_note(fig, ideal)
        target = os.path.join(out_dir, f"collisions_gap_{label(gap)}.png")
        fig.savefig(target, dpi=120)
        plt.close(fig)
        written.append(target)
    # the mixed tables of every gap on one page, as the paper shows them
    fig, panels, every = gap_grid(plt, len(gaps))
    for ax, gap in zip(panels, gaps):
        im = heatmap(ax, plt, percent_table(cells, gap, lengths, diffs, policies), lengths, diffs,
                     f"gap {label(gap)} m", marks_for(ideal, gap, lengths, diffs))
    fig.colorbar(im, ax=every, label="collisions (%), policies mixed", shrink=0.8)
    legend_note(fig, ideal)
    target = os.path.join(out_dir, "collisions_all_gaps.png")
    fig.savefig(target, dpi=120)
    plt.close(fig)
    written.append(target)
    return written


def plot_excess(path, out_dir, plt):
    """Per gap: collisions above the best achievable, cells with unavoidable collisions dotted."""
    import numpy as np
    cells = {}
    for r in read_csv(path, BOUNDS_COLUMNS):
        key = (num(r["gap"], path, "gap"), num(r["ramp_length"], path, "ramp_length"),
               num(r["differential"], path, "differential"))
        cells[key] = (int(num(r["excess"], path, "excess")), int(num(r["best_achievable"], path, "best_achievable")),
                      int(num(r["episodes"], path, "episodes")))
    if not cells:
        fail(f"{path}: no cells")
    gaps = sorted({k[0] for k in cells})
    lengths = sorted({k[1] for k in cells})
    diffs = sorted({k[2] for k in cells})
    top = max(1, max(max(v[0], 0) for v in cells.values()))
    fig, panels, every = gap_grid(plt, len(gaps))
    for ax, gap in zip(panels, gaps):
        data = np.array([[cells[(gap, L, d)][0] if (gap, L, d) in cells else np.nan for d in diffs]
                         for L in lengths], dtype=float)
        im = ax.imshow(data, cmap="Purples", vmin=0, vmax=top, origin="upper", aspect="auto")
        total = int(np.nansum(np.clip(data, 0, None)))
        ax.set_title(f"gap {label(gap)} m: {total} collisions above the best achievable", fontsize=8)
        ax.set_xticks(range(len(diffs)), [label(d) for d in diffs], fontsize=7)
        ax.set_yticks(range(len(lengths)), [label(L) for L in lengths], fontsize=7)
        ax.set_xlabel("start differential d (m)", fontsize=8)
        ax.set_ylabel("ramp length L (m)", fontsize=8)
        for i, L in enumerate(lengths):
            for j, d in enumerate(diffs):
                c = cells.get((gap, L, d))
                if c is None:
                    continue
                if c[0] != 0:
                    ax.text(j, i, str(c[0]), ha="center", va="center", fontsize=6,
                            color="white" if c[0] > 0.6 * top else "black")
                if c[1] > 0:
                    ax.plot(j + 0.32, i - 0.3, marker="o", markersize=2.5, color=MARK_COLOUR)
    fig.colorbar(im, ax=every, label="collisions above the best achievable", shrink=0.8)
    fig.suptitle("dot: collisions there that no merge controller avoids (best achievable > 0)", fontsize=8)
    target = os.path.join(out_dir, "excess_all_gaps.png")
    fig.savefig(target, dpi=120)
    plt.close(fig)
    return [target]


def plot_safety(path, out_dir, plt):
    """Per gap: RSS violations at the merge in % of the merges, the policies mixed."""
    cells = {}
    for r in read_csv(path, SAFETY_COLUMNS):
        key = (num(r["gap"], path, "gap"), num(r["ramp_length"], path, "ramp_length"),
               num(r["differential"], path, "differential"))
        merges, violations = cells.get(key, (0, 0))
        cells[key] = (merges + int(num(r["merges"], path, "merges")),
                      violations + int(num(r["rss_violations_at_merge"], path, "rss_violations_at_merge")))
    gaps = sorted({k[0] for k in cells})
    lengths = sorted({k[1] for k in cells})
    diffs = sorted({k[2] for k in cells})
    fig, panels, every = gap_grid(plt, len(gaps))
    im = None
    for ax, gap in zip(panels, gaps):
        values, merged, violated = [], 0, 0
        for L in lengths:
            row = []
            for d in diffs:
                m, v = cells.get((gap, L, d), (0, 0))
                merged += m
                violated += v
                row.append(100.0 * v / m if m else None)
            values.append(row)
        share = 100.0 * violated / merged if merged else 0.0
        im = heatmap(ax, plt, values, lengths, diffs,
                     f"gap {label(gap)} m: {violated} of {merged} merges in RSS violation ({share:.0f} %)")
    fig.colorbar(im, ax=every, label="merges in RSS violation (%)", shrink=0.8)
    target = os.path.join(out_dir, "rss_violations_all_gaps.png")
    fig.savefig(target, dpi=120)
    plt.close(fig)
    return [target]


def plot_ideal(ideal, out_dir, plt):
    written = []
    for table, flags in ideal.items():
        if not flags:
            continue
        gaps = sorted({k[0] for k in flags})
        lengths = sorted({k[1] for k in flags})
        diffs = sorted({k[2] for k in flags})
        fig, panels, _ = gap_grid(plt, len(gaps), extra_width=0.0)
        for ax, gap in zip(panels, gaps):
            values = [[100.0 if flags.get((gap, L, d)) else 0.0 for d in diffs] for L in lengths]
            heatmap(ax, plt, values, lengths, diffs, f"{table}: gap {label(gap)} m (100 = unavoidable)")
        target = os.path.join(out_dir, f"ideal_{table}.png")
        fig.savefig(target, dpi=120)
        plt.close(fig)
        written.append(target)
    return written


def plot_selection(path, out_dir, plt):
    import numpy as np
    rows = read_csv(path, SELECTION_COLUMNS)
    rows.sort(key=lambda r: num(r["episode"], path, "episode"))
    episode = np.array([num(r["episode"], path, "episode") for r in rows])
    accel = np.array([num(r["mean_accel"], path, "mean_accel") for r in rows])
    decel = np.abs(np.array([num(r["mean_decel"], path, "mean_decel") for r in rows]))
    diff = np.array([num(r["accel_steps"], path, "accel_steps") - num(r["decel_steps"], path, "decel_steps")
                     for r in rows])
    collisions = np.array([num(r["collisions"], path, "collisions") for r in rows])
    x = np.arange(len(rows))

    fig, ax = plt.subplots(figsize=(max(8.0, 0.6 * len(rows) + 4.0), 5.0))
    w = 0.38
    ax.bar(x - w / 2, accel, w, label="mean acceleration", color="tab:green")
    ax.bar(x + w / 2, decel, w, label="mean deceleration", color="tab:orange")
    ax.set_ylabel("mean |a| (m/s$^2$)")
    ax.set_xticks(x, [f"{e:g}" for e in episode], rotation=45, ha="right", fontsize=7)
    ax.set_xlabel("checkpoint (training episode)")
    right = ax.twinx()
    right.plot(x, collisions, "o-", color="tab:red", label="total collisions")
    right.set_ylabel("total collisions", color="tab:red")
    third = ax.twinx()
    third.spines["right"].set_position(("axes", 1.16))
    third.plot(x, diff, "s--", color="tab:blue", label="accel - decel occurrences")
    third.set_ylabel("accel - decel occurrences (steps)", color="tab:blue")
    handles = sum((a.get_legend_handles_labels()[0] for a in (ax, right, third)), [])
    labels = sum((a.get_legend_handles_labels()[1] for a in (ax, right, third)), [])
    ax.legend(handles, labels, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=4)
    ax.set_title("standard test per checkpoint")
    fig.tight_layout()
    target = os.path.join(out_dir, "checkpoints.png")
    fig.savefig(target, dpi=120)
    plt.close(fig)
    return [target]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("Usage:")[0].strip(),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="a `rampmerge test` output folder, an ideal folder, or a training run folder")
    ap.add_argument("--out", help="folder for the PNG files (default DIR/plots)")
    ap.add_argument("--ideal", help="ideal.csv to mark unavoidable cells with (default DIR/ideal.csv if present)")
    ap.add_argument("--selection", help="selection.csv for the checkpoint plot (default DIR/selection.csv)")
    args = ap.parse_args()

    if not os.path.isdir(args.dir):
        fail(f"{args.dir} is not a folder")
    out_dir = args.out or os.path.join(args.dir, "plots")
    ideal_path = args.ideal or os.path.join(args.dir, "ideal.csv")
    if args.ideal and not os.path.isfile(args.ideal):
        fail(f"{args.ideal} does not exist")
    selection = args.selection or os.path.join(args.dir, "selection.csv")
    if args.selection and not os.path.isfile(args.selection):
        fail(f"{args.selection} does not exist")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ideal = read_ideal(ideal_path) if os.path.isfile(ideal_path) else None
    written = []
    os.makedirs(out_dir, exist_ok=True)
    collisions = os.path.join(args.dir, "collisions.csv")
    if os.path.isfile(collisions):
        written += plot_collisions(collisions, out_dir, ideal, plt)
        bounds = os.path.join(args.dir, "bounds.csv")
        if os.path.isfile(bounds):
            written += plot_excess(bounds, out_dir, plt)
        safety = os.path.join(args.dir, "safety.csv")
        if os.path.isfile(safety):
            written += plot_safety(safety, out_dir, plt)
    elif ideal:
        written += plot_ideal(ideal, out_dir, plt)
    for sub in sorted(os.listdir(args.dir)):
        sub_csv = os.path.join(args.dir, sub, "collisions.csv")
        if os.path.isfile(sub_csv) and os.path.abspath(os.path.join(args.dir, sub)) != os.path.abspath(out_dir):
            sub_ideal_path = os.path.join(args.dir, sub, "ideal.csv")
            sub_ideal = read_ideal(sub_ideal_path) if os.path.isfile(sub_ideal_path) else ideal
            sub_out = os.path.join(out_dir, sub)
            os.makedirs(sub_out, exist_ok=True)
            written += plot_collisions(sub_csv, sub_out, sub_ideal, plt)
            sub_bounds = os.path.join(args.dir, sub, "bounds.csv")
            if os.path.isfile(sub_bounds):
                written += plot_excess(sub_bounds, sub_out, plt)
    if os.path.isfile(selection):
        written += plot_selection(selection, out_dir, plt)
    if not written:
        fail(f"{args.dir} holds none of collisions.csv, ideal.csv, selection.csv (nor a subfolder with "
             "collisions.csv)")
    for w in written:
        print(w)


if __name__ == "__main__":
    main()
