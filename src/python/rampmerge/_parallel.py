"""rampmerge.parallel_env: the merge scene as a PettingZoo Parallel environment."""
from __future__ import annotations

import importlib
from typing import Any, Dict, Optional

import numpy as np

from . import _common, spaces


def _base():
    """pettingzoo's ParallelEnv when pettingzoo is importable, so isinstance checks pass."""
    try:
        return importlib.import_module("pettingzoo.utils.env").ParallelEnv
    except ImportError:
        return object


class ParallelEnv(_base()):
    """The on-ramp merge with SUMO in the loop, following PettingZoo's Parallel API.

    Agents are the vehicles a caller controls: the merge vehicles (``ego``, and ``front_merge`` in
    the full scene) and reactive traffic (``traffic_<i>``, the i-th traffic vehicle of the episode)
    unless a ``traffic_checkpoint`` drives it. Constant and random traffic follow their policies
    inside the core, exactly as in ``rampmerge simulate``.

    Observations are the paper's Table-1 state vectors, scaled onto [-1, 1] (float32); actions are
    accelerations in m/s^2, clipped to the action bounds; rewards are in paper units. Success and
    collisions terminate every agent; a stall truncates them; a traffic vehicle that leaves the
    road terminates alone (info outcome "left").

    The first environment of a process runs its SUMO in this process; later ones run it in a
    worker process (libsumo runs one simulation per process). ``worker=True`` forces a worker,
    ``worker=False`` forbids one.
    """

    metadata = {"name": "rampmerge_merge_v0", "render_modes": ["ansi", "human"],
                "render_fps": 10, "is_parallelizable": True}

    def __init__(self, config: _common.PathLike = _common.DEFAULT_CONFIG, seed: Optional[int] = None,
                 traffic_policy: Any = None, max_steps: Optional[int] = None,
                 traffic_checkpoint: Optional[_common.PathLike] = None,
                 render_mode: Optional[str] = None, overrides: Any = None,
                 worker: Optional[bool] = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: expected None, 'ansi' or 'human'")
        self.render_mode = render_mode
        kwargs = dict(config=_common.resolve_config(config),
                      overrides=_common.overrides_list(overrides),
                      seed=_common.check_seed(seed),
                      traffic_policies=_common.traffic_policies(traffic_policy),
                      max_steps=max_steps,
                      traffic_checkpoint=(None if traffic_checkpoint is None else
                                          _common.resolve_file(traffic_checkpoint,
                                                               "traffic_checkpoint")))
        self._core, self.in_worker = _common.make_core(self, worker, **kwargs)
        self.possible_agents = list(self._core.possible_agents)
        self.agents: list = []
        low, high = self._core.action_low, self._core.action_high
        self._action_spaces: Dict[str, Any] = {}
        self._observation_spaces: Dict[str, Any] = {}
        self._sizes = {a: self._core.observation_size(a) for a in self.possible_agents}
        self._low, self._high = low, high
        self._closed = False

    # -- spaces: one object per agent, the same on every call --------------------------------
    def observation_space(self, agent: str):
        """The agent's observation space: Box(-1, 1, (n,), float32)."""
        space = self._observation_spaces.get(agent)
        if space is None:
            if agent not in self._sizes:
                raise ValueError(f"unknown agent {agent!r} (possible agents: "
                                 f"{', '.join(self.possible_agents[:4])}, ...)")
            space = self._observation_spaces[agent] = spaces.box(-1.0, 1.0, (self._sizes[agent],))
        return space

    def action_space(self, agent: str):
        """The agent's action space: Box(a_min, a_max, (1,), float32), in m/s^2."""
        space = self._action_spaces.get(agent)
        if space is None:
            if agent not in self._sizes:
                raise ValueError(f"unknown agent {agent!r}")
            space = self._action_spaces[agent] = spaces.box(self._low, self._high, (1,))
        return space

    @property
    def observation_spaces(self) -> Dict[str, Any]:
        return {a: self.observation_space(a) for a in self.possible_agents}

    @property
    def action_spaces(self) -> Dict[str, Any]:
        return {a: self.action_space(a) for a in self.possible_agents}

    @property
    def num_agents(self) -> int:
        return len(self.agents)

    @property
    def max_num_agents(self) -> int:
        return len(self.possible_agents)

    @property
    def unwrapped(self) -> "ParallelEnv":
        return self

    # -- the episode ------------------------------------------------------------------------------
    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts an episode; returns (observations, infos).

        Episode k after reset(seed=s) is episode k of ``rampmerge simulate --seed s``; without a
        seed the episodes continue from the last seed (at first the constructor's, else the
        config's). ``options`` may pin the scenario: ramp_length (m), differential (m), gap (m),
        policy or policies (traffic), standard_test=True (the standard test's scenario of that
        cell), episode_seed.
        """
        self._check_open()
        obs, infos, self.agents = self._core.reset(_common.check_seed(seed),
                                                   **_common.reset_pin(options))
        return obs, infos

    def step(self, actions: Dict[str, Any]):
        """One 100 ms step; returns (observations, rewards, terminations, truncations, infos).

        ``actions`` holds one acceleration (a number, or an array of shape (1,)) for every live
        agent. Raises ValueError for an unknown or finished agent, a missing one, a NaN or a wrong
        shape, and RuntimeError after the episode ended.
        """
        if not isinstance(actions, dict):
            raise TypeError(f"actions: expected a dict keyed by agent, got {type(actions).__name__}")
        self._check_open()
        obs, rewards, terms, truncs, infos, self.agents = self._core.step(actions)
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terms, truncs, infos

    def state(self) -> np.ndarray:
        """The global state: one row per vehicle present: slot, role (0 ego, 1 front merge,
        2 traffic), lane (0 ramp, 1 traffic), x (m), speed (m/s), length (m)."""
        self._check_open()
        return self._core.state()

    def scenario(self) -> dict:
        """The current episode's scenario: L, d, gap, the vehicles, the episode seed."""
        self._check_open()
        return self._core.scenario()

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
        return f"<rampmerge.ParallelEnv {self._core.scene}, SUMO in {where}>"
