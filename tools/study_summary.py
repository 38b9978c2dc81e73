#!/usr/bin/python3
"""Tabulates training runs' best controllers with a mean and a 95 % Student-t confidence interval.

usage: study_summary.py OUT RUN_DIR [RUN_DIR ...]

Each RUN_DIR is a `rampmerge train` folder; its pick is best.csv, the score of best.ckpt as the
run's selection (stall-aware, finalists) chose it. Writes
OUT/study.csv (one row per run) and OUT/study.md (the table, the mean and the interval), and
prints the table.
"""
import csv
import math
import os
import sys

# two-sided 97.5 % quantiles of Student's t for 1..30 degrees of freedom
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def fail(msg):
    sys.stderr.write(f"study_summary.py: {msg}\n")
    sys.exit(1)


def mean_ci(values):
    """The mean and the half-width of its 95 % confidence interval (0 for a single value)."""
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, 0.0
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    t = T975[n - 2] if n - 1 <= len(T975) else 1.96
    return m, t * sd / math.sqrt(n)


def pick(run):
    """The row of a run's best controller: best.csv, written beside best.ckpt by its selection."""
    path = os.path.join(run, "best.csv")
    if not os.path.exists(path):
        fail(f"{path}: missing (did the run's training and selection finish?)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) != 1:
        fail(f"{path}: expected one row, found {len(rows)}")
    return rows[0], "best.csv"


def main():
    if len(sys.argv) < 3 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0 if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help") else 2)
    out, runs = sys.argv[1], sys.argv[2:]
    rows = []
    for run in runs:
        r, source = pick(run)
        wall = None
        wpath = os.path.join(run, "wall_s")
        if os.path.exists(wpath):
            wall = float(open(wpath).read())
        try:
            rows.append({
                "run": os.path.basename(os.path.normpath(run)),
                "checkpoint": int(r["episode"]),
                "collisions": int(r["collisions"]),
                "stalls": int(r["stalls"]),
                "episodes": int(r["episodes"]),
                "excess": int(r["excess"]),
                "wall_s": wall,
            })
        except KeyError as e:
            fail(f"{run}/{source}: no column {e}")
    os.makedirs(out, exist_ok=True)
    tmp = os.path.join(out, "study.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(out, "study.csv"))

    lines = ["| run | best checkpoint | collisions | stalls | stall % | excess over best achievable"
             " | wall s |", "|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        wall = f"{r['wall_s']:.0f}" if r["wall_s"] is not None else "–"
        lines.append(f"| {r['run']} | {r['checkpoint']:,} | {r['collisions']:,} | {r['stalls']:,} |"
                     f" {100.0 * r['stalls'] / r['episodes']:.2f} | {r['excess']:,} | {wall} |")
    lines.append("")
    for key in ("collisions", "stalls", "excess"):
        m, h = mean_ci([r[key] for r in rows])
        lines.append(f"- {key}: mean {m:.1f}, 95 % CI [{m - h:.1f}, {m + h:.1f}] (n = {len(rows)},"
                     " Student t)")
    text = "\n".join(lines) + "\n"
    tmp = os.path.join(out, "study.md.tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, os.path.join(out, "study.md"))
    print(text, end="")


if __name__ == "__main__":
    main()
