#!/usr/bin/python3
"""Test of tools/compare_tests.py on the summaries in tests/report/data/compare_* (run by CTest).

Usage: compare_tests_test.py TOOL DATA_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile


def run(tool, *args):
    return subprocess.run(["/usr/bin/python3", tool, *args], capture_output=True, text=True)


def rows(text):
    """The Markdown table rows of text, as lists of cells (header and rule rows included)."""
    return [[c.strip() for c in line.strip().strip("|").split("|")] for line in text.splitlines() if line.startswith("|")]


def write_rows(folder, lines):
    """collisions.csv of `folder`, with `lines` after its header."""
    with open(os.path.join(folder, "collisions.csv"), "w") as f:
        f.write("gap,ramp_length,differential,policy,episodes,collisions\n" + "".join(line + "\n" for line in lines))


def main():
    tool, data = sys.argv[1], sys.argv[2]
    a, b = os.path.join(data, "compare_a"), os.path.join(data, "compare_b")
    sa = json.load(open(os.path.join(a, "summary.json")))
    r = run(tool, f"first={a}", f"second={b}")
    assert r.returncode == 0, r.stderr
    per_ego_text, per_gap_text = r.stdout.split("\n\n", 1)
    table = {row[0]: row[1:] for row in rows(per_ego_text)}
    gap_table = {row[0]: row[1:] for row in rows(per_gap_text)}

    # the per-ego table: collisions, %, per policy (a skipped policy reads as a dash), stalls, excess
    first = table["first"]
    assert first[:2] == [str(sa["collisions"]), f"{100 * sa['totals']['collision_rate']:.1f}"], first
    assert first[2:5] == [str(sa["per_policy"][p]["collisions"]) for p in ("constant", "random", "reactive")], first
    assert first[5] == str(sa["stalls"]), first
    assert first[6] == str(sa["ideal"]["cooperative"]["excess_cells"]), first
    assert first[8] == str(sa["ideal"]["best_achievable"]["excess_cells"]), first
    assert table["second"][4] == "—", table["second"]
    assert table["second"][8] == "—", table["second"]  # a summary from before best_achievable

    # the per-gap table, in numeric gap order, and the first ego's excess per gap
    assert gap_table["ego"] == ["gap 5 m", "gap 25 m"], gap_table["ego"]
    assert gap_table["first"] == [f"{100 * sa['per_gap'][g]['collision_rate']:.1f}" for g in ("5", "25")]
    coop = sa["ideal"]["cooperative"]["per_gap"]
    assert gap_table["first: excess cells (collisions)"] == [f"{coop[g]['excess_cells']} ({coop[g]['excess']})"
                                                             for g in ("5", "25")]
    assert gap_table["cooperatively unavoidable cells"] == ["1", "0"]
    best = sa["ideal"]["best_achievable"]["per_gap"]
    assert gap_table["collisions no controller avoids"] == [str(best[g]["unavoidable_episodes"]) for g in ("5", "25")]
    assert gap_table["first: excess cells over the best achievable (collisions)"] == ["1 (5)", "0 (0)"]

    # bad input: another grid, a folder without a summary, a summary of something else, no NAME=
    tmp = tempfile.mkdtemp(prefix="rampmerge_compare_")
    try:
        other = os.path.join(tmp, "other")
        os.makedirs(other)
        s = dict(sa)
        s["grid"] = dict(sa["grid"], gaps_m=[5.0, 50.0])
        json.dump(s, open(os.path.join(other, "summary.json"), "w"))
        r = run(tool, f"a={a}", f"o={other}")
        assert r.returncode != 0 and "not on the same grid" in r.stderr, r.stderr
        r = run(tool, f"x={tmp}")
        assert r.returncode != 0 and "summary.json" in r.stderr, r.stderr
        wrong = os.path.join(tmp, "wrong")
        os.makedirs(wrong)
        json.dump({"episodes": 3}, open(os.path.join(wrong, "summary.json"), "w"))
        r = run(tool, f"w={wrong}")
        assert r.returncode != 0 and "no 'collisions'" in r.stderr, r.stderr
        r = run(tool, a)
        assert r.returncode != 0 and "NAME=DIR" in r.stderr, r.stderr
        r = run(tool, "--help")
        assert r.returncode == 0 and "summary.json" in r.stdout, r.stdout

        # table 3, from bounds.csv and collisions.csv: the excess over the best achievable at
        # gaps >= --from-gap by traffic policy, as "cells (collisions)"; hand-computed below
        full = os.path.join(tmp, "full")
        shutil.copytree(a, full)
        with open(os.path.join(full, "bounds.csv"), "w") as f:
            f.write("gap,ramp_length,differential,cooperative,ego_vs_constant,ego_vs_random,"
                    "episodes,best_achievable,collisions,excess\n"
                    "5,10,0,1,1,3,5,4,5,1\n25,10,0,0,0,2,7,2,6,4\n")
        write_rows(full, ["5,10,0,constant,1,1", "5,10,0,random,4,4", "25,10,0,constant,1,1",
                          "25,10,0,random,4,4", "25,10,0,reactive,2,1"])
        r = run(tool, f"full={full}")
        assert r.returncode == 0, r.stderr
        third = {row[0]: row[1:] for row in rows(r.stdout.split("\n\n")[2])}
        assert third["ego"][0] == "gaps ≥ 15 m: cells", third["ego"]
        # gap 25 only: constant 1 > 0, random 4 - 2 = 2, reactive 1 > 0
        assert third["full"] == ["1", "1 (1)", "1 (2)", "1 (1)"], third["full"]
        r = run(tool, "--from-gap", "5", f"full={full}")
        third = {row[0]: row[1:] for row in rows(r.stdout.split("\n\n")[2])}
        # gap 5 too: constant 1 - 1 = 0, random 4 - 3 = 1
        assert third["full"] == ["2", "1 (1)", "2 (3)", "1 (1)"], third["full"]
        # table 5, --per-gap: table 3's cells gap by gap; a policy without rows at a gap is absent
        r = run(tool, "--from-gap", "5", "--per-gap", f"full={full}")
        assert r.returncode == 0, r.stderr
        fifth = {row[0]: row[1:] for row in rows(r.stdout.split("\n\n")[3])}
        assert fifth["ego"] == ["vs constant, gap 5 m: cells", "vs constant, gap 25 m: cells",
                                "vs random, gap 5 m: cells", "vs random, gap 25 m: cells",
                                "vs reactive, gap 25 m: cells"], fifth["ego"]
        assert fifth["full"] == ["0", "1", "1", "1", "1"], fifth["full"]
        assert len(run(tool, f"full={full}").stdout.strip().split("\n\n")) == 3  # off without the flag
        # table 4, --reference: each ego's cells above and below the reference's, per policy
        ref = os.path.join(tmp, "ref")
        shutil.copytree(full, ref)
        write_rows(ref, ["5,10,0,constant,1,0", "5,10,0,random,4,0", "25,10,0,constant,1,0",
                         "25,10,0,random,4,6", "25,10,0,reactive,2,1"])
        r = run(tool, "--reference", "ref", f"full={full}", f"ref={ref}")
        assert r.returncode == 0, r.stderr
        fourth = {row[0]: row[1:] for row in rows(r.stdout.split("\n\n")[3])}
        assert "ref" not in fourth, fourth
        assert fourth["ego"][0] == "vs constant: cells above ref (collisions)", fourth["ego"]
        # gap 25 only: constant 1 over 0, random 4 under 6, reactive equal
        assert fourth["full"] == ["1 (1)", "0 (0)", "0 (0)", "1 (2)", "0 (0)", "0 (0)"], fourth["full"]
        r = run(tool, "--reference", "nobody", f"full={full}")
        assert r.returncode != 0 and "'nobody'" in r.stderr, r.stderr
        # a grid without reactive traffic reads as a dash; a folder without the CSVs drops table 3
        write_rows(full, ["25,10,0,constant,1,0"])
        r = run(tool, f"full={full}")
        assert {row[0]: row[1:] for row in rows(r.stdout.split("\n\n")[2])}["full"] == \
            ["1", "0 (0)", "—", "—"], r.stdout
        r = run(tool, f"full={full}", f"second={b}")
        assert r.returncode == 0 and len(r.stdout.strip().split("\n\n")) == 2, r.stdout
        with open(os.path.join(full, "collisions.csv"), "w") as f:
            f.write("gap,policy\n25,constant\n")
        r = run(tool, f"full={full}")
        assert r.returncode != 0 and "collisions.csv" in r.stderr, r.stderr
    finally:
        shutil.rmtree(tmp)
    print("compare_tests: ok")


if __name__ == "__main__":
    main()
