"""PettingZoo's Parallel API contract, written from its documented rules, on the real SUMO."""
import numpy as np
import pytest

import rampmerge
from conftest import THREE_VEHICLE

REACTIVE_KEYS = {"ego", "traffic_0", "traffic_1"}


def run_episode(env, seed=None, action=0.0, options=None):
    """Every step's (obs, rewards, terminations, truncations, infos) of one episode."""
    obs, infos = env.reset(seed=seed, options=options)
    steps = [(obs, infos)]
    while env.agents:
        steps.append(env.step({a: action for a in env.agents}))
    return steps


def test_attributes_and_spaces_are_the_same_objects(penv):
    assert penv.possible_agents == ["ego"]  # mixed traffic: only the ego is controlled
    assert penv.metadata["render_modes"] == ["ansi", "human"]
    assert penv.unwrapped is penv
    for a in penv.possible_agents:
        assert penv.observation_space(a) is penv.observation_space(a)
        assert penv.action_space(a) is penv.action_space(a)
    assert penv.observation_space("ego").shape == (6,)
    assert penv.observation_space("ego").dtype == np.float32
    space = penv.action_space("ego")
    assert space.shape == (1,)
    assert float(space.low[0]) == -5.0 and float(space.high[0]) == 4.0


def test_reactive_traffic_are_agents_with_their_own_spaces():
    env = rampmerge.parallel_env(config=THREE_VEHICLE, seed=3, traffic_policy="reactive")
    try:
        assert env.possible_agents == ["ego", "traffic_0", "traffic_1"]
        obs, infos = env.reset()
        assert set(obs) == REACTIVE_KEYS == set(infos) == set(env.agents)
        assert env.observation_space("traffic_0").shape == (5,)
        for a, o in obs.items():
            assert env.observation_space(a).contains(o), (a, o)
        out = env.step({a: 0.5 for a in env.agents})
        for d in out:
            assert set(d) == REACTIVE_KEYS
        assert all(isinstance(r, float) for r in out[1].values())
    finally:
        env.close()


def test_return_types_keys_and_observations_inside_spaces(penv):
    steps = run_episode(penv, seed=11)
    obs, infos = steps[0]
    assert isinstance(obs, dict) and isinstance(infos, dict)
    assert set(obs) == set(infos) == {"ego"}
    for obs, rewards, terms, truncs, infos in steps[1:]:
        assert set(obs) == set(rewards) == set(terms) == set(truncs) == set(infos) == {"ego"}
        o = obs["ego"]
        assert isinstance(o, np.ndarray) and o.dtype == np.float32 and o.shape == (6,)
        assert penv.observation_space("ego").contains(o)
        assert isinstance(rewards["ego"], float)
        assert isinstance(terms["ego"], bool) and isinstance(truncs["ego"], bool)
        assert set(infos["ego"]) >= {"outcome", "x", "speed", "fault"}
    last = steps[-1]
    assert last[2]["ego"] or last[3]["ego"]
    assert penv.agents == []


def test_agents_are_removed_once_done_and_outcome_matches(penv):
    obs, infos = penv.reset(seed=5)
    assert penv.agents == ["ego"]
    while penv.agents:
        _, rewards, terms, truncs, infos = penv.step({"ego": 4.0})
        done = terms["ego"] or truncs["ego"]
        assert (penv.agents == []) == done
    outcome = infos["ego"]["outcome"]
    assert outcome in ("success", "collision", "traffic_collision", "stall")
    assert terms["ego"] == (outcome != "stall") and truncs["ego"] == (outcome == "stall")
    if outcome == "success":
        assert infos["ego"]["x"] >= 0.0


def test_a_stall_is_a_truncation():
    env = rampmerge.parallel_env(config=THREE_VEHICLE, seed=2, traffic_policy="constant",
                                 max_steps=5)
    try:
        steps = run_episode(env, action=-5.0, options={"ramp_length": 150.0})
        _, _, terms, truncs, infos = steps[-1]
        assert len(steps) - 1 == 5
        assert truncs == {"ego": True} and terms == {"ego": False}
        assert infos["ego"]["outcome"] == "stall"
    finally:
        env.close()


def test_reset_with_a_seed_gives_identical_episodes(penv):
    a = run_episode(penv, seed=21, action=1.0)
    run_episode(penv, seed=22, action=1.0)
    b = run_episode(penv, seed=21, action=1.0)
    assert len(a) == len(b)
    for (sa, sb) in zip(a[1:], b[1:]):
        np.testing.assert_array_equal(sa[0]["ego"], sb[0]["ego"])
        assert sa[1:] == sb[1:] or all(x == y for x, y in zip(sa[1:], sb[1:]))
        assert sa[4]["ego"]["x"] == sb[4]["ego"]["x"]
    # without a seed the episodes go on: episode 1 of seed 21 differs from episode 0
    c = run_episode(penv, action=1.0)
    assert c[0][1]["ego"]["x"] != a[0][1]["ego"]["x"]


def test_step_after_the_end_is_refused(penv):
    run_episode(penv, seed=4)
    with pytest.raises(RuntimeError, match="after the episode ended"):
        penv.step({"ego": 0.0})


def test_options_pin_the_scenario(penv):
    obs, infos = penv.reset(seed=1, options={"ramp_length": 80.0, "differential": 5.0,
                                             "gap": 20.0, "policy": "constant"})
    sc = penv.scenario()
    assert sc["ramp_length"] == 80.0 and sc["differential"] == 5.0 and sc["gap"] == 20.0
    assert {v["policy"] for v in sc["vehicles"] if v["role"] == "traffic"} == {"constant"}
    assert infos["ego"]["x"] == -80.0
    penv.reset(options={"ramp_length": 30.0, "differential": 0.0, "gap": 10.0,
                        "policy": "constant", "standard_test": True})
    sc = penv.scenario()
    assert [v["speed"] for v in sc["vehicles"]] == [25.0, 25.0, 25.0]  # the test's speed


def test_state_render_and_close():
    env = rampmerge.parallel_env(config=THREE_VEHICLE, seed=1, traffic_policy="constant",
                                 render_mode="ansi")
    env.reset()
    s = env.state()
    assert s.shape == (3, 6) and list(s[:, 0]) == [0, 1, 2]
    assert s[0, 1] == 0 and s[0, 2] == 0  # the ego, on the ramp
    text = env.render()
    assert text.startswith("step 0 running") and "ego ramp" in text
    env.close()
    env.close()  # idempotent
    with pytest.raises(RuntimeError, match="closed"):
        env.reset()


def test_subclasses_and_wrappers_can_set_attributes():
    class Mine(rampmerge.ParallelEnv):
        def step(self, actions):
            self.calls = getattr(self, "calls", 0) + 1
            return super().step(actions)

    env = Mine(config=THREE_VEHICLE, seed=1, traffic_policy="constant")
    try:
        env.custom = "set by a wrapper"
        env.reset()
        env.step({"ego": 0.0})
        assert env.calls == 1 and env.custom == "set by a wrapper"
    finally:
        env.close()
