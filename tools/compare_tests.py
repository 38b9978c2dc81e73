#!/usr/bin/python3
"""Compares standard-test results side by side, as Markdown tables.

Reads DIR/summary.json (written by `rampmerge test`) for each NAME=DIR argument and prints:
  1. per ego: collisions, their share of the episodes, collisions under each traffic policy,
     stalls, and the cells with excess over each ideal table (docs/model.md §8) and over the best
     achievable (the fewest collisions any controller can have; "—" in older summaries);
  2. per gap: the collision frequency (%, policies mixed) of every ego, the cooperatively
     unavoidable cells, the collisions no controller avoids, and the first ego's excess over the
     cooperative ideal and over the best achievable, as "cells (collisions)";
  3. when every DIR also holds bounds.csv and collisions.csv: per ego, the excess over the best
     achievable at gaps >= --from-gap (15 m: where the paper calls its controller "essentially
     optimal"), split by traffic policy, as "cells (collisions)" ("—": the grid has no such
     rows). The bound is exact against constant traffic, clairvoyant against random traffic (it
     knows each episode's draws) and cooperative against reactive traffic (every vehicle's best
     joint plan), so only the constant column says what a causal ego surely could remove.
  4. with --reference NAME (one of the NAME=DIR arguments, e.g. the `cell_plan` ego, a causal
     reference: one plan per cell, chosen on other draws): per ego and traffic policy, the cells
     at gaps >= --from-gap where the ego has more collisions than the reference, and where it has
     fewer, as "cells (collisions)". Against a causal reference, the first count is excess that a
     causal controller surely could remove.
  5. with --per-gap (and table 3): table 3's cells with excess over the best achievable, gap by
     gap (each gap >= --from-gap) and traffic policy: where the excess lies.
All results must come from the same grid. README "Results" was made this way, e.g.

  tools/compare_tests.py trained=runs/3v/test constant=runs/fixed/constant brake=runs/fixed/brake
"""
import argparse
import csv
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


BOUND_POLICIES = ("constant", "random", "reactive")


def policy_excess(folder, from_gap):
    """{policy: [cells with excess, excess collisions, rows, {gap: cells with excess}]} over the
    cells at gaps >= from_gap, and those cells' count; None when the folder has no bounds.csv or
    collisions.csv. The bound of a policy's row is as in src/evaluation/eval_table.cpp: constant
    ego_vs_constant, random ego_vs_random, reactive cooperative (0/1 verdicts times the row's
    episodes, or a count)."""
    bounds_path, rows_path = os.path.join(folder, "bounds.csv"), os.path.join(folder, "collisions.csv")
    if not (os.path.exists(bounds_path) and os.path.exists(rows_path)):
        return None
    key = ("gap", "ramp_length", "differential")
    try:
        with open(bounds_path) as f:
            bounds = {tuple(float(r[k]) for k in key): r for r in csv.DictReader(f)}
        with open(rows_path) as f:
            rows = list(csv.DictReader(f))
        cells = [c for c in bounds if c[0] >= from_gap]
        out = {p: [0, 0, 0, {}] for p in BOUND_POLICIES}
        for r in rows:
            cell = tuple(float(r[k]) for k in key)
            if cell[0] < from_gap or r["policy"] not in out:
                continue
            b, episodes = bounds[cell], int(r["episodes"])
            bound = {"constant": int(b["ego_vs_constant"]) * episodes, "random": int(b["ego_vs_random"]),
                     "reactive": int(b["cooperative"]) * episodes}[r["policy"]]
            excess = max(0, int(r["collisions"]) - bound)
            out[r["policy"]][0] += excess > 0
            out[r["policy"]][1] += excess
            out[r["policy"]][2] += 1
            per_gap = out[r["policy"]][3]
            per_gap[cell[0]] = per_gap.get(cell[0], 0) + (excess > 0)
    except (KeyError, ValueError) as e:
        fail(f"{rows_path} or {bounds_path}: not a `rampmerge test` table ({type(e).__name__}: {e})")
    return out, len(cells)


