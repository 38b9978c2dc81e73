"""Shared fixtures of the Python package's tests (run by ctest -L python, see CMakeLists.txt).

Every test drives the real SUMO through the package; references come from the rampmerge command
of the same build (RAMPMERGE_BIN, else the binary beside build/python).
"""
import json
import os
import subprocess
from pathlib import Path

import pytest

import rampmerge

SOURCE_DIR = Path(rampmerge._core.source_dir)
THREE_VEHICLE = SOURCE_DIR / "configs" / "three_vehicle.toml"


def rampmerge_bin() -> str:
    b = os.environ.get("RAMPMERGE_BIN")
    if b:
        return b
    return str(Path(rampmerge.__file__).resolve().parents[2] / "rampmerge")


def run_rampmerge(*args: str, cwd=None) -> subprocess.CompletedProcess:
    """Runs the rampmerge command; fails the test with its stderr if it fails."""
    r = subprocess.run([rampmerge_bin(), *map(str, args)], capture_output=True, text=True,
                       cwd=cwd, timeout=300)
    assert r.returncode == 0, f"rampmerge {' '.join(map(str, args))} failed:\n{r.stderr}"
    return r


def read_capture(path: Path):
    """A capture file's header and step lines (JSON lines)."""
    lines = [json.loads(l) for l in path.read_text().splitlines() if l.strip()]
    header = lines[0]
    steps = [l for l in lines if "step" in l and "vehicles" in l]
    return header, steps


@pytest.fixture(scope="session")
def small_config(tmp_path_factory) -> Path:
    """A three-vehicle config with a 2 x 2 x 2 test grid and 2 random episodes per cell."""
    p = tmp_path_factory.mktemp("config") / "small.toml"
    p.write_text(
        'seed = 7\n[scene]\nkind = "three_vehicle"\n'
        f'network = "{SOURCE_DIR / "sumo_networks" / "taper"}"\n'
        "[test]\ngaps_m = [5.0, 25.0]\nramp_lengths_m = [30.0, 100.0]\n"
        "differentials_m = [-10.0, 5.0]\nrandom_episodes = 2\n"
        "[train]\nprogress_interval_s = 0.0\neval_grid_fraction = 0.0\nfinalists = 0\n"
        "keep_checkpoints = 0\n")
    return p


@pytest.fixture(scope="session")
def checkpoint(tmp_path_factory, small_config) -> Path:
    """A checkpoint of a short training run (200 episodes) of the small config."""
    out = tmp_path_factory.mktemp("train") / "run"
    run_rampmerge("train", "--config", small_config, "--out", out, "--episodes", "200",
                  "--checkpoint-every", "200")
    ckpt = out / "checkpoints" / "ckpt_0000000200.ckpt"
    assert ckpt.is_file(), list(out.rglob("*"))
    return ckpt


@pytest.fixture
def penv():
    """A three-vehicle parallel env with mixed traffic, closed after the test."""
    env = rampmerge.parallel_env(config=THREE_VEHICLE, seed=7, traffic_policy="mixed")
    yield env
    env.close()
