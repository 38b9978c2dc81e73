#!/usr/bin/python3
"""Compares standard-test results side by side, as Markdown tables.

Reads DIR/summary.json (written by `rampmerge test`) for each NAME=DIR argument and prints:
  1. per ego: collisions, their share of the episodes, collisions under each traffic policy,
     stalls, and the cells with excess over each ideal table (docs/model.md §8) and over the best
     achievable (the fewest collisions any controller can have; "—" in older summaries);
  2. per gap: the collision frequency (%, policies mixed) of every ego, the cooperatively
     unavoidable cells, the collisions no controller avoids, and the first ego's excess over the
     cooperative ideal and over the best achievable, as "cells (collisions)".
All results must come from the same grid. README "Results" was made this way, e.g.

  tools/compare_tests.py trained=runs/3v/test constant=runs/fixed/constant brake=runs/fixed/brake
"""
import argparse
import json
import os
import sys


def fail(msg):
    print(f"compare_tests.py: {msg}", file=sys.stderr)
    sys.exit(2)


def load(arg):
    name, sep, folder = arg.partition("=")
    if not sep or not name or not folder:
        fail(f"'{arg}' is not NAME=DIR")
    path = os.path.join(folder, "summary.json")
    try:
        with open(path) as f:
            s = json.load(f)
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    except json.JSONDecodeError as e:
        fail(f"{path}: not JSON ({e})")
    for key in ("collisions", "stalls", "totals", "per_policy", "per_gap", "ideal", "grid"):
        if key not in s:
            fail(f"{path}: no '{key}' (is it a `rampmerge test` summary?)")
    return name, path, s


def gap_label(g):
    return f"{float(g):g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 epilog=__doc__.split("\n", 2)[2],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", nargs="+", metavar="NAME=DIR", help="a name and a `rampmerge test` output folder")
    a = ap.parse_args()
    runs = [load(r) for r in a.results]

    first_name, first_path, first = runs[0]
    for name, path, s in runs[1:]:
        if s["grid"] != first["grid"]:
            fail(f"{path} and {first_path} are not on the same grid")
    gaps = sorted(first["per_gap"], key=float)
    policies = first.get("policies") or sorted(first["per_policy"])

    print("| ego | collisions | % | " + " | ".join(f"vs {p}" for p in policies) +
          " | stalls | excess cells (cooperative) | excess cells (ego vs constant) | excess cells (best achievable) |")
    print("|---|---:|---:|" + "---:|" * len(policies) + "---:|---:|---:|---:|")
    for name, _, s in runs:
        per_policy = [str(s["per_policy"][p]["collisions"]) if p in s["per_policy"] else "—" for p in policies]
        ideal = s["ideal"]
        best = ideal.get("best_achievable")
        print(f"| {name} | {s['collisions']} | {100 * s['totals']['collision_rate']:.1f} | " +
              " | ".join(per_policy) +
              f" | {s['stalls']} | {ideal['cooperative']['excess_cells']} | {ideal['ego_vs_constant']['excess_cells']}"
              f" | {best['excess_cells'] if best else '—'} |")
    print()

    print("| ego | " + " | ".join(f"gap {gap_label(g)} m" for g in gaps) + " |")
    print("|---|" + "---:|" * len(gaps))
    for name, _, s in runs:
        print(f"| {name} | " + " | ".join(f"{100 * s['per_gap'][g]['collision_rate']:.1f}" for g in gaps) + " |")
    coop = first["ideal"]["cooperative"]["per_gap"]
    print("| cooperatively unavoidable cells | " + " | ".join(str(coop[g]["unavoidable_cells"]) for g in gaps) + " |")
    print(f"| {first_name}: excess cells (collisions) | " +
          " | ".join(f"{coop[g]['excess_cells']} ({coop[g]['excess']})" for g in gaps) + " |")
    best = first["ideal"].get("best_achievable")
    if best:
        b = best["per_gap"]
        print("| collisions no controller avoids | " + " | ".join(str(b[g]["unavoidable_episodes"]) for g in gaps) + " |")
        print(f"| {first_name}: excess cells over the best achievable (collisions) | " +
              " | ".join(f"{b[g]['excess_cells']} ({b[g]['excess']})" for g in gaps) + " |")


if __name__ == "__main__":
    main()
