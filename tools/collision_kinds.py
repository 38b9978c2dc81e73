#!/usr/bin/python3
"""Which merge vehicle collided, how, and who was at fault: a breakdown of captured episodes.

Reads every *.capture in the given folders (written by `rampmerge test --capture DIR`, which
keeps the episodes that end in a collision, or by `rampmerge simulate --capture` and training's
`train.capture_every`) and prints, per gap and traffic policy, the merge vehicles' collisions by
kind (docs/model.md §6):

  ego at merge point      the ego's body overlapped a traffic-lane vehicle as its front crossed
  ego in lane             the ego and a traffic-lane vehicle overlapped at the end of a step
  ego and front merge     the ego and the full scene's front merge vehicle (on the ramp)
  front at merge point    the front merge vehicle's merge, as the ego's
  front after its merge   the front merge vehicle in the traffic lane, after it merged

each as "collisions (of which the merge vehicle was at fault)". A full-scene table then describes
the front merge vehicle's collisions after its merge: the steps from its merge to the collision,
and the gap (bumper to bumper) and closing speed to the traffic-lane vehicle ahead in the step it
merged. A merge into a gap the vehicle cannot hold shows as a small gap and a positive closing
speed. For example:

  rampmerge test --config configs/test_grids/full_scene_paper_table.toml \\
    --ego checkpoint:RUN/best.ckpt --capture CAP --no-fcd --out DIR
  tools/collision_kinds.py CAP

A collision episode counts each of its merge-vehicle collisions, so with both merge vehicles
colliding in one step the rows sum to more than the episodes; `--csv FILE` also writes the rows.
"""
import argparse
import csv
import json
import os
import statistics
import sys

KINDS = ["ego at merge point", "ego in lane", "ego and front merge", "front at merge point",
         "front after its merge"]


def fail(msg):
    print(f"collision_kinds.py: {msg}", file=sys.stderr)
    sys.exit(2)


def read_capture(path):
    """(header, step records, outcome record) of one capture; exits naming the file on a bad one.

    Checks the end record's line and byte counts (a cut or padded file); its checksum is left to
    `rampmerge replay`, which checks it in C++."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    last = data.rstrip(b"\n").rfind(b"\n") + 1
    body, tail = data[:last], data[last:]
    try:
        end = json.loads(tail)
    except (json.JSONDecodeError, UnicodeDecodeError):
        end = None
    if not isinstance(end, dict) or end.get("end") != "rampmerge-capture":
        fail(f"{path}: truncated or not a rampmerge capture (no end record)")
    n_lines = body.count(b"\n")
    if end.get("bytes") != len(body) or end.get("lines") != n_lines:
        fail(f"{path}: damaged: its end record says {end.get('bytes')} bytes in {end.get('lines')} lines, "
             f"but {len(body)} bytes in {n_lines} lines precede it")
    records = []
    for n, line in enumerate(body.decode("utf-8", "replace").splitlines(), 1):
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError as e:
            fail(f"{path}:{n}: not JSON ({e.msg})")
    if len(records) < 2 or records[0].get("format") != "rampmerge-capture" or "outcome" not in records[-1]:
        fail(f"{path}: not a rampmerge capture (no header or no outcome line)")
    return records[0], records[1:-1], records[-1]


def cell_of(header, path):
    sc = header.get("scenario")
    if not isinstance(sc, dict) or "gap_m" not in sc or "vehicles" not in sc:
        fail(f"{path}: the header has no scenario with 'gap_m' and 'vehicles'")
    policies = {v.get("policy") for v in sc["vehicles"] if v.get("role") == "traffic"}
    policy = policies.pop() if len(policies) == 1 else "mixed"
    return float(sc["gap_m"]), policy


def vehicles_of(header, steps):
    """slot -> (role, length m): the scenario's vehicles by slot, then those the stream inserted."""
    out = {i: (v["role"], v["length_m"]) for i, v in enumerate(header["scenario"]["vehicles"])}
    for s in steps:
        for v in s.get("inserted", []):
            out[v["slot"]] = (v["role"], v["length_m"])
    return out


def ahead_of(step_vehicles, slot, lengths):
    """(bumper gap m, closing speed m/s) from slot to the nearest traffic-lane vehicle ahead of it
    in one step's vehicle rows, or (None, None) when none is ahead."""
    me = next(v for v in step_vehicles if v[0] == slot)
    ahead = [v for v in step_vehicles if v[0] != slot and v[2] == "traffic" and v[1] > me[1]]
    if not ahead:
        return None, None
    lead = min(ahead, key=lambda v: v[1])
    return lead[1] - lengths[lead[0]] - me[1], me[3] - lead[3]


