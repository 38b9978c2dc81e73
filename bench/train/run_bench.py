#!/usr/bin/python3
"""bench/train driver: end-to-end training env steps/s of `rampmerge train` against python_ddpg.py.

Builds nothing: it expects build/rampmerge (cmake -S . -B build && cmake --build build). It
picks the Python baseline's torch thread count by a short probe, then runs both sides interleaved
(the order alternates per repeat, so both see the same load), and prints the medians, their
ratio, and one RESULT line last.

  /usr/bin/python3 bench/train/run_bench.py [--episodes 400] [--cpp-episodes 4000] [--repeats 5]
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
PYTHON = "/usr/bin/python3"  # Debian's interpreter: python3-torch and SUMO's libsumo module
OUTCOMES = ("success", "collision", "traffic_collision", "stall")


def machine():
    model = "unknown CPU"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return f"{model}, {os.cpu_count()} cores"


def load():
    one, five, fifteen = os.getloadavg()
    return f"{one:.2f} {five:.2f} {fifteen:.2f}"


def busy_processes():
    """Other processes using a noticeable share of a core right now."""
    out = subprocess.run(["ps", "-eo", "pid,pcpu,args", "--sort=-pcpu"], capture_output=True,
                         text=True).stdout.splitlines()[1:]
    busy = []
    for line in out:
        pid, pcpu, args = line.split(None, 2)
        if float(pcpu) >= 20.0 and int(pid) != os.getpid() and not args.startswith("ps "):
            busy.append(f"{float(pcpu):.0f}% {args[:90]}")
    return busy[:4]


def write_config(tmp):
    """configs/three_vehicle.toml with its network path made absolute, checkpoint scoring and the
    progress line off."""
    src = os.path.join(ROOT, "configs", "three_vehicle.toml")
    with open(src) as f:
        text = f.read()
    net = os.path.normpath(os.path.join(ROOT, "configs", "..", "sumo_networks", "taper"))
    text, n = re.subn(r'(?m)^network\s*=\s*".*"$', f'network = "{net}"', text)
    if n != 1 or "[train]" in text:
        sys.exit(f"run_bench: {src} changed shape (network line or [train] section); update write_config")
    text += "\n[train]\neval_grid_fraction = 0.0\nprogress_interval_s = 0\n"
    path = os.path.join(tmp, "three_vehicle_bench.toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def run_cpp(binary, config, tmp, episodes, seed):
    """One `rampmerge train` process: env steps, loop time (its own log line), process wall."""
    out = os.path.join(tmp, f"run_{episodes}_{seed}")
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    p = subprocess.run([binary, "train", "--config", config, "--out", out, "--episodes", str(episodes),
                        "--seed", str(seed)],
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"run_bench: rampmerge train failed ({p.returncode}):\n{p.stderr}")
    m = re.search(r"trained (\d+) episodes \((\d+) env steps\) in ([0-9.]+) s", p.stderr)
    if not m:
        sys.exit(f"run_bench: no 'trained ... in T s' line in rampmerge's log:\n{p.stderr}")
    with open(os.path.join(out, "metrics.csv")) as f:
        header = f.readline().strip().split(",")
        rows = [dict(zip(header, line.strip().split(","))) for line in f if line.strip()]
    steps = int(rows[-1]["global_step"])
    if int(m.group(1)) != episodes or int(m.group(2)) != steps or len(rows) != episodes:
        sys.exit("run_bench: rampmerge's log and metrics.csv disagree on episodes or steps")
    updates = sum(int(r["merge_updates"]) + int(r["traffic_updates"]) for r in rows)
    outcomes = {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES}
    shutil.rmtree(out, ignore_errors=True)
    loop_s = float(m.group(3))
    return {"episodes": episodes, "env_steps": steps, "loop_s": loop_s, "wall_s": wall,
            "steps_per_s": steps / loop_s, "steps_per_s_wall": steps / wall, "updates": updates,
            "outcomes": outcomes}


def run_python(episodes, threads, seed):
    cmd = [PYTHON, os.path.join(HERE, "python_ddpg.py"), "--episodes", str(episodes), "--seed", str(seed)]
    if threads:
        cmd += ["--threads", str(threads)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"run_bench: python_ddpg.py failed ({p.returncode}):\n{p.stderr}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def pooled(runs):
    return {o: sum(r["outcomes"][o] for r in runs) for o in OUTCOMES}


def mix(outcomes):
    n = sum(outcomes.values())
    return " ".join(f"{o} {outcomes[o] / n:.1%}" for o in OUTCOMES)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build folder with rampmerge")
    ap.add_argument("--episodes", type=int, default=400, help="Python episodes per repeat (and the C++ same-count run)")
    ap.add_argument("--cpp-episodes", type=int, default=5000,
                    help="C++ episodes per repeat for the headline figure (its log gives the loop time "
                         "to 0.1 s, so it needs a few seconds of training)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--probe-episodes", type=int, default=40, help="Python episodes per thread-probe run")
    ap.add_argument("--probe-runs", type=int, default=4, help="thread-probe runs per candidate")
    ap.add_argument("--threads", type=int, default=0, help="torch threads for Python (0: probe 1 vs default vs cores)")
    a = ap.parse_args()

    binary = os.path.join(a.build, "rampmerge")
    if not os.access(binary, os.X_OK):
        sys.exit(f"run_bench: {binary} not found; build first: cmake -S . -B build && cmake --build build")
    version = subprocess.run([binary, "--version"], capture_output=True, text=True).stdout.strip()
    probe = subprocess.run([PYTHON, "-c", "import sys, torch, libsumo; print(torch.__version__, torch.get_num_threads(), "
                            "libsumo.simulation.getVersion()[1], sys.version.split()[0], sep='|')"],
                           capture_output=True, text=True)
    if probe.returncode != 0:
        sys.exit(f"run_bench: {PYTHON} lacks torch or libsumo (Debian python3-torch, sumo):\n{probe.stderr}")
    torch_version, default_threads, sumo_version, py_version = probe.stdout.strip().split('|')

    print("bench/train: end-to-end training env steps/s, rampmerge train (C++) vs CleanRL-style Python DDPG")
    print(f"machine: {machine()}; load average {load()} at start")
    for b in busy_processes():
        print(f"  busy: {b}")
    print(f"ours: {version} ({binary}, run from a copy)")
    print(f"python: {PYTHON} {py_version}, torch {torch_version} (CPU), {sumo_version} libsumo")
    print(f"scene three_vehicle; repeat i trains with seed i on both sides; Python {a.episodes} episodes per "
          f"repeat; C++ {a.cpp_episodes} episodes per repeat for the headline, plus a run of {a.episodes} (the "
          f"Python count) timed as a whole process")

    with tempfile.TemporaryDirectory(prefix="bench_train_") as tmp:
        config = write_config(tmp)
        # run a copy, so that a rebuild during the benchmark cannot swap the binary between repeats
        binary = shutil.copy2(binary, os.path.join(tmp, "rampmerge"))

        # torch threads for the baseline: 1, torch's default and the core count, the faster wins
        threads = a.threads
        if not threads:
            candidates = sorted({1, int(default_threads), os.cpu_count() or 1})
            probes = {t: [] for t in candidates}
            for k in range(a.probe_runs):
                for t in candidates if k % 2 == 0 else reversed(candidates):
                    probes[t].append(run_python(a.probe_episodes, t, 1)["steps_per_s"])
            med = {t: statistics.median(v) for t, v in probes.items()}
            # the fastest, but more threads must beat fewer by over 3% (the noise of this probe)
            threads = candidates[0]
            for t in candidates[1:]:
                if med[t] > 1.03 * med[threads]:
                    threads = t
            print(f"torch threads probe ({a.probe_episodes} episodes x {a.probe_runs} each, interleaved, medians; "
                  f"torch's default here is {default_threads}): " +
                  ", ".join(f"{t} thread{'s' if t > 1 else ''} {med[t]:.0f} steps/s" for t in candidates) +
                  f" -> {threads} (more threads must be over 3% faster to win)")

        cpp, cpp_same, py = [], [], []
        print(f"\n{'repeat':>6} {'C++ steps/s':>12} {'C++ loop s':>10} {'C++ same-count':>15} "
              f"{'Python steps/s':>15} {'Python loop s':>13} {'ratio':>7}  load")
        for i in range(a.repeats):
            seed = i + 1  # repeat i uses seed i + 1 on both sides

            def do_cpp():
                cpp.append(run_cpp(binary, config, tmp, a.cpp_episodes, seed))
                cpp_same.append(run_cpp(binary, config, tmp, a.episodes, seed))

            def do_py():
                py.append(run_python(a.episodes, threads, seed))

            for step in ((do_cpp, do_py) if i % 2 == 0 else (do_py, do_cpp)):
                step()
            c, s, p = cpp[-1], cpp_same[-1], py[-1]
            print(f"{i + 1:>6} {c['steps_per_s']:>12.0f} {c['loop_s']:>10.1f} {s['steps_per_s_wall']:>15.0f} "
                  f"{p['steps_per_s']:>15.1f} {p['wall_s']:>13.2f} {c['steps_per_s'] / p['steps_per_s']:>7.1f}  {load()}")

    ours = statistics.median(c["steps_per_s"] for c in cpp)
    ours_same = statistics.median(s["steps_per_s_wall"] for s in cpp_same)
    theirs = statistics.median(p["steps_per_s"] for p in py)
    ratio = ours / theirs
    paired = statistics.median(c["steps_per_s"] / p["steps_per_s"] for c, p in zip(cpp, py))

    # the same work per step: updates per env step, and the outcome mix at the same episode count
    def work(runs):
        steps = sum(r["env_steps"] for r in runs)
        return f"{steps} env steps, {sum(r['updates'] for r in runs) / steps:.3f} updates/step"
    print(f"\nwork, summed over the repeats (seeds 1-{a.repeats}): Python {a.episodes} episodes each: {work(py)}; "
          f"C++ {a.episodes} episodes each: {work(cpp_same)}; C++ {a.cpp_episodes} episodes each: {work(cpp)}")
    po, co = pooled(py), pooled(cpp_same)
    print(f"outcome mix after {a.episodes} episodes, pooled over the seeds: Python {mix(po)}")
    print(f"{'':>57}C++    {mix(co)}")
    n = a.repeats * a.episodes
    far = [o for o in OUTCOMES if abs(po[o] - co[o]) / n > 0.10]
    print("outcome mixes agree within 10 points" if not far else
          f"NOTE: outcome mixes differ by more than 10 points in {', '.join(far)} (early training varies "
          f"much between seeds)")
    print(f"Python self-check: {py[0]['self_check']}")
    print(f"load average {load()} at end")

    print(f"\nC++ (rampmerge train, {a.cpp_episodes} episodes, training loop): {ours:.0f} env steps/s (median of {a.repeats})")
    print(f"C++ ({a.episodes} episodes, whole process incl. SUMO start and run folder): {ours_same:.0f} env steps/s")
    print(f"Python (torch {torch_version}, {threads} thread{'s' if threads > 1 else ''}, {a.episodes} episodes, "
          f"training loop): {theirs:.1f} env steps/s (median of {a.repeats})")
    per_update = statistics.median(c["updates"] / c["loop_s"] for c in cpp) / \
        statistics.median(p["updates"] / p["wall_s"] for p in py)
    print(f"ratio {ratio:.1f} (ratio of medians; median of paired ratios {paired:.1f}; per gradient update "
          f"{per_update:.1f}); target >= 40")
    print(f"RESULT name=train_vs_python ratio={ratio:.1f} ours_steps_per_s={ours:.0f} python_steps_per_s={theirs:.1f}")


if __name__ == "__main__":
    main()
