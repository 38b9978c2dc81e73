#!/usr/bin/python3
"""bench/mpi: what MPI ranks buy on this machine, side by side in one run.

1. Training env steps/s of `mpirun -n 2 rampmerge train` (a learner rank per network, every rank
   collecting, in synchronous rounds; docs/training.md)
   against one process `rampmerge train`, same config (configs/three_vehicle.toml, checkpoint
   scoring off so that nothing else competes for the cores) and the same episode count.
   Beside them, two independent one-process trainings at once (seeds 1 and 2): what two
   processes that never talk to each other reach on this machine at that moment, the ceiling of
   any scheme with 2 ranks.
2. Wall time of the full standard test (648 cells, constant ego, all three traffic policies)
   at `mpirun -n 2 rampmerge test` against `rampmerge test --jobs 2`.

Both sides of each comparison run interleaved (the order alternates per repeat); medians. Builds
nothing: it expects build/rampmerge and mpirun (tools/install.sh). Ends with two RESULT lines.

  /usr/bin/python3 bench/mpi/run_bench.py [--episodes 20000] [--repeats 3] [--scene three_vehicle]
"""

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(HERE, "..", "train"))
from run_bench import busy_processes, load, machine  # noqa: E402  (the machine report)

MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]


def write_config(tmp, scene):
    with open(os.path.join(ROOT, "configs", scene + ".toml")) as f:
        text = f.read().replace('"../sumo_networks/taper"',
                                '"' + os.path.join(ROOT, "sumo_networks", "taper") + '"')
    text += "\n[train]\neval_grid_fraction = 0.0\nprogress_interval_s = 0.0\n"
    path = os.path.join(tmp, "bench.toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def last_global_step(run):
    with open(os.path.join(run, "metrics.csv")) as f:
        lines = f.read().splitlines()
    return int(lines[-1].split(",")[1]), len(lines) - 1


def train(binary, config, tmp, episodes, ranks):
    out = os.path.join(tmp, f"train{ranks}")
    shutil.rmtree(out, ignore_errors=True)
    cmd = [binary, "train", "--config", config, "--out", out, "--episodes", str(episodes)]
    if ranks > 1:
        cmd = MPIRUN + ["-n", str(ranks)] + cmd
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    wall = time.perf_counter() - start
    steps, rows = last_global_step(out)
    return {"steps_per_s": steps / wall, "wall_s": wall, "steps": steps, "episodes": rows, "dir": out}


def train_pair(binary, config, tmp, episodes):
    """Two one-process trainings at once (seeds 1 and 2) that share nothing: the sum of their env
    steps/s is what two processes can do on this machine now, the ceiling of any 2-rank scheme."""
    procs = []
    for seed in (1, 2):
        out = os.path.join(tmp, f"pair{seed}")
        shutil.rmtree(out, ignore_errors=True)
        cmd = [binary, "train", "--config", config, "--out", out, "--episodes", str(episodes),
               "--seed", str(seed)]
        procs.append((subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL),
                      out, time.perf_counter()))
    total = 0.0
    for proc, out, start in procs:
        if proc.wait() != 0:
            sys.exit(f"bench/mpi: the pair's training into {out} failed")
        total += last_global_step(out)[0] / (time.perf_counter() - start)
    return total