def classify(path, header, steps, end):
    """The kinds of this episode's merge-vehicle collisions, and the front's after-merge details."""
    vehicles = vehicles_of(header, steps)

    def role(slot):
        if slot not in vehicles:
            fail(f"{path}: a collision names slot {slot}, which no vehicle of the capture has")
        return vehicles[slot][0]
    out = []
    for c in end.get("collisions", []):
        rs = [role(s) for s in c["slots"]]
        merge = [r for r in rs if r != "traffic"]
        if not merge:
            continue  # traffic alone
        fault = role(c["at_fault_slot"]) != "traffic"
        if "ego" in rs and "front_merge" in rs:
            kind = "ego and front merge"
        elif "ego" in rs:
            kind = "ego at merge point" if c["kind"] == "merge_point" else "ego in lane"
        elif c["kind"] == "merge_point":
            kind = "front at merge point"
        else:
            kind = "front after its merge"
        detail = None
        if kind == "front after its merge":
            front = c["slots"][rs.index("front_merge")]
            merged = [i for i, s in enumerate(steps) if any(m[0] == front for m in s.get("merges", []))]
            if not merged:
                fail(f"{path}: the front merge vehicle collides in the traffic lane, but no step merges it")
            at = merged[0]
            lengths = {s: length for s, (_, length) in vehicles.items()}
            gap, closing = ahead_of(steps[at]["vehicles"], front, lengths)
            detail = (len(steps) - 1 - at, gap, closing)
        out.append((kind, fault, detail))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folders", nargs="+", help="folders of *.capture files")
    ap.add_argument("--csv", help="also write the rows to this CSV file")
    args = ap.parse_args()

    paths = []
    for d in args.folders:
        if not os.path.isdir(d):
            fail(f"{d}: no such folder")
        found = sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".capture"))
        if not found:
            fail(f"{d}: no *.capture files (capture with `rampmerge test --capture {d}`)")
        paths += found

    rows = {}  # (gap, policy) -> counts
    after = []  # (steps, gap, closing) of front collisions after its merge
    for path in paths:
        header, steps, end = read_capture(path)
        gap, policy = cell_of(header, path)
        r = rows.setdefault((gap, policy), {"episodes": 0, "collision episodes": 0, "front's": 0,
                                            **{k: [0, 0] for k in KINDS}})
        r["episodes"] += 1
        if end["outcome"] != "collision":
            continue
        r["collision episodes"] += 1
        kinds_here = classify(path, header, steps, end)
        r["front's"] += not any(k.startswith("ego") for k, _, _ in kinds_here)
        for kind, fault, detail in kinds_here:
            r[kind][0] += 1
            r[kind][1] += fault
            if detail:
                after.append(detail)

    kinds = [k for k in KINDS if any(r[k][0] for r in rows.values())]
    head = ["gap m", "traffic", "captured episodes", "collision episodes", "of which the front's alone"] + kinds
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * 2 + "---:|" * (len(head) - 2))
    total = {"episodes": 0, "collision episodes": 0, "front's": 0, **{k: [0, 0] for k in KINDS}}
    table = []
    for (gap, policy) in sorted(rows):
        r = rows[(gap, policy)]
        for k in total:
            if isinstance(total[k], list):
                total[k] = [total[k][0] + r[k][0], total[k][1] + r[k][1]]
            else:
                total[k] += r[k]
        table.append((f"{gap:g}", policy, r))
    table.append(("all", "all", total))
    for gap, policy, r in table:
        cells = [gap, policy, str(r["episodes"]), str(r["collision episodes"]), str(r["front's"])]
        cells += [f"{r[k][0]} ({r[k][1]})" for k in kinds]
        print("| " + " | ".join(cells) + " |")
    print()
    print("Collision episodes: those ending in a merge collision (the test's `collisions`); of which the "
          "front's alone: the front merge vehicle collided in them and the ego did not (`front_collisions`). Each kind: collisions "
          "(of which the merge vehicle was at fault).")

    if after:
        def med(xs):
            xs = [x for x in xs if x is not None]
            return f"{statistics.median(xs):.2f}" if xs else "—"
        print()
        print("| front merge vehicle, collisions after its merge | count | steps from its merge, median | "
              "gap ahead at its merge, m, median | closing speed then, m/s, median |")
        print("|---|---:|---:|---:|---:|")
        tight = [a for a in after if a[1] is not None and a[2] is not None and a[2] > 0]
        for name, sel in (("all", after), ("closing on the vehicle ahead as it merged", tight)):
            print(f"| {name} | {len(sel)} | {med([a[0] for a in sel])} | {med([a[1] for a in sel])} | "
                  f"{med([a[2] for a in sel])} |")

    if args.csv:
        tmp = args.csv + ".tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["gap_m", "traffic", "captured_episodes", "collision_episodes", "front_collision_episodes"]
                       + [x for k in KINDS for x in (k.replace(" ", "_"), k.replace(" ", "_") + "_at_fault")])
            for gap, policy, r in table:
                w.writerow([gap, policy, r["episodes"], r["collision episodes"], r["front's"]]
                           + [x for k in KINDS for x in r[k]])
        os.replace(tmp, args.csv)


if __name__ == "__main__":
    main()
