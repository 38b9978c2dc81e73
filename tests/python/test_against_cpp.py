"""The Python environments against the C++ command line: same seed, same trajectory; the
standard test equals `rampmerge test`'s summary.json; load_policy equals the C++ network."""
import json
from pathlib import Path

import numpy as np
import pytest

import rampmerge
from conftest import THREE_VEHICLE, read_capture, run_rampmerge

EPISODES = 4


@pytest.fixture(scope="module")
def simulate_captures(tmp_path_factory):
    """`rampmerge simulate --seed 7` (constant ego, mixed traffic): every episode captured."""
    d = tmp_path_factory.mktemp("simulate")
    run_rampmerge("simulate", "--config", THREE_VEHICLE, "--seed", "7", "--episodes", EPISODES,
                  "--traffic-policy", "mixed", "--capture", d / "cap", "--no-fcd")
    caps = sorted((d / "cap").glob("*.capture"))
    assert len(caps) == EPISODES
    return [read_capture(c) for c in caps]


def xs_of(step_line):
    return {v[0]: v[1] for v in step_line["vehicles"]}


def test_parallel_env_follows_simulate_step_by_step(simulate_captures):
    env = rampmerge.parallel_env(config=THREE_VEHICLE, seed=7, traffic_policy="mixed")
    try:
        for header, steps in simulate_captures:
            obs, infos = env.reset()
            assert env.scenario()["episode_seed"] == header["seeds"]["episode"]
            assert infos["ego"]["x"] == pytest.approx(xs_of(steps[0])[0], abs=1e-9)
            k = 0
            while env.agents:
                obs, rewards, terms, truncs, infos = env.step({"ego": 0.0})
                k += 1
                st = env.state()
                want = xs_of(steps[k])
                assert sorted(want) == [int(s) for s in st[:, 0]]
                for slot, x in zip(st[:, 0], st[:, 3]):
                    assert abs(x - want[int(slot)]) <= 1e-9, (header["name"], k, slot)
            assert k == len(steps) - 1
    finally:
        env.close()


def test_gym_env_follows_simulate_from_a_reset_seed(simulate_captures):
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=3)  # reset(seed=7) re-bases it
    try:
        for i, (header, steps) in enumerate(simulate_captures):
            obs, info = env.reset(seed=7 if i == 0 else None)
            done, k = False, 0
            while not done:
                obs, reward, terminated, truncated, info = env.step(np.zeros(1, np.float32))
                k += 1
                done = terminated or truncated
                assert abs(info["x"] - xs_of(steps[k])[0]) <= 1e-9
            assert k == len(steps) - 1
    finally:
        env.close()


def test_standard_test_equals_the_command(small_config, checkpoint, tmp_path):
    run_rampmerge("test", "--config", small_config, "--ego", f"checkpoint:{checkpoint}",
                  "--out", tmp_path / "cli", "--jobs", "2")
    want = json.loads((tmp_path / "cli" / "summary.json").read_text())
    got = rampmerge.standard_test(config=small_config, ego=f"checkpoint:{checkpoint}", jobs=2,
                                  out=tmp_path / "py")
    # equal but for the build's git SHA, which differs when only one of the two was rebuilt
    assert got.pop("git_sha") and want.pop("git_sha")
    assert got == want
    assert got["grid"]["cells"] == 8 and got["collisions"] >= 0
    for f in ("collisions.csv", "tables.md", "bounds.csv"):
        assert (tmp_path / "py" / f).read_text() == (tmp_path / "cli" / f).read_text(), f
    # the Policy object is the same ego; jobs do not change results
    again = rampmerge.standard_test(config=small_config, ego=rampmerge.load_policy(checkpoint),
                                    jobs=1)
    again.pop("git_sha")
    assert again == want


def test_a_python_callable_ego_runs_the_standard_grid(small_config, tmp_path):
    run_rampmerge("test", "--config", small_config, "--ego", "brake", "--out", tmp_path / "cli")
    want = json.loads((tmp_path / "cli" / "summary.json").read_text())
    calls = []

    def always_brake(obs):
        calls.append(obs.shape)
        return -5.0

    with pytest.warns(UserWarning, match="callable"):
        got = rampmerge.standard_test(config=small_config, ego=always_brake, jobs=2)
    assert calls and calls[0] == (6,)
    assert got.pop("git_sha") and want.pop("git_sha")
    assert got["ego"] == "python:always_brake"
    # the same test but for the ego's name (also in the reason reactive traffic was skipped)
    want = json.loads(json.dumps(want).replace("brake", "python:always_brake"))
    assert got == want


