"""rampmerge.vector_env: n ego environments stepped together, one worker process each."""
from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

from . import _common, spaces
from ._worker import RemoteCore


class VectorEnv:
    """n copies of GymEnv, each in its own worker process with its own SUMO, stepped in parallel
    with batched numpy arrays (Gymnasium's VectorEnv shape, same-step autoreset).

    Environment i is the GymEnv of seed ``seed + i`` (``seed``: the constructor's, else the
    config's), so its episodes equal a single GymEnv's of that seed. reset(seed=s) reseeds
    environment i with s + i.

    step(actions) takes actions of shape (n,) or (n, 1) and returns (obs (n, d) float32, rewards
    (n,), terminated (n,), truncated (n,), infos). An environment whose episode ended is reset at
    once (same-step autoreset): its row of obs is the new episode's first observation, and infos
    carry the ended episode's in ``final_obs`` / ``final_info`` with masks ``_final_obs`` /
    ``_final_info``. infos also hold ``outcome``, ``x``, ``speed``, ``fault`` per environment.
    """

    metadata = {"autoreset_mode": "same_step"}

    def __init__(self, n: int, config: _common.PathLike = _common.DEFAULT_CONFIG,
                 seed: Optional[int] = None, traffic_policy: Any = "mixed",
                 traffic_checkpoint: Optional[_common.PathLike] = None,
                 max_steps: Optional[int] = None, front_merge_policy: str = "constant",
                 overrides: Any = None):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"vector_env: n must be a positive integer, got {n!r}")
        self.num_envs = int(n)
        base = dict(config=_common.resolve_config(config),
                    overrides=_common.overrides_list(overrides),
                    traffic_policies=_common.traffic_policies(traffic_policy),
                    max_steps=max_steps,
                    traffic_checkpoint=(None if traffic_checkpoint is None else
                                        _common.resolve_file(traffic_checkpoint,
                                                             "traffic_checkpoint")),
                    ego_only=True, front_merge_policy=str(front_merge_policy))
        seed = _common.check_seed(seed)
        self._cores: list = []
        try:
            first = RemoteCore(dict(base, seed=seed))
            self._cores.append(first)
            seed0 = first.config_seed
            for i in range(1, self.num_envs):
                self._cores.append(RemoteCore(dict(base, seed=seed0 + i)))
        except BaseException:
            self.close()
            raise
        d = first.observation_size("ego")
        self.single_observation_space = spaces.box(-1.0, 1.0, (d,))
        self.single_action_space = spaces.box(first.action_low, first.action_high, (1,))
        self.observation_space = spaces.box(-1.0, 1.0, (self.num_envs, d))
        self.action_space = spaces.box(first.action_low, first.action_high, (self.num_envs, 1))
        self._obs = np.zeros((self.num_envs, d), dtype=np.float32)
        self._closed = False

    @property
    def unwrapped(self) -> "VectorEnv":
        return self

    def _gather(self) -> list:
        return [c.receive() for c in self._cores]

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Resets every environment; returns (obs (n, d), infos)."""
        self._check_open()
        seed = _common.check_seed(seed)
        pin = _common.reset_pin(options)
        for i, c in enumerate(self._cores):
            c.request("reset", None if seed is None else seed + i, **pin)
        results = self._gather()
        obs = np.stack([r[0]["ego"] for r in results])
        infos = self._infos([r[1]["ego"] for r in results])
        return obs, infos

    def step(self, actions: Any):
        """Steps every environment; see the class comment for what it returns."""
        self._check_open()
        a = np.asarray(actions, dtype=np.float64)
        if a.shape not in ((self.num_envs,), (self.num_envs, 1)):
            raise ValueError(f"actions: expected shape ({self.num_envs},) or ({self.num_envs}, 1), "
                             f"got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("actions: NaN or infinite acceleration")
        a = a.reshape(self.num_envs)
        for i, c in enumerate(self._cores):
            c.request("step_auto", float(a[i]))
        results = self._gather()
        obs = self._obs.copy()
        for i, r in enumerate(results):
            obs[i] = r[0]
        rewards = np.array([r[1] for r in results], dtype=np.float64)
        terminated = np.array([r[2] for r in results], dtype=bool)
        truncated = np.array([r[3] for r in results], dtype=bool)
        return obs, rewards, terminated, truncated, self._infos([r[4] for r in results])

    def _infos(self, infos: Sequence[dict]) -> dict:
        out: dict = {
            "outcome": np.array([i["outcome"] for i in infos], dtype=object),
            "x": np.array([i["x"] for i in infos], dtype=np.float64),
            "speed": np.array([i["speed"] for i in infos], dtype=np.float64),
            "fault": np.array([i["fault"] for i in infos], dtype=bool),
        }
        done = np.array(["final_obs" in i for i in infos], dtype=bool)
        if done.any():
            final_obs = np.empty(self.num_envs, dtype=object)
            final_info = np.empty(self.num_envs, dtype=object)
            for k, i in enumerate(infos):
                if done[k]:
                    final_obs[k] = i["final_obs"]
                    final_info[k] = i["final_info"]
            out.update(final_obs=final_obs, _final_obs=done, final_info=final_info,
                       _final_info=done.copy())
        return out

    def close(self) -> None:
        """Closes every worker; idempotent."""
        if getattr(self, "_closed", False):
            return
        self._closed = True
        for c in getattr(self, "_cores", []):
            c.close()

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("the vector environment is closed")

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self) -> "VectorEnv":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
