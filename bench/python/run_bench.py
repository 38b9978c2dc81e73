#!/usr/bin/env python3
"""Benchmark: env steps/s of rampmerge.parallel_env driven from Python, against a hand-written
Python loop through Debian's libsumo module for the same scene, and against the C++ bridge.

Scene (bench/bridge's): three vehicles, L = 125 m, d = 5 m, gap 15 m, 25 m/s; every vehicle
is commanded every step with a constant action and the ego merges in step 50 (400 episodes per
repeat, as bench_bridge).

- ours: parallel_env(traffic_policy="reactive") so all three vehicles are agents; each step is
  env.step({agent: 0.0 for agent in env.agents}), returning PettingZoo's five dicts.
- libsumo loop: what a sumo-rl-style user writes: the same SUMO calls as the bridge (remove, one
  empty step and add/moveTo/setSpeedMode/setLaneChangeMode/setPreviousSpeed per episode;
  setSpeed x3, changeLane at the goal, simulationStep, getLaneID/getLanePosition/getSpeed x3 per
  step), plus the per-agent outputs a Parallel env returns: float32 observation arrays (gaps,
  closing speeds, distance to the goal), rewards, terminations, truncations and infos dicts.
  Its "bare" variant (the SUMO calls alone) is printed too.
- C++: bench_bridge's bridged steps/s (build it with -DRAMPMERGE_BUILD_BENCH=ON; path from
  --bench-bridge or the build folder), run here on this machine.
- vector: vector_env(2) against vector_env(1) and against one in-process gym_env (sampled
  scenarios, mixed traffic, action 0, same number of steps), with the wall time per round and
  the CPU time of the parent and the workers per round. By default environment 0 runs in the
  calling process, so vector_env(1) is one in-process environment and vector_env(2) adds one
  worker. Beside them the same with every environment in a worker (worker=True): vector_env(1)
  then measures the hand-off to a worker, and vector_env(2) three processes on the cores.

Each measurement runs in its own process (libsumo: one simulation per process; and Debian's
libsumo module and our core never share one). Medians of interleaved repeats.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/run_bench.py [--repeats 5]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE.parents[1]
CONFIG = SOURCE / "configs" / "three_vehicle.toml"
NET = SOURCE / "sumo_networks" / "taper" / "taper.net.xml"
EPISODES, STEPS = 400, 50
PIN = {"ramp_length": 125.0, "differential": 5.0, "gap": 15.0, "policy": "reactive",
       "standard_test": True}


def part_ours() -> dict:
    import rampmerge
    env = rampmerge.parallel_env(config=CONFIG, seed=1, traffic_policy="reactive")
    assert not env.in_worker
    steps = 0
    t0 = time.perf_counter()
    for e in range(EPISODES):
        obs, infos = env.reset(options=PIN)
        while env.agents:
            obs, rewards, terms, truncs, infos = env.step({a: 0.0 for a in env.agents})
            steps += 1
    dt = time.perf_counter() - t0
    assert infos["ego"]["outcome"] == "success" and steps == EPISODES * STEPS, (steps, infos)
    env.close()
    return {"steps_per_s": steps / dt}


def part_libsumo(bare: bool) -> dict:
    import numpy as np
    import libsumo as ls
    ls.start(["sumo", "--net-file", str(NET), "--step-length", "0.1", "--seed", "1",
              "--step-method.ballistic", "true", "--no-step-log", "true", "--no-warnings", "true",
              "--duration-log.disable", "true", "--collision.action", "warn",
              "--collision.check-junctions", "true", "--collision.mingap-factor", "0",
              "--time-to-teleport", "-1"])
    ls.route.add("merge", ["ramp", "acc", "hw_out"])
    ls.route.add("traffic", ["hw_in", "acc", "hw_out"])
    ls.vehicletype.copy("DEFAULT_VEHTYPE", "car")
    ls.vehicletype.setMinGap("car", 0.0)
    ls.vehicletype.setSpeedDeviation("car", 0.0)
    ls.vehicletype.setMaxSpeed("car", 40.0)
    ls.vehicletype.setDecel("car", 5.0)
    ls.vehicletype.setEmergencyDecel("car", 5.0)
    # x of each lane's start, relative to the goal line (200 m along acc_0)
    length = {l: ls.lane.getLength(l) for l in ("ramp_0", "acc_0", "hw_in_0", "acc_1", "hw_out_0")}
    x0 = {"ramp_0": -200.0 - length["ramp_0"], "acc_0": -200.0, "hw_in_0": -200.0 - length["hw_in_0"],
          "acc_1": -200.0, "hw_out_0": -200.0 + length["acc_1"]}
    names = ["ego", "traffic_0", "traffic_1"]
    ids = [""] * 3
    steps = 0
    sink = 0.0
    t0 = time.perf_counter()
    for e in range(EPISODES):
        for vid in ids:
            if vid:
                ls.vehicle.remove(vid)
        ls.simulationStep()
        xs = (-125.0, -130.0, -105.0)
        for i in range(3):
            ids[i] = f"b{e}.{i}"
            ls.vehicle.add(ids[i], "merge" if i == 0 else "traffic", "car", "now", "first", "base", "0")
            lane = "acc_0" if i == 0 else "acc_1"  # the goal lane and the one beside it
            ls.vehicle.moveTo(ids[i], lane, xs[i] - x0[lane])
            ls.vehicle.setSpeedMode(ids[i], 0)
            ls.vehicle.setLaneChangeMode(ids[i], 0)
            ls.vehicle.setPreviousSpeed(ids[i], 25.0)
        agents = list(names)
        for s in range(STEPS):
            actions = {a: 0.0 for a in agents}
            for i in range(3):
                v = 25.0 + actions[names[i]] * 0.1
                ls.vehicle.setSpeed(ids[i], v)
            if s == STEPS - 1:
                ls.vehicle.changeLane(ids[0], 1, 0.1)
            ls.simulationStep()
            lanes = [ls.vehicle.getLaneID(v) for v in ids]
            pos = [ls.vehicle.getLanePosition(v) for v in ids]
            speed = [ls.vehicle.getSpeed(v) for v in ids]
            steps += 1
            if bare:
                sink += pos[0] + speed[2] + len(lanes[1])
                continue
            # the Parallel env's outputs, as a Python env computes them
            x = [pos[i] + x0.get(lanes[i], -200.0) for i in range(3)]
            gap_r = x[0] - 5.0 - x[1]
            gap_f = x[2] - 5.0 - x[0]
            obs = {
                "ego": np.clip(np.array([gap_f / 30.0, (speed[0] - speed[2]) / 10.0, gap_r / 30.0,
                                         (speed[1] - speed[0]) / 10.0, -x[0] / 150.0,
                                         speed[0] / 40.0], dtype=np.float32), -1.0, 1.0),
                "traffic_0": np.clip(np.array([(x[2] - 5.0 - x[1]) / 30.0,
                                               (speed[1] - speed[2]) / 10.0, gap_r / 30.0,
                                               -x[0] / 150.0, speed[1] / 40.0],
                                              dtype=np.float32), -1.0, 1.0),
                "traffic_1": np.clip(np.array([1.0, 0.0, gap_f / 30.0, -x[0] / 150.0,
                                               speed[2] / 40.0], dtype=np.float32), -1.0, 1.0),
            }
            done = x[0] >= 0.0
            rewards = {a: -abs(actions[a]) + (1000.0 if done and a == "ego" else 0.0) for a in agents}
            terms = {a: done for a in agents}
            truncs = {a: False for a in agents}
            infos = {a: {"outcome": "success" if done else "running", "x": x[i], "speed": speed[i]}
                     for i, a in enumerate(agents)}
            sink += obs["ego"][0] + rewards["ego"]
            if done:
                agents = []
    dt = time.perf_counter() - t0
    ls.close()
    return {"steps_per_s": steps / dt, "sink": float(sink)}


def part_gym(total_steps: int, seed: int = 1) -> dict:
    import rampmerge
    env = rampmerge.gym_env(config=CONFIG, seed=seed)
    env.reset()
    t0 = time.perf_counter()
    for _ in range(total_steps):
        obs, r, te, tr, info = env.step(0.0)
        if te or tr:
            env.reset()
    dt = time.perf_counter() - t0
    env.close()
    return {"steps_per_s": total_steps / dt}


def cpu_s(pid: int) -> float:
    """CPU time (user + system, s) a process has used so far, from /proc/PID/stat."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def machine_busy_s() -> float:
    """CPU time (s) all processes of the machine have used, from /proc/stat (all but idle and
    iowait)."""
    with open("/proc/stat") as f:
        t = [int(v) for v in f.readline().split()[1:]]
    return (sum(t[:8]) - t[3] - t[4]) / os.sysconf("SC_CLK_TCK")


