#!/usr/bin/python3
"""tools/plot_training.py: one run, several runs overlaid with a legend, and refusals.

usage: plot_training_test.py PLOT_TRAINING_PY
The metrics.csv files are written here: a few hundred rows in metrics.csv's own columns.
"""
import os
import subprocess
import sys
import tempfile

tool = sys.argv[1]
HEADER = ("episode,global_step,steps,outcome,ego_return,front_return,traffic_return,sigma,"
          "critic_loss,actor_loss,traffic_sigma,traffic_critic_loss,traffic_actor_loss,"
          "merge_updates,traffic_updates,reactive_vehicles,ramp_length,differential,gap\n")


def run_folder(root, name, n, front=False):
    d = os.path.join(root, name)
    os.makedirs(d)
    with open(os.path.join(d, "metrics.csv"), "w") as f:
        f.write(HEADER)
        for e in range(1, n + 1):
            outcome = "collision" if e % 7 == 0 else "success"
            f.write(f"{e},{e * 30},30,{outcome},{-1000 + e},{(5.0 if front else 0)},{-50 + e % 3},"
                    "1.0,0,0,1.0,0,0,0,0,1,50,0,10\n")
    return d


def plot(*args):
    return subprocess.run(["/usr/bin/python3", tool, *args], capture_output=True, text=True)


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


failures = []
with tempfile.TemporaryDirectory() as tmp:
    a = run_folder(tmp, "decay_0.9995", 300)
    b = run_folder(tmp, "decay_0.99995", 200)
    c = run_folder(tmp, "full", 150, front=True)
    r = plot(a)
    if r.returncode != 0 or not os.path.isfile(os.path.join(a, "training.png")):
        failures.append(f"one run: {r.stderr}")
    out = os.path.join(tmp, "study.png")
    r = plot(a, b, c, "--out", out, "--labels", "0.9995,0.99995,full")
    if r.returncode != 0 or not os.path.isfile(out):
        failures.append(f"three runs: {r.stderr}")
    else:
        w, h = png_size(out)
        w1, h1 = png_size(os.path.join(a, "training.png"))
        if h <= h1:  # the full-scene run adds the front vehicle's panel
            failures.append(f"three runs: expected a third panel, heights {h} vs {h1}")
    # the seeds of one variant share a label: one colour and one legend entry per label
    grouped = os.path.join(tmp, "grouped.png")
    r = plot(a, b, c, "--out", grouped, "--labels", "x,x,y")
    if r.returncode != 0 or not os.path.isfile(grouped) or "3 runs, 2 labels" not in r.stdout:
        failures.append(f"grouped labels: exit {r.returncode}, {r.stdout!r} {r.stderr!r}")
    # refusals, none of which writes a file
    empty = os.path.join(tmp, "empty")
    os.makedirs(empty)
    bad = os.path.join(tmp, "bad.png")
    for args, expect in [((a, empty, "--out", bad), "empty/metrics.csv does not exist"),
                         ((a, b), "several runs need --out"),
                         ((a, b, "--out", bad, "--labels", "one"), "--labels has 1 names for 2 runs")]:
        r = plot(*args)
        if r.returncode == 0 or expect not in r.stderr or os.path.exists(bad):
            failures.append(f"{args}: exit {r.returncode}, stderr {r.stderr!r}")
if failures:
    print("\n".join(failures))
    sys.exit(1)
print("ok")