def cell_rows(folder, from_gap):
    """{(gap, L, d, policy): collisions} of the rows at gaps >= from_gap (collisions.csv)."""
    path = os.path.join(folder, "collisions.csv")
    try:
        with open(path) as f:
            return {(float(r["gap"]), float(r["ramp_length"]), float(r["differential"]), r["policy"]):
                    int(r["collisions"]) for r in csv.DictReader(f) if float(r["gap"]) >= from_gap}
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    except (KeyError, ValueError) as e:
        fail(f"{path}: not a `rampmerge test` table ({type(e).__name__}: {e})")


def against_reference(ego, ref):
    """{policy: [cells above, collisions above, cells below, collisions below, rows]} of ego's
    rows against the reference's rows of the same cell and policy."""
    out = {}
    for key, n in ego.items():
        if key not in ref:
            continue
        o = out.setdefault(key[3], [0, 0, 0, 0, 0])
        d = n - ref[key]
        o[0] += d > 0
        o[1] += max(d, 0)
        o[2] += d < 0
        o[3] += max(-d, 0)
        o[4] += 1
    return out


def gap_label(g):
    return f"{float(g):g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 epilog=__doc__.split("\n", 2)[2],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", nargs="+", metavar="NAME=DIR", help="a name and a `rampmerge test` output folder")
    ap.add_argument("--from-gap", type=float, default=15.0, metavar="M",
                    help="table 3 counts the cells at gaps >= M metres (default 15)")
    ap.add_argument("--per-gap", action="store_true",
                    help="table 5: table 3's cells with excess, gap by gap and traffic policy")
    ap.add_argument("--reference", metavar="NAME",
                    help="table 4: every ego's cells above and below this one's (one of the NAMEs)")
    a = ap.parse_args()
    runs = [load(r) for r in a.results]
    if a.reference is not None and a.reference not in [name for name, _, _ in runs]:
        fail(f"--reference '{a.reference}' is none of the NAME=DIR arguments")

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

    split = [policy_excess(os.path.dirname(path), a.from_gap) for _, path, _ in runs]
    if all(x is not None for x in split):
        print()
        kind = {"constant": "exact", "random": "clairvoyant", "reactive": "cooperative"}
        print(f"| ego | gaps ≥ {a.from_gap:g} m: cells | " +
              " | ".join(f"excess vs {p} ({kind[p]} bound)" for p in BOUND_POLICIES) + " |")
        print("|---|---:|" + "---:|" * len(BOUND_POLICIES))
        for (name, _, _), (out, cells) in zip(runs, split):
            print(f"| {name} | {cells} | " +
                  " | ".join(f"{out[p][0]} ({out[p][1]})" if out[p][2] else "—" for p in BOUND_POLICIES) +
                  " |")

    if a.reference is not None:
        print_reference_table(runs, a, policies)

    if a.per_gap and all(x is not None for x in split):
        print_per_gap_table(runs, split)


def print_reference_table(runs, a, policies):
    """Table 4: each ego's cells above and below the reference's, per traffic policy."""
    rows = {name: cell_rows(os.path.dirname(path), a.from_gap) for name, path, _ in runs}
    ref = rows[a.reference]
    pols = [p for p in policies if any(k[3] == p for k in ref)]
    print()
    print("| ego | " + " | ".join(f"vs {p}: cells above {a.reference} (collisions) | below" for p in pols) +
          " |")
    print("|---|" + "---:|---:|" * len(pols))
    for name, _, _ in runs:
        if name == a.reference:
            continue
        out = against_reference(rows[name], ref)
        cells = [f"{out[p][0]} ({out[p][1]}) | {out[p][2]} ({out[p][3]})" if p in out else "— | —"
                 for p in pols]
        print(f"| {name} | " + " | ".join(cells) + " |")


def print_per_gap_table(runs, split):
    """Table 5: table 3's cells with excess at each gap some ego has rows at, per traffic policy."""
    cols = sorted({(p, g) for out, _ in split for p in BOUND_POLICIES for g in out[p][3]},
                  key=lambda pg: (BOUND_POLICIES.index(pg[0]), pg[1]))
    print()
    print("| ego | " + " | ".join(f"vs {p}, gap {g:g} m: cells" for p, g in cols) + " |")
    print("|---|" + "---:|" * len(cols))
    for (name, _, _), (out, _) in zip(runs, split):
        print(f"| {name} | " + " | ".join(str(out[p][3][g]) if g in out[p][3] else "—" for p, g in cols) + " |")


if __name__ == "__main__":
    main()