def test(binary, config, tmp, traffic, mpi):
    out = os.path.join(tmp, "test_mpi" if mpi else "test_jobs")
    shutil.rmtree(out, ignore_errors=True)
    cmd = [binary, "test", "--config", config, "--ego", "constant", "--traffic-checkpoint", traffic,
           "--out", out]
    cmd = MPIRUN + ["-n", "2"] + cmd if mpi else cmd + ["--jobs", "2"]
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - start, out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=20000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--scene", default="three_vehicle", choices=["two_vehicle", "three_vehicle", "full_scene"],
                   help="train on configs/SCENE.toml (default three_vehicle, the issue's figure)")
    p.add_argument("--binary", default=os.path.join(ROOT, "build", "rampmerge"))
    a = p.parse_args()
    if not os.access(a.binary, os.X_OK):
        sys.exit(f"bench/mpi: {a.binary} is not built (tools/install.sh)")
    if shutil.which("mpirun") is None:
        sys.exit("bench/mpi: no mpirun (tools/install.sh installs openmpi-bin)")
    version = subprocess.run([a.binary, "--version"], capture_output=True, text=True).stdout.strip()
    mpi = subprocess.run(["mpirun", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    print("bench/mpi: training env steps/s at 2 MPI ranks vs 1 process; standard test at mpirun -n 2 "
          "vs --jobs 2")
    print(f"machine: {machine()}; load average {load()} at start")
    for b in busy_processes():
        print(f"  busy: {b}")
    print(f"ours: {version}; {mpi}")
    with tempfile.TemporaryDirectory(prefix="rampmerge_bench_mpi_") as tmp:
        config = write_config(tmp, a.scene)
        print(f"\ntraining: {a.scene}, {a.episodes} episodes, checkpoint scoring off, "
              f"{a.repeats} interleaved repeats")
        print("  (pair: two independent one-process trainings at once, seeds 1 and 2, the sum of "
              "their steps/s: the machine's ceiling for two processes)")
        print(f"{'repeat':>6} {'1 rank steps/s':>15} {'2 ranks steps/s':>16} {'ratio':>6} "
              f"{'pair steps/s':>13} {'pair ratio':>10}")
        one, two, pair = [], [], []
        for i in range(a.repeats):
            order = [1, 2] if i % 2 == 0 else [2, 1]
            res = {n: train(a.binary, config, tmp, a.episodes, n) for n in order}
            one.append(res[1]["steps_per_s"])
            two.append(res[2]["steps_per_s"])
            pair.append(train_pair(a.binary, config, tmp, a.episodes))
            print(f"{i + 1:>6} {one[-1]:>15.0f} {two[-1]:>16.0f} {two[-1] / one[-1]:>6.2f} "
                  f"{pair[-1]:>13.0f} {pair[-1] / one[-1]:>10.2f}")
        traffic = os.path.join(tmp, "train1", "resume.ckpt")
        s1, s2, sp = statistics.median(one), statistics.median(two), statistics.median(pair)
        print(f"median {s1:>15.0f} {s2:>16.0f} {s2 / s1:>6.2f} {sp:>13.0f} {sp / s1:>10.2f}")

        print(f"\nstandard test: constant ego, traffic network of the 1-rank run, "
              f"{a.repeats} interleaved repeats")
        print(f"{'repeat':>6} {'--jobs 2 s':>11} {'mpirun -n 2 s':>14} {'ratio':>6}")
        jobs, mpis = [], []
        for i in range(a.repeats):
            order = [False, True] if i % 2 == 0 else [True, False]
            res = {m: test(a.binary, config, tmp, traffic, m) for m in order}
            jobs.append(res[False][0])
            mpis.append(res[True][0])
            same = open(os.path.join(res[False][1], "collisions.csv")).read() == \
                open(os.path.join(res[True][1], "collisions.csv")).read()
            if not same:
                sys.exit("bench/mpi: the two tests' collisions.csv differ")
            print(f"{i + 1:>6} {jobs[-1]:>11.2f} {mpis[-1]:>14.2f} {jobs[-1] / mpis[-1]:>6.2f}")
        j, m = statistics.median(jobs), statistics.median(mpis)
        print(f"median {j:>11.2f} {m:>14.2f} {j / m:>6.2f}  (collisions.csv identical in every repeat)")
    print(f"load average {load()} at the end")
    print(f"RESULT name=mpi_train ratio={s2 / s1:.3f} steps_per_s_1={s1:.0f} steps_per_s_2={s2:.0f} scene={a.scene} "
          f"pair_ratio={sp / s1:.3f}")
    print(f"RESULT name=mpi_test ratio={j / m:.3f} jobs2_s={j:.2f} mpi2_s={m:.2f}")


if __name__ == "__main__":
    main()
