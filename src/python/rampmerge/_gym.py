"""rampmerge.gym_env: the ego alone as a Gymnasium environment."""
from __future__ import annotations

import importlib
from typing import Any, Optional

import numpy as np

from . import _common, spaces


def _gymnasium():
    try:
        return importlib.import_module("gymnasium")
    except ImportError:
        return None


def _base():
    """gymnasium.Env when gymnasium is importable (its wrappers insist on one), else object."""
    g = _gymnasium()
    return g.Env if g is not None else object


class GymEnv(_base()):
    """The on-ramp merge for the ego alone, following the Gymnasium Env API.

    Traffic follows its policies: constant and random, and reactive traffic with the traffic
    network of ``traffic_checkpoint``. In the full scene the front merge vehicle follows
    ``front_merge_policy`` (constant, accel, brake, random, or checkpoint:PATH for a merge
    network). Observation: the ego's Table-1 state vector scaled onto [-1, 1] (float32); action:
    its acceleration in m/s^2 (shape (1,), clipped); reward in paper units. Success and collisions
    terminate, a stall truncates.

    Seeding: reset(seed=s) makes episode 0 of ``rampmerge simulate --seed s`` and reseeds
    ``np_random``; later resets without a seed continue that sequence. Without any seed the
    sequence starts from the constructor's seed (else the config's), so runs are reproducible.
    """

    metadata = {"render_modes": ["ansi", "human"], "render_fps": 10}

    def __init__(self, config: _common.PathLike = _common.DEFAULT_CONFIG, seed: Optional[int] = None,
                 traffic_policy: Any = "mixed", traffic_checkpoint: Optional[_common.PathLike] = None,
                 max_steps: Optional[int] = None, front_merge_policy: str = "constant",
                 render_mode: Optional[str] = None, overrides: Any = None,
                 worker: Optional[bool] = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: expected None, 'ansi' or 'human'")
        self.render_mode = render_mode
        self._kwargs = dict(config=_common.resolve_config(config),
                            overrides=_common.overrides_list(overrides),
                            seed=_common.check_seed(seed),
                            traffic_policies=_common.traffic_policies(traffic_policy),
                            max_steps=max_steps,
                            traffic_checkpoint=(None if traffic_checkpoint is None else
                                                _common.resolve_file(traffic_checkpoint,
                                                                     "traffic_checkpoint")),
                            ego_only=True, front_merge_policy=str(front_merge_policy))
        self._core, self.in_worker = _common.make_core(self, worker, **self._kwargs)
        self.observation_space = spaces.box(-1.0, 1.0, (self._core.observation_size("ego"),))
        self.action_space = spaces.box(self._core.action_low, self._core.action_high, (1,))
        self.spec = None
        self._seed = self._core.config_seed
        self._np_random = np.random.default_rng(self._seed)
        self._np_random_seed = self._seed
        self._closed = False

    @property
    def np_random(self) -> np.random.Generator:
        """A generator for the caller's own draws, reseeded by reset(seed=...)."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        self._np_random = value

    @property
    def np_random_seed(self) -> Optional[int]:
        return self._np_random_seed

    @property
    def unwrapped(self) -> "GymEnv":
        return self

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts an episode; returns (obs, info). ``options`` pins the scenario as in
        ParallelEnv.reset (ramp_length, differential, gap, policy, standard_test, episode_seed)."""
        self._check_open()
        seed = _common.check_seed(seed)
        if seed is not None:
            self._np_random = np.random.default_rng(seed)
            self._np_random_seed = seed
        obs, infos, _ = self._core.reset(seed, **_common.reset_pin(options))
        return obs["ego"], infos["ego"]

    def step(self, action: Any):
        """One 100 ms step; returns (obs, reward, terminated, truncated, info). Raises ValueError
        for a NaN or a wrong shape, RuntimeError after the episode ended."""
        self._check_open()
        out = self._core.step_ego(action)
        if self.render_mode == "human":
            self.render()
        return out

    def render(self):
        """render_mode 'ansi': the scene as text; 'human': printed; None: nothing."""
        if self.render_mode is None:
            return None
        self._check_open()
        text = self._core.render_text()
        if self.render_mode == "human":
            print(text, end="")
            return None
        return text

    def state(self) -> np.ndarray:
        """Every vehicle present (see ParallelEnv.state)."""
        self._check_open()
        return self._core.state()

    def scenario(self) -> dict:
        self._check_open()
        return self._core.scenario()

    def close(self) -> None:
        """Closes SUMO (and the worker process); idempotent."""
        if getattr(self, "_closed", True):
            return
        self._closed = True
        self._core.close()
        _common.release_sumo(self)

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("the environment is closed")

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __repr__(self) -> str:
        where = "worker process" if self.in_worker else "this process"
        return f"<rampmerge.GymEnv {self._core.scene}, SUMO in {where}>"
