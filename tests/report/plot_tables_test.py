#!/usr/bin/python3
"""Smoke test of tools/plot_tables.py on the fixtures in tests/report/data (run by CTest).

Usage: plot_tables_test.py TOOL DATA_DIR
"""
import os
import shutil
import subprocess
import sys
import tempfile

PNG = b"\x89PNG\r\n\x1a\n"


def run(tool, *args):
    return subprocess.run(["/usr/bin/python3", tool, *args], capture_output=True, text=True)


def check_pngs(paths, expected):
    names = sorted(os.path.basename(p) for p in paths)
    assert names == sorted(expected), f"wrote {names}, expected {sorted(expected)}"
    for p in paths:
        with open(p, "rb") as f:
            head = f.read(8)
        assert head == PNG, f"{p} is not a PNG"
        assert os.path.getsize(p) > 5000, f"{p} is suspiciously small"


def main():
    tool, data = sys.argv[1], sys.argv[2]
    tmp = tempfile.mkdtemp(prefix="rampmerge_plot_")
    try:
        # a test folder with collisions.csv and ideal.csv beside it, and a run's selection.csv
        test_dir = os.path.join(tmp, "test")
        os.makedirs(test_dir)
        for f in ("collisions.csv", "ideal.csv", "selection.csv", "bounds.csv", "safety.csv"):
            shutil.copy(os.path.join(data, f), test_dir)
        r = run(tool, test_dir, "--out", os.path.join(tmp, "plots"))
        assert r.returncode == 0, r.stderr
        check_pngs(r.stdout.split(), ["collisions_gap_5.png", "collisions_gap_25.png", "collisions_all_gaps.png",
                                      "excess_all_gaps.png", "rss_violations_all_gaps.png", "checkpoints.png"])

        # a safety.csv without its merges column is refused, naming the file
        with open(os.path.join(test_dir, "safety.csv"), "w") as f:
            f.write("gap,ramp_length,differential,policy,rss_violations_at_merge\n5,10,0,random,1\n")
        r = run(tool, test_dir, "--out", os.path.join(tmp, "plots_bad_safety"))
        assert r.returncode != 0 and "safety.csv" in r.stderr and "lacks the columns" in r.stderr, r.stderr
        shutil.copy(os.path.join(data, "safety.csv"), test_dir)

        # a bounds.csv without its excess column is refused, naming the file
        with open(os.path.join(test_dir, "bounds.csv"), "w") as f:
            f.write("gap,ramp_length,differential,episodes,best_achievable,collisions\n5,10,0,5,5,5\n")
        r = run(tool, test_dir, "--out", os.path.join(tmp, "plots2"))
        assert r.returncode != 0 and "bounds.csv" in r.stderr and "lacks the columns" in r.stderr, r.stderr

        # an ideal folder alone, and the selection given explicitly
        ideal_dir = os.path.join(tmp, "ideal")
        os.makedirs(ideal_dir)
        shutil.copy(os.path.join(data, "ideal.csv"), ideal_dir)
        r = run(tool, ideal_dir, "--selection", os.path.join(data, "selection.csv"))
        assert r.returncode == 0, r.stderr
        check_pngs(r.stdout.split(), ["ideal_cooperative.png", "ideal_ego_vs_constant.png", "checkpoints.png"])

        # bad input: a column missing, an empty folder, --help
        bad = os.path.join(tmp, "bad")
        os.makedirs(bad)
        with open(os.path.join(bad, "selection.csv"), "w") as f:
            f.write("checkpoint,episode,collisions\nx,1,2\n")
        r = run(tool, bad)
        assert r.returncode != 0 and "lacks the columns" in r.stderr, r.stderr
        empty = os.path.join(tmp, "empty")
        os.makedirs(empty)
        r = run(tool, empty)
        assert r.returncode != 0 and "holds none of" in r.stderr, r.stderr
        r = run(tool, "--help")
        assert r.returncode == 0 and "collisions.csv" in r.stdout, r.stdout
    finally:
        shutil.rmtree(tmp)
    print("plot_tables: ok")


if __name__ == "__main__":
    main()
