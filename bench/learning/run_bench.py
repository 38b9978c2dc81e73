#!/usr/bin/python3
"""bench/learning: what the main job's training yields, and how long it takes.

Runs what tools/main_job.sh runs after the build, on its embedded default
(configs/quickstart.toml): `rampmerge train` (checkpoints scored beside it, the finalists decide
best.ckpt), then the full standard test of best.ckpt with the `brake` and `constant` egos beside
it. Prints the best controller's collisions and stalls next to the best achievable and the two
fixed egos, in one table from that one run, and ends with

  RESULT name=learning_main_job ratio=<collisions / best achievable> collisions=<n> stalls=<n>
         bound=<n> wall_s=<training and selection, s> brake_collisions=<n> test_s=<s>

Builds nothing: it expects build/rampmerge (tools/install.sh). Deterministic apart from the
wall times: the same build and machine give the same collisions.

  /usr/bin/python3 bench/learning/run_bench.py [--config configs/quickstart.toml] [--keep DIR]
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(HERE, "..", "train"))
from run_bench import busy_processes, load, machine  # noqa: E402  (the machine report)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", default=os.path.join(ROOT, "configs", "quickstart.toml"))
    p.add_argument("--binary", default=os.path.join(ROOT, "build", "rampmerge"))
    p.add_argument("--keep", help="keep the run folder here instead of a temporary one")
    a = p.parse_args()
    if not os.access(a.binary, os.X_OK):
        sys.exit(f"bench/learning: {a.binary} is not built (tools/install.sh)")
    version = subprocess.run([a.binary, "--version"], capture_output=True, text=True).stdout.strip()
    print("bench/learning: the main job's training and selection, then its standard test")
    print(f"machine: {machine()}; load average {load()} at start")
    for b in busy_processes():
        print(f"  busy: {b}")
    print(f"ours: {version}; config {os.path.relpath(a.config, ROOT)}")
    tmp = tempfile.mkdtemp(prefix="rampmerge_bench_learning_")
    run = a.keep or os.path.join(tmp, "run")
    if a.keep:
        shutil.rmtree(run, ignore_errors=True)
    try:
        start = time.perf_counter()
        subprocess.run([a.binary, "train", "--config", a.config, "--out", run], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        train_s = time.perf_counter() - start
        start = time.perf_counter()
        subprocess.run([a.binary, "test", "--config", os.path.join(run, "config.toml"), "--ego",
                        "checkpoint:" + os.path.join(run, "best.ckpt"), "--out",
                        os.path.join(run, "test"), "--jobs", str(os.cpu_count() or 2),
                        "--baselines", "brake,constant"], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        test_s = time.perf_counter() - start
        with open(os.path.join(run, "test", "summary.json")) as f:
            summary = json.load(f)
        with open(os.path.join(run, "best.csv")) as f:
            best = dict(zip(*[line.strip().split(",") for line in f.readlines()[:2]]))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    total = summary["totals"]
    bound = summary["standing"]["best_achievable"]
    base = {b["ego"]: b for b in summary["standing"]["baselines"]}
    episodes = total["episodes"]
    print(f"\ntraining + selection {train_s:.0f} s; best.ckpt = {best['checkpoint']} "
          f"(episode {best['episode']}); standard test of it and both baselines {test_s:.0f} s\n")
    print(f"| controller | collisions | stalls | stall % |\n|---|---:|---:|---:|")
    print(f"| best achievable | {bound} | 0 | 0.00 |")
    print(f"| best.ckpt | {total['collisions']} | {total['stalls']} | "
          f"{100.0 * total['stalls'] / episodes:.2f} |")
    for name in ("brake", "constant"):
        b = base[name]
        print(f"| {name} | {b['collisions']} | {b['stalls']} | {100.0 * b['stalls'] / b['episodes']:.2f} |")
    print(f"load average {load()} at the end")
    print(f"RESULT name=learning_main_job ratio={total['collisions'] / bound:.3f} "
          f"collisions={total['collisions']} stalls={total['stalls']} bound={bound} "
          f"wall_s={train_s:.0f} brake_collisions={base['brake']['collisions']} test_s={test_s:.0f}")


if __name__ == "__main__":
    main()
