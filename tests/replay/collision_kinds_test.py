#!/usr/bin/python3
"""Test of tools/collision_kinds.py on captures of a real full-scene standard test (run by CTest).

Usage: collision_kinds_test.py TOOL RAMPMERGE_BIN NETWORK_DIR

A small full-scene grid runs in SUMO with the `accel` and `random` egos, capturing the episodes
that end in a collision; the tool's per-cell counts must equal the test's own collisions.csv.
Then bad captures must be refused with the file's name.
"""
import csv
import os
import shutil
import subprocess
import sys
import tempfile

CONFIG = """seed = 3
[scene]
kind = "full_scene"
network = "{network}"
[test]
ramp_lengths_m = [20.0, 60.0, 150.0]
differentials_m = [-10.0, 10.0]
gaps_m = [5.0, 15.0]
traffic_policies = ["constant", "random"]
random_episodes = 3
"""


def run(*args):
    return subprocess.run(list(args), capture_output=True, text=True)


def main():
    tool, binary, network = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3])
    tmp = tempfile.mkdtemp(prefix="rampmerge_kinds_")
    try:
        cfg = os.path.join(tmp, "fs.toml")
        with open(cfg, "w") as f:
            f.write(CONFIG.format(network=network))
        kinds_seen = set()
        for ego in ("accel", "random"):
            out, cap = os.path.join(tmp, ego), os.path.join(tmp, ego + "_cap")
            r = run(binary, "test", "--config", cfg, "--ego", ego, "--out", out, "--capture", cap, "--no-fcd")
            assert r.returncode == 0, r.stderr
            expect = {}
            for row in csv.DictReader(open(os.path.join(out, "collisions.csv"))):
                e = expect.setdefault((float(row["gap"]), row["policy"]), [0, 0, 0])
                e[0] += int(row["collisions"]) + int(row["traffic_collisions"])  # what --capture keeps
                e[1] += int(row["collisions"])
                e[2] += int(row["front_collisions"])
            assert sum(e[1] for e in expect.values()) > 0, f"{ego}: no collision to classify"
            table = os.path.join(tmp, ego + ".csv")
            r = run("/usr/bin/python3", tool, cap, "--csv", table)
            assert r.returncode == 0, r.stderr
            assert "| gap m | traffic |" in r.stdout, r.stdout
            got = {}
            for row in csv.DictReader(open(table)):
                if row["gap_m"] == "all":
                    total = row
                    continue
                got[(float(row["gap_m"]), row["traffic"])] = row
                kinds = [k for k in row if k.startswith(("ego_", "front_a")) and not k.endswith("_at_fault")]
                n = sum(int(row[k]) for k in kinds)
                # every merge-collision episode has at least one merge-vehicle collision, and at
                # most two (both merge vehicles in one step); faults never exceed the collisions
                assert int(row["collision_episodes"]) <= n <= 2 * int(row["collision_episodes"]), row
                for k in kinds:
                    assert 0 <= int(row[k + "_at_fault"]) <= int(row[k]), (k, row)
                    if int(row[k]):
                        kinds_seen.add(k)
            for cell, (captured, collisions, front) in expect.items():
                if captured == 0:
                    assert cell not in got, cell
                    continue
                row = got[cell]
                assert int(row["captured_episodes"]) == captured, (ego, cell, row)
                assert int(row["collision_episodes"]) == collisions, (ego, cell, row)
                assert int(row["front_collision_episodes"]) == front, (ego, cell, row)
            assert int(total["collision_episodes"]) == sum(e[1] for e in expect.values())
        # the front merge vehicle's and the ego's collisions are both told apart
        assert any(k.startswith("front") for k in kinds_seen), kinds_seen
        assert any(k.startswith("ego") for k in kinds_seen), kinds_seen

        # bad input: a cut capture, one with a damaged line, an empty folder, a missing folder
        cap = os.path.join(tmp, "accel_cap")
        victim = sorted(f for f in os.listdir(cap) if f.endswith(".capture"))[0]
        bad = os.path.join(tmp, "bad")
        os.makedirs(bad)
        data = open(os.path.join(cap, victim), "rb").read()
        open(os.path.join(bad, victim), "wb").write(data[: len(data) // 2])
        r = run("/usr/bin/python3", tool, bad)
        assert r.returncode == 2 and victim in r.stderr and "truncated" in r.stderr, r.stderr
        lines = data.split(b"\n")
        lines[1] = lines[1][:-3] + b"#!}"  # same length, no longer JSON
        open(os.path.join(bad, victim), "wb").write(b"\n".join(lines))
        r = run("/usr/bin/python3", tool, bad)
        assert r.returncode == 2 and f"{victim}:2: not JSON" in r.stderr, r.stderr
        lines = data.split(b"\n")
        del lines[2]  # a step dropped: the end record's counts no longer match
        open(os.path.join(bad, victim), "wb").write(b"\n".join(lines))
        r = run("/usr/bin/python3", tool, bad)
        assert r.returncode == 2 and "damaged" in r.stderr, r.stderr
        empty = os.path.join(tmp, "empty")
        os.makedirs(empty)
        r = run("/usr/bin/python3", tool, empty)
        assert r.returncode == 2 and "no *.capture files" in r.stderr, r.stderr
        r = run("/usr/bin/python3", tool, os.path.join(tmp, "nowhere"))
        assert r.returncode == 2 and "no such folder" in r.stderr, r.stderr
        r = run("/usr/bin/python3", tool, "--help")
        assert r.returncode == 0 and "usage:" in r.stdout and "front after its merge" in r.stdout, r.stdout
        print("collision_kinds_test: ok")
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
