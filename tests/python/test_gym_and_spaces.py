"""Gymnasium's Env contract (from its env checker's documented rules) and the spaces, both with
and without gymnasium."""
import copy
import sys
import types

import numpy as np
import pytest

import rampmerge
from rampmerge import spaces
from conftest import THREE_VEHICLE


@pytest.fixture
def genv():
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=5)
    yield env
    env.close()


def test_reset_and_step_return_the_documented_types(genv):
    obs, info = genv.reset(seed=123)
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float32 and obs.shape == (6,)
    assert obs in genv.observation_space and isinstance(info, dict)
    obs, reward, terminated, truncated, info = genv.step(genv.action_space.sample())
    assert obs in genv.observation_space
    assert isinstance(reward, float)
    assert type(terminated) is bool and type(truncated) is bool
    assert {"outcome", "x", "speed", "fault"} <= set(info)
    assert genv.render_mode is None and genv.render() is None
    assert genv.unwrapped is genv and genv.spec is None


def test_reset_seeding_and_np_random(genv):
    obs1, _ = genv.reset(seed=123)
    rng = copy.deepcopy(genv.np_random)
    obs2, _ = genv.reset(seed=123)
    np.testing.assert_array_equal(obs1, obs2)
    assert genv.np_random.bit_generator.state == rng.bit_generator.state
    genv.reset(seed=None)  # does not reseed
    assert genv.np_random.bit_generator.state == rng.bit_generator.state
    genv.reset(seed=456)
    assert genv.np_random.bit_generator.state != rng.bit_generator.state
    # the same seed and actions give the same episode
    def episode(seed):
        genv.reset(seed=seed)
        xs, done = [], False
        while not done:
            _, r, te, tr, info = genv.step(np.array([2.0], np.float32))
            xs.append((info["x"], r))
            done = te or tr
        return xs
    assert episode(9) == episode(9)
    with pytest.raises(RuntimeError, match="after the episode ended"):
        genv.step(np.zeros(1, np.float32))


def test_reset_accepts_options_and_keyword_only_seed(genv):
    obs, info = genv.reset(seed=1, options={"ramp_length": 50.0})
    assert info["x"] == -50.0
    with pytest.raises(TypeError):
        genv.reset(1)  # seed is keyword-only, as in gymnasium.Env.reset


def test_a_subclass_works():
    class Rewarded(rampmerge.GymEnv):
        def step(self, action):
            obs, r, te, tr, info = super().step(action)
            return obs, r / 1000.0, te, tr, info

    env = Rewarded(config=THREE_VEHICLE, seed=2)
    try:
        env.reset()
        env.extra = 1
        _, r, *_ = env.step([0.0])
        assert r == 0.0 and env.extra == 1
    finally:
        env.close()


def test_reactive_traffic_needs_a_network():
    with pytest.raises(rampmerge.ConfigError, match="traffic_checkpoint"):
        rampmerge.gym_env(config=THREE_VEHICLE, traffic_policy="reactive")


def test_reactive_traffic_from_a_checkpoint(checkpoint):
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=4, traffic_policy="reactive",
                            traffic_checkpoint=checkpoint)
    try:
        env.reset()
        _, _, _, _, info = env.step([0.0])
        assert info["outcome"] in ("running", "success", "collision")
        assert {v["policy"] for v in env.scenario()["vehicles"][1:]} == {"reactive"}
    finally:
        env.close()


def test_our_box_without_gymnasium(monkeypatch):
    monkeypatch.setitem(sys.modules, "gymnasium", None)  # import gymnasium now fails
    monkeypatch.setitem(sys.modules, "gymnasium.spaces", None)
    b = spaces.box(-5.0, 4.0, (1,))
    assert type(b) is spaces.Box
    assert b.shape == (1,) and b.dtype == np.float32
    assert float(b.low[0]) == -5.0 and float(b.high[0]) == 4.0
    b.seed(3)
    s1 = [b.sample() for _ in range(50)]
    b.seed(3)
    s2 = [b.sample() for _ in range(50)]
    np.testing.assert_array_equal(s1, s2)
    assert all(b.contains(s) and s.dtype == np.float32 for s in s1)
    assert not b.contains(np.array([4.5], np.float32))
    assert not b.contains(np.zeros(2, np.float32))
    assert np.array([0.0], np.float32) in b
    env = rampmerge.parallel_env(config=THREE_VEHICLE, traffic_policy="constant")
    try:
        assert type(env.observation_space("ego")) is spaces.Box
    finally:
        env.close()


def test_gymnasium_boxes_when_gymnasium_is_importable(monkeypatch):
    # a stand-in gymnasium (the real one is not a Debian package): spaces come from it
    made = []

    class FakeBox:
        def __init__(self, low, high, shape=None, dtype=np.float32):
            self.low, self.high, self.shape, self.dtype = low, high, shape, np.dtype(dtype)
            made.append(self)

    fake = types.ModuleType("gymnasium")
    fake.spaces = types.ModuleType("gymnasium.spaces")
    fake.spaces.Box = FakeBox
    monkeypatch.setitem(sys.modules, "gymnasium", fake)
    monkeypatch.setitem(sys.modules, "gymnasium.spaces", fake.spaces)
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=1)
    try:
        assert isinstance(env.observation_space, FakeBox)
        assert isinstance(env.action_space, FakeBox)
        assert env.observation_space.shape == (6,) and env.action_space.shape == (1,)
        assert len(made) == 2
    finally:
        env.close()