def part_vector(n: int, total_steps: int, worker: bool) -> dict:
    import numpy as np
    import rampmerge
    venv = rampmerge.vector_env(n, config=CONFIG, seed=1, worker=True if worker else None)
    venv.reset()
    a = np.zeros(n)
    rounds = total_steps // n
    pids = [p for p in venv.worker_pids if p is not None]
    w0 = [cpu_s(p) for p in pids]
    m0 = machine_busy_s()
    c0 = time.process_time()
    t0 = time.perf_counter()
    for _ in range(rounds):
        venv.step(a)
    dt = time.perf_counter() - t0
    parent = time.process_time() - c0
    machine_busy = machine_busy_s() - m0
    workers = [cpu_s(p) - w for p, w in zip(pids, w0)]
    venv.close()
    ours = parent + sum(workers)
    return {"steps_per_s": rounds * n / dt, "round_us": dt / rounds * 1e6,
            "parent_cpu_us": parent / rounds * 1e6,
            "worker_cpu_us": sum(workers) / max(1, len(workers)) / rounds * 1e6,
            "cpu_busy": ours / dt, "others_busy": max(0.0, machine_busy - ours) / dt}


def run_pair(*args: str) -> dict:
    """The same part in two processes at once (seeds 1 and 2): the sum of their steps/s. Two
    environments that never talk to each other: no vector environment can beat this pair."""
    procs = [subprocess.Popen([sys.executable, __file__, "--part", *args, str(seed)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for seed in (1, 2)]
    total = 0.0
    for p in procs:
        out, err = p.communicate()
        if p.returncode != 0:
            sys.exit(f"run_bench: part {' '.join(args)} failed:\n{err}")
        total += json.loads(out.strip().splitlines()[-1])["steps_per_s"]
    return {"steps_per_s": total}


def run_part(*args: str) -> dict:
    r = subprocess.run([sys.executable, __file__, "--part", *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"run_bench: part {' '.join(args)} failed:\n{r.stderr}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def cpp_bridge(path: str) -> float:
    candidates = [path] if path else [str(SOURCE / b / "bench" / "bridge" / "bench_bridge")
                                      for b in ("build-py", "build")]
    for c in candidates:
        if c and os.path.isfile(c):
            out = subprocess.run([c], capture_output=True, text=True, check=True).stdout
            line = [l for l in out.splitlines() if l.startswith("RESULT")][-1]
            kv = dict(w.split("=", 1) for w in line.split()[1:])
            return float(kv["bridged_steps_per_s"])
    return float("nan")


def machine() -> str:
    model = "unknown CPU"
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    except OSError:
        pass
    load = os.getloadavg()
    try:  # with autogroups, each session shares the CPUs equally whatever its nice values
        with open("/proc/sys/kernel/sched_autogroup_enabled") as f:
            groups = ", scheduler autogroups " + ("on" if f.read().strip() == "1" else "off")
    except OSError:
        groups = ""
    return (f"{model}, {os.cpu_count()} cores, Python {sys.version.split()[0]}, "
            f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at start{groups}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--part", nargs="+", help=argparse.SUPPRESS)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--vector-steps", type=int, default=20000)
    ap.add_argument("--bench-bridge", default="", help="path of bench_bridge (C++ reference)")
    a = ap.parse_args()
    if a.part:
        kind = a.part[0]
        if kind == "ours":
            res = part_ours()
        elif kind == "libsumo":
            res = part_libsumo(bare=False)
        elif kind == "bare":
            res = part_libsumo(bare=True)
        elif kind == "gym":
            res = part_gym(int(a.part[1]), int(a.part[2]) if len(a.part) > 2 else 1)
        elif kind == "vector":
            res = part_vector(int(a.part[1]), int(a.part[2]), a.part[3:] == ["worker"])
        else:
            sys.exit(f"unknown part {kind}")
        print(json.dumps(res))
        return 0

    print(f"python_env: three-vehicle scene, {EPISODES} episodes x {STEPS} steps per repeat, "
          f"{a.repeats} repeats")
    print(f"machine: {machine()}")
    ours, loop, bare = [], [], []
    for rep in range(a.repeats):
        ours.append(run_part("ours")["steps_per_s"])
        loop.append(run_part("libsumo")["steps_per_s"])
        bare.append(run_part("bare")["steps_per_s"])
        print(f"  repeat {rep}: parallel_env {ours[-1]:.0f} steps/s, libsumo loop {loop[-1]:.0f} "
              f"steps/s (bare calls {bare[-1]:.0f})")
    o, l, b = statistics.median(ours), statistics.median(loop), statistics.median(bare)
    cpp = cpp_bridge(a.bench_bridge)
    print(f"median: parallel_env {o:.0f} steps/s, libsumo loop {l:.0f} steps/s, ratio {o / l:.2f} "
          f"(target >= 3); bare libsumo calls alone {b:.0f} steps/s ({o / b:.2f}x)")
    print(f"C++ bridge (bench_bridge): {cpp:.0f} steps/s; parallel_env reaches {o / cpp:.3f} of it")

    n = a.vector_steps
    gym, v1, v2, w1, w2, pair = [], [], [], [], [], []
    load0 = os.getloadavg()[0]
    for rep in range(a.repeats):
        gym.append(run_part("gym", str(n)))
        v1.append(run_part("vector", "1", str(n)))
        v2.append(run_part("vector", "2", str(n)))
        w1.append(run_part("vector", "1", str(n), "worker"))
        w2.append(run_part("vector", "2", str(n), "worker"))
        pair.append(run_pair("gym", str(n // 2)))
        print(f"  vector repeat {rep} (load {os.getloadavg()[0]:.2f}): gym_env "
              f"{gym[-1]['steps_per_s']:.0f}, vector_env(1) {v1[-1]['steps_per_s']:.0f}, "
              f"vector_env(2) {v2[-1]['steps_per_s']:.0f} steps/s; every env in a worker: "
              f"vector_env(1) {w1[-1]['steps_per_s']:.0f}, vector_env(2) "
              f"{w2[-1]['steps_per_s']:.0f}; two independent gym_envs at once "
              f"{pair[-1]['steps_per_s']:.0f}")

    def med(rows, key="steps_per_s"):
        return statistics.median(r[key] for r in rows)

    g, m1, m2, mw1, mw2, mp = med(gym), med(v1), med(v2), med(w1), med(w2), med(pair)
    ceiling = statistics.median(p["steps_per_s"] / r["steps_per_s"] for p, r in zip(pair, gym))
    # the machine's speed drifts between repeats: ratios of runs next to each other are steadier
    v21 = statistics.median(b["steps_per_s"] / a["steps_per_s"] for a, b in zip(v1, v2))
    print(f"median: vector_env(2) {m2:.0f} steps/s = {m2 / m1:.2f}x vector_env(1) "
          f"(median of the per-repeat ratios {v21:.2f}; target >= 1.6), {m2 / g:.2f}x one in-process gym_env ({g:.0f} steps/s), "
          f"{m2 / mw1:.2f}x vector_env(1) in a worker ({mw1:.0f})")
    print(f"  the machine's ceiling now: two independent gym_envs in two processes (no hand-off "
          f"at all) reach {mp:.0f} steps/s, {ceiling:.2f}x one (median of the per-repeat ratios)")
    print(f"  every env in a worker: vector_env(2) {mw2:.0f} steps/s = {mw2 / mw1:.2f}x "
          f"vector_env(1) (three processes on {len(os.sched_getaffinity(0))} cores: no spinning)")

    def rounds(name, rows):
        return (f"{name} {med(rows, 'round_us'):.1f} us wall, parent CPU "
                f"{med(rows, 'parent_cpu_us'):.1f} us, worker CPU {med(rows, 'worker_cpu_us'):.1f} "
                f"us each, {med(rows, 'cpu_busy'):.2f} cores busy")

    print(f"  per round (n env steps): gym_env step {1e6 / g:.1f} us in process; "
          f"{rounds('vector_env(1)', v1)}; {rounds('vector_env(2)', v2)}; "
          f"{rounds('in workers vector_env(1)', w1)}; {rounds('vector_env(2)', w2)}; "
          f"other processes kept {med(v2, 'others_busy'):.2f} of the {os.cpu_count()} cores busy "
          f"meanwhile; load average {load0:.2f} before the vector runs")
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"RESULT name=python_env ratio={o / l:.2f} ours_steps_per_s={o:.0f} "
          f"libsumo_loop_steps_per_s={l:.0f} vs_cpp={o / cpp:.3f} vector2_vs_vector1={v21:.2f} "
          f"vector2_vs_gym={m2 / g:.2f} vector2_vs_worker1={m2 / mw1:.2f} "
          f"workers2_vs_workers1={mw2 / mw1:.2f} pair_vs_gym={ceiling:.2f} bare_libsumo_steps_per_s={b:.0f} "
          f"load={os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