def test_load_policy_acts_as_the_cpp_network(small_config, checkpoint, tmp_path):
    # the C++ side: every episode of the test, captured with the actions the network asked for
    run_rampmerge("test", "--config", small_config, "--ego", f"checkpoint:{checkpoint}",
                  "--out", tmp_path / "t", "--capture", tmp_path / "cap", "--capture-all",
                  "--no-fcd")
    caps = sorted((tmp_path / "cap").glob("*constant*.capture"))
    assert caps, list((tmp_path / "cap").iterdir())
    policy = rampmerge.load_policy(checkpoint, network="merge")
    assert policy.state_dim == 6
    env = rampmerge.parallel_env(config=small_config, traffic_policy="constant")
    compared = 0
    try:
        for cap in caps:
            header, steps = read_capture(cap)
            sc = header["scenario"]
            obs, _ = env.reset(options={"ramp_length": sc["ramp_length_m"],
                                        "differential": sc["differential_m"],
                                        "gap": sc["gap_m"], "policy": "constant",
                                        "standard_test": True})
            for k in range(1, len(steps)):
                a = policy.act(obs["ego"])
                wanted = {r[0]: r[1] for r in steps[k]["actions"]}[0]  # the ego's request
                assert abs(a - wanted) <= 1e-6, (cap.name, k, a, wanted)
                compared += 1
                obs, *_ = env.step({"ego": a})
                assert abs(env.state()[0, 3] - xs_of(steps[k])[0]) <= 1e-9
            assert not env.agents
    finally:
        env.close()
    assert compared > 20
    # act_batch is act, row by row
    batch = np.random.default_rng(0).uniform(-1, 1, (16, 6)).astype(np.float32)
    np.testing.assert_array_equal(policy.act_batch(batch), [policy.act(r) for r in batch])
    traffic = rampmerge.load_policy(checkpoint, network="traffic")
    assert traffic.state_dim == 5 and -5.0 <= traffic(np.zeros(5)) <= 4.0


def test_a_speed_axis_and_a_mix_run_through_the_standard_test_and_reset(small_config, tmp_path):
    """Issue 18 items 4-5: standard_test with test.speeds_mps and test.traffic_mixes equals the
    command, as a config file or as overrides; reset(options=) takes the speed and a mix."""
    keys = '[test]\nspeeds_mps = [20.0, 25.0]\ntraffic_mixes = ["constant+random"]\n'
    cfg = tmp_path / "speeds.toml"
    cfg.write_text(small_config.read_text().replace("[test]\n", keys, 1))
    run_rampmerge("test", "--config", cfg, "--ego", "ideal", "--out", tmp_path / "cli")
    want = json.loads((tmp_path / "cli" / "summary.json").read_text())
    got = rampmerge.standard_test(config=cfg, ego="ideal", jobs=2)
    assert got.pop("git_sha") and want.pop("git_sha")
    assert got == want
    assert want["grid"]["speeds_mps"] == [20.0, 25.0]
    assert set(want["per_speed"]) == {"20", "25"}
    assert want["per_policy"]["constant+random"]["episodes"] == 2 * 8 * 2
    assert want["ideal"]["mixes"]["constant+random"]["excess"] == 0
    over = rampmerge.standard_test(config=small_config, ego="ideal", jobs=1,
                                   overrides={"test.speeds_mps": [20.0, 25.0],
                                              "test.traffic_mixes": ["constant+random"]})
    assert over["per_speed"] == want["per_speed"] and over["totals"] == want["totals"]

    env = rampmerge.parallel_env(config=small_config)
    try:
        env.reset(options={"ramp_length": 30.0, "differential": 5.0, "gap": 25.0,
                           "mix": "constant+random", "speed": 20.0, "standard_test": True})
        vs = env.scenario()["vehicles"]
        assert [v["speed"] for v in vs] == [20.0, 20.0, 20.0]
        assert [v["policy"] for v in vs[1:]] == ["constant", "random"]  # R, then F
        env.reset(options={"ramp_length": 30.0, "differential": 5.0, "gap": 25.0,
                           "policy": "random", "standard_test": True})
        assert [v["speed"] for v in env.scenario()["vehicles"]] == [25.0] * 3
        with pytest.raises(ValueError, match="mix"):
            env.reset(options={"ramp_length": 30.0, "differential": 5.0, "gap": 25.0,
                               "mix": "constant+lazy", "standard_test": True})
        with pytest.raises(ValueError, match="standard_test"):
            env.reset(options={"speed": 20.0})
    finally:
        env.close()