def test_the_previous_action_widens_the_observation_space():
    # observation.include_previous_action (the paper's Future Work): the ego's state ends in its
    # applied acceleration of the last step, scaled from [-5, 4] onto [-1, 1] (0 after reset)
    prev = {"observation.include_previous_action": "merge"}
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=5, traffic_policy="constant", overrides=prev)
    try:
        assert env.observation_space.shape == (7,)
        obs, _ = env.reset(seed=1)
        assert obs.shape == (7,) and obs in env.observation_space
        assert obs[6] == pytest.approx(1.0 / 9.0, abs=1e-6)
        obs, *_ = env.step(np.array([9.0], np.float32))  # clipped to +4
        assert obs[6] == pytest.approx(1.0, abs=1e-6)
        obs, *_ = env.step(np.array([-2.0], np.float32))
        assert obs[6] == pytest.approx(-1.0 / 3.0, abs=1e-6)
    finally:
        env.close()
    # the parallel API and a worker process report the same sizes
    for worker in (False, True):
        penv = rampmerge.parallel_env(config=THREE_VEHICLE, traffic_policy="constant",
                                      overrides={"observation.include_previous_action": "both"},
                                      worker=worker)
        try:
            assert penv.observation_space("ego").shape == (7,)
            obs, _ = penv.reset(seed=2)
            assert obs["ego"].shape == (7,)
        finally:
            penv.close()
    plain = rampmerge.gym_env(config=THREE_VEHICLE, seed=5)
    try:
        assert plain.observation_space.shape == (6,)
    finally:
        plain.close()


def test_sumo_traffic_is_driven_by_sumo_and_no_agent():
    """traffic_policy='sumo' (issue 18 item 6): SUMO's own drivers, so no traffic agent, and an
    episode runs to its end; an unknown name is refused, listing sumo among the choices."""
    env = rampmerge.parallel_env(config=THREE_VEHICLE, seed=2, traffic_policy="sumo")
    try:
        assert env.possible_agents == ["ego"]
        env.reset(seed=4)
        traffic = [v for v in env.scenario()["vehicles"] if v["role"] == "traffic"]
        assert len(traffic) == 2 and all(v["policy"] == "sumo" for v in traffic)
        steps = 0
        while env.agents and steps < 400:
            env.step({"ego": np.array([0.0], dtype=np.float32)})
            steps += 1
        assert not env.agents and 0 < steps < 400
    finally:
        env.close()
    with pytest.raises(ValueError, match="reactive, sumo, mixed"):
        rampmerge.parallel_env(config=THREE_VEHICLE, seed=2, traffic_policy="krauss")


def _ego_run(overrides, actions):
    """The ego's observations and speeds over a constant-traffic episode (seeds 5 and 3)."""
    env = rampmerge.gym_env(config=THREE_VEHICLE, seed=5, traffic_policy="constant",
                            overrides=overrides)
    try:
        obs, info = env.reset(seed=3)
        seen, speeds = [obs], [info["speed"]]
        for a in actions:
            obs, _, _, _, info = env.step(np.array([a], np.float32))
            seen.append(obs)
            speeds.append(info["speed"])
        return np.array(seen), np.array(speeds)
    finally:
        env.close()


def test_sensor_noise_and_ego_limits_run_through_the_binding():
    """observation.noise_* and sampling.ego_a_*_mps2 (the paper's Future Work) reach the Python
    env: the noise moves the observed gaps but not SUMO's vehicles, the same seed gives the same
    noise, and the drawn limits clip the ego's commands in SUMO."""
    actions = [0.0, 0.0, 0.0]
    clean, v_clean = _ego_run({}, actions)
    noisy, v_noisy = _ego_run({"observation.noise_gap_m": 1.0}, actions)
    again, _ = _ego_run({"observation.noise_gap_m": 1.0}, actions)
    np.testing.assert_array_equal(noisy, again)
    np.testing.assert_array_equal(v_noisy, v_clean)
    moved = np.abs(noisy - clean) > 1e-6
    # the gap to the rear vehicle is noisy, its closing speed (a speed) is not
    assert moved[:, 0].all() and not moved[:, 1].any()
    limits = {"sampling.ego_a_min_mps2": [-3.0, -3.0], "sampling.ego_a_max_mps2": [2.0, 2.0]}
    _, full = _ego_run({}, [9.0, -9.0])
    _, weak = _ego_run(limits, [9.0, -9.0])
    np.testing.assert_allclose(np.diff(full), [0.4, -0.5], atol=1e-6)  # dt 0.1 s x [-5, 4]
    np.testing.assert_allclose(np.diff(weak), [0.2, -0.3], atol=1e-6)  # x [-3, 2]
