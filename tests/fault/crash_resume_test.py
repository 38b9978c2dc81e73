#!/usr/bin/env python3
"""Crash-resume at random points (issue 16 item 4; docs/testing.md#reliability).

Kills `rampmerge train` (its whole process group: the trainer and its checkpoint scorer) with
SIGKILL at seeded random moments, resumes each killed run with --resume, and checks that every
run ends with metrics.csv, resume.ckpt and checkpoints/ byte-identical to an uninterrupted run.
The moments are of three kinds, in turn: a random time of the run; while a checkpoint is being
written (its temp file exists); while the scorer scores a checkpoint (it is written, not yet in
selection.csv).

usage: crash_resume_test.py RAMPMERGE_BIN [--points N] [--seed S] [--episodes E]
Prints one line per point and `crash-resume: K/N identical`; exits 1 unless K == N.
"""
import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

CONFIG = """seed = 11
[scene]
kind = "three_vehicle"
network = "{source}/sumo_networks/taper"
[test]
ramp_lengths_m = [30, 50]
differentials_m = [0]
gaps_m = [25]
traffic_policies = ["constant"]
[train]
progress_interval_s = 0.0
eval_grid_fraction = 1.0
finalists = 0
keep_checkpoints = 0
"""


def train(binary, config, out, episodes, every, resume=False):
    args = [binary, "train", "--out", out, "--episodes", str(episodes),
            "--checkpoint-every", str(every)]
    args += ["--resume"] if resume else ["--config", config]
    return subprocess.Popen(args, cwd=SOURCE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)


def finish(proc, what):
    _, err = proc.communicate(timeout=600)
    if proc.returncode != 0:
        sys.exit(f"crash-resume: {what} exited {proc.returncode}:\n{err.decode()}")


def compared_files(run):
    files = ["metrics.csv", "resume.ckpt"]
    files += sorted("checkpoints/" + f for f in os.listdir(os.path.join(run, "checkpoints")))
    return files


def same(a, b, files):
    bad = []
    for f in files:
        pa, pb = os.path.join(a, f), os.path.join(b, f)
        if not os.path.exists(pb):
            bad.append(f + " missing")
            continue
        with open(pa, "rb") as x, open(pb, "rb") as y:
            if x.read() != y.read():
                bad.append(f + " differs")
    return bad


def temp_checkpoint(run):
    for d in (run, os.path.join(run, "checkpoints")):
        try:
            for f in os.listdir(d):
                if f.startswith(".") and ".ckpt.tmp" in f:
                    return True
        except FileNotFoundError:
            pass
    return False


def scored(run):
    try:
        with open(os.path.join(run, "selection.csv")) as f:
            return f.read()
    except FileNotFoundError:
        return ""


def kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=60)
    # no process of the group outlives the kill
    deadline = time.time() + 10
    while time.time() < deadline:
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    sys.exit("crash-resume: processes of the killed run are still alive")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("binary")
    ap.add_argument("--points", type=int, default=20)
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--episodes", type=int, default=30)
    ap.add_argument("--every", type=int, default=5)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    os.environ.setdefault("SUMO_HOME", "/usr/share/sumo")
    work = tempfile.mkdtemp(prefix="rampmerge_crash_resume_")
    try:
        config = os.path.join(work, "config.toml")
        with open(config, "w") as f:
            f.write(CONFIG.format(source=SOURCE))
        reference = os.path.join(work, "reference")
        start = time.time()
        finish(train(a.binary, config, reference, a.episodes, a.every), "the reference run")
        wall = time.time() - start
        files = compared_files(reference)
        checkpoints = a.episodes // a.every
        identical = 0
        for i in range(a.points):
            run = os.path.join(work, f"run{i}")
            kind = ("random time", "checkpoint write", "scoring run")[i % 3]
            proc = train(a.binary, config, run, a.episodes, a.every)
            t0 = time.time()
            hit = False
            if kind == "random time":
                time.sleep(rng.uniform(0.05, 0.95) * wall)
                hit = proc.poll() is None
            elif kind == "checkpoint write":
                while proc.poll() is None and time.time() - t0 < wall * 3:
                    if temp_checkpoint(run):
                        hit = True
                        break
                    time.sleep(0.0002)
            else:
                k = rng.randint(1, max(1, checkpoints - 1)) * a.every
                name = os.path.join(run, "checkpoints", "ckpt_%010d.ckpt" % k)
                while proc.poll() is None and not os.path.exists(name):
                    time.sleep(0.001)
                time.sleep(rng.uniform(0.0, 0.05))
                hit = proc.poll() is None and ("ckpt_%010d" % k) not in scored(run)
            at = time.time() - t0
            kill_group(proc)
            # as tools/main_job.sh does: resume a run that has its config.toml, else start over
            resume = os.path.exists(os.path.join(run, "config.toml"))
            finish(train(a.binary, config, run, a.episodes, a.every, resume=resume),
                   f"the {'resume' if resume else 'restart'} of point {i}")
            bad = same(reference, run, files)
            extra = sorted(set(compared_files(run)) - set(files))
            if extra:
                bad.append("extra files " + ", ".join(extra))
            ok = not bad and hit
            identical += ok
            print(f"point {i}: killed at {at:.3f} s ({kind}{'' if hit else ', MISSED'}): "
                  f"{'identical' if not bad else '; '.join(bad)}", flush=True)
            shutil.rmtree(run, ignore_errors=True)
        print(f"crash-resume: {identical}/{a.points} identical")
        return 0 if identical == a.points else 1
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
