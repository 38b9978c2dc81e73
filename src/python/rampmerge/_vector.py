"""rampmerge.vector_env: n ego environments stepped together, one worker process each."""
from __future__ import annotations

import os
from typing import Any, Optional, Sequence

import numpy as np

from . import _common, spaces
from ._worker import OUTCOMES, STEP, RemoteCore, StepBuffer, WorkerError

# outcome codes of the shared rows back to names
_OUTCOME_NAMES = np.array(OUTCOMES, dtype=object)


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

    A step is one byte to each worker and one back: actions and results travel through a shared
    memory block (an anonymous memfd, see _worker.StepBuffer), and this process sleeps in read()
    while the workers step in parallel. A worker that dies raises WorkerError (a RuntimeError)
    naming it and its exit status, and closes the vector environment; so does a step or reset
    interrupted in this process (e.g. by Ctrl-C), whose answers are then lost.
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
        self._closed = False
        self._cores: list = []
        self._buffer: Optional[StepBuffer] = None
        fd = StepBuffer.new_fd()
        try:
            first = RemoteCore(dict(base, seed=seed), share=(fd,))
            self._cores.append(first)
            seed0 = first.config_seed
            for i in range(1, self.num_envs):
                self._cores.append(RemoteCore(dict(base, seed=seed0 + i), share=(fd,)))
            d = first.observation_size("ego")
            self._buffer = StepBuffer(self.num_envs, d, fd, owner=True)
        except BaseException:
            if self._buffer is None:
                os.close(fd)
            self.close()
            raise
        try:
            for i, c in enumerate(self._cores):
                c.request("__attach__", fd, i, self.num_envs, d)
            self._gather()
        except BaseException:
            self.close()
            raise
        rows = self._buffer.rows
        # the shared block's columns, as views made once (a step reads and copies them)
        self._rows = rows
        self._columns = tuple(rows[k] for k in ("action", "obs", "reward", "terminated",
                                                 "truncated", "outcome", "x", "speed", "fault"))
        self.single_observation_space = spaces.box(-1.0, 1.0, (d,))
        self.single_action_space = spaces.box(first.action_low, first.action_high, (1,))
        self.observation_space = spaces.box(-1.0, 1.0, (self.num_envs, d))
        self.action_space = spaces.box(first.action_low, first.action_high, (self.num_envs, 1))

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
        try:
            for i, c in enumerate(self._cores):
                c.request("reset", None if seed is None else seed + i, **pin)
            results = []
            error = None
            for c in self._cores:  # every worker answers before anything is raised
                try:
                    results.append(c.receive())
                except WorkerError:
                    raise
                except Exception as exc:  # noqa: BLE001
                    error = error or exc
        except BaseException:  # a dead worker, or an interrupt: the workers are out of step
            self._close_after_worker_death()
            raise
        if error is not None:
            raise error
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
        if not np.isfinite(a).all():
            raise ValueError("actions: NaN or infinite acceleration")
        action, obs, reward, terminated, truncated, outcome, x, speed, fault = self._columns
        action[:] = a.reshape(self.num_envs)
        extras, error = {}, None
        try:
            for c in self._cores:
                c.worker.send_tag(STEP)
            # every worker answers before anything is raised, so the protocol stays in step
            for i, c in enumerate(self._cores):
                try:
                    e = c.worker.receive_step()
                except WorkerError:
                    raise
                except Exception as exc:  # noqa: BLE001 - this worker's step failed
                    error = error or exc
                    continue
                if e is not None:
                    extras[i] = e
        except BaseException:  # a dead worker, or an interrupt: the workers are out of step
            self._close_after_worker_death()
            raise
        if error is not None:
            raise error
        infos: dict = {"outcome": _OUTCOME_NAMES[outcome], "x": x.copy(), "speed": speed.copy(),
                       "fault": fault.astype(bool)}
        if extras:
            done = np.zeros(self.num_envs, dtype=bool)
            final_obs = np.empty(self.num_envs, dtype=object)
            final_info = np.empty(self.num_envs, dtype=object)
            for k, e in extras.items():
                done[k] = True
                final_obs[k] = e["final_obs"]
                final_info[k] = e["final_info"]
            infos.update(final_obs=final_obs, _final_obs=done, final_info=final_info,
                         _final_info=done.copy())
        return obs.copy(), reward.copy(), terminated.astype(bool), truncated.astype(bool), infos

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
        """Closes every worker and frees the shared memory; idempotent."""
        self._close(polite=True)

    def _close_after_worker_death(self) -> None:
        # the live workers may owe an answer: close their sockets rather than talk to them
        self._close(polite=False)

    def _close(self, polite: bool) -> None:
        if getattr(self, "_closed", True):
            return
        self._closed = True
        for c in getattr(self, "_cores", []):
            c.close(polite=polite)
        self._rows = self._columns = None
        if getattr(self, "_buffer", None) is not None:
            self._buffer.close()
            self._buffer = None

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("the vector environment is closed")

    @property
    def worker_pids(self) -> list:
        """The process ids of the workers, environment i's at i."""
        return [c.pid for c in self._cores]

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self) -> "VectorEnv":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
