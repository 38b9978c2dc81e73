"""The examples run with a tiny budget and print what they promise."""
import os
import re
import subprocess
import sys
from pathlib import Path

import rampmerge

from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples" / "python"


def run(script, *args):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(rampmerge.__file__).resolve().parents[1])  # this package
    r = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True,
                       text=True, cwd=SOURCE_DIR, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_random_agents():
    out = run("random_agents.py", "--episodes", "3")
    assert len(re.findall(r"^episode \d+: (success|collision|traffic_collision|stall) after \d+ "
                          r"steps", out, re.M)) == 3, out
    m = re.search(r"^outcomes: success=(\d+) collision=(\d+) traffic_collision=(\d+) stall=(\d+)$",
                  out, re.M)
    assert m and sum(map(int, m.groups())) == 3, out


def test_reinforce_ego():
    out = run("reinforce_ego.py", "--episodes", "20", "--log-every", "10")
    assert len(re.findall(r"^episode (10|20): mean return", out, re.M)) == 2, out
    m = re.search(r"^final: episodes=20 mean_return=(-?[\d.]+) success_rate=([\d.]+) "
                  r"collision_rate=([\d.]+)$", out, re.M)
    assert m, out
    assert 0.0 <= float(m.group(2)) + float(m.group(3)) <= 1.0
