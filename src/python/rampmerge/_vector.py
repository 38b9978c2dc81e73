"""rampmerge.vector_env: n ego environments stepped together, one worker process each."""
from __future__ import annotations

import os
from typing import Any, Optional, Sequence

import numpy as np

from . import _common, spaces
from . import _core
from ._worker import OUTCOMES, RemoteCore, StepBuffer, WorkerError, final_extras

# outcome codes of the shared rows back to names
_OUTCOME_NAMES = np.array(OUTCOMES, dtype=object)


class VectorEnv:
    """n copies of GymEnv stepped in parallel with batched numpy arrays (Gymnasium's VectorEnv
    shape, same-step autoreset). Environment 0 runs in this process when its SUMO is free (and
    ``worker`` is not True), every other one in its own worker process with its own SUMO.

    Environment i is the GymEnv of seed ``seed + i`` (``seed``: the constructor's, else the
    config's), so its episodes equal a single GymEnv's of that seed, wherever it runs. reset(seed=s)
    reseeds environment i with s + i.

    step(actions) takes actions of shape (n,) or (n, 1) and returns (obs (n, d) float32, rewards
    (n,), terminated (n,), truncated (n,), infos). An environment whose episode ended is reset at
    once (same-step autoreset): its row of obs is the new episode's first observation, and infos
    carry the ended episode's in ``final_obs`` / ``final_info`` with masks ``_final_obs`` /
    ``_final_info``. infos also hold ``outcome``, ``x``, ``speed``, ``fault`` per environment.

    A step writes the actions into a shared memory block (an anonymous memfd, see
    _worker.StepBuffer) and hands them to the workers through counters in it; this process steps
    its own environment meanwhile. While every process has a core of its own (this one and the
    workers: at most the CPUs this process may use), both sides spin for up to ``spin_us`` before
    they sleep, so a step costs no system call; otherwise they sleep at once (on a futex).
    ``spin_us=0`` never spins. A worker that dies raises WorkerError (a RuntimeError) naming it and
    its exit status, and closes the vector environment; so does a step or reset interrupted in this
    process (e.g. by Ctrl-C), whose answers are then lost.
    """

    metadata = {"autoreset_mode": "same_step"}

    def __init__(self, n: int, config: _common.PathLike = _common.DEFAULT_CONFIG,
                 seed: Optional[int] = None, traffic_policy: Any = "mixed",
                 traffic_checkpoint: Optional[_common.PathLike] = None,
                 max_steps: Optional[int] = None, front_merge_policy: str = "constant",
                 overrides: Any = None, worker: Optional[bool] = None,
                 spin_us: Optional[int] = None):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"vector_env: n must be a positive integer, got {n!r}")
        if spin_us is not None and (isinstance(spin_us, bool) or
                                    not isinstance(spin_us, (int, np.integer)) or spin_us < 0):
            raise ValueError(f"vector_env: spin_us must be a non-negative integer, got {spin_us!r}")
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
        self._local = None  # environment 0's Core, when it runs in this process
        self._cores: list = []  # the RemoteCores of environments len(self._cores) - n ... n - 1
        self._buffer: Optional[StepBuffer] = None
        self._sync = None  # the hand-off slots' parent side (_core.SyncParent)
        fd = StepBuffer.new_fd()
        try:
            if worker is not True and _common.claim_sumo(self):
                self._local = _core.Core(**dict(base, seed=seed))
                seed0 = self._local.config_seed
            else:
                self._cores.append(RemoteCore(dict(base, seed=seed), share=(fd,)))
                seed0 = self._cores[0].config_seed
            for i in range(self.num_envs - self.num_remote, self.num_envs):
                if i > 0:
                    self._cores.append(RemoteCore(dict(base, seed=seed0 + i), share=(fd,)))
            first = self._local if self._local is not None else self._cores[0]
            d = first.observation_size("ego")
            self._buffer = StepBuffer(self.num_envs, d, fd, owner=True)
        except BaseException:
            if self._buffer is None:
                os.close(fd)
            self.close()
            raise
        busy = 1 + self.num_remote  # this process and the workers, when all step at once
        self.spin_us = int(spin_us if spin_us is not None else
                           (1000 if busy <= len(os.sched_getaffinity(0)) else 0))
        self._remote = list(range(self.num_envs - self.num_remote, self.num_envs))
        self._fds = [c.worker.fd for c in self._cores]
        try:
            for i, c in zip(self._remote, self._cores):
                c.request("__attach__", fd, i, self.num_envs, d, self.spin_us)
            for c in self._cores:
                c.receive()
            self._sync = _core.SyncParent(self._buffer.block, self._remote, self._fds,
                                          self.spin_us)
        except BaseException:
            self.close()
            raise
        rows = self._buffer.rows
        # the shared block's columns, as views made once (a step reads and copies them)
        self._rows = rows
        self._local_row = self._buffer.row_bytes(0) if self._local is not None else None
        self._columns = tuple(rows[k] for k in ("action", "obs", "reward", "terminated",
                                                 "truncated", "outcome", "x", "speed", "fault"))
        self.single_observation_space = spaces.box(-1.0, 1.0, (d,))
        self.single_action_space = spaces.box(first.action_low, first.action_high, (1,))
        self.observation_space = spaces.box(-1.0, 1.0, (self.num_envs, d))
        self.action_space = spaces.box(first.action_low, first.action_high, (self.num_envs, 1))

    @property
    def num_remote(self) -> int:
        """How many environments run in worker processes."""
        return self.num_envs - (self._local is not None)

    @property
    def in_worker(self) -> list:
        """Whether environment i runs in a worker process, at i."""
        return [i >= self.num_envs - self.num_remote for i in range(self.num_envs)]

    @property
    def unwrapped(self) -> "VectorEnv":
        return self

    def _call_workers(self, name: str, args_of) -> list:
        """Calls `name` on every worker (args_of(i) gives environment i's (args, kwargs)); returns
        the answers. Every worker answers before anything is raised."""
        for i, c in zip(self._remote, self._cores):
            args, kwargs = args_of(i)
            c.request(name, *args, **kwargs)
            self._sync.post(i, _core.sync_call)
        results, error = [], None
        for c in self._cores:
            try:
                results.append(c.receive())
            except WorkerError:
                raise
            except Exception as exc:  # noqa: BLE001
                results.append(None)
                error = error or exc
        if error is not None:
            raise error
        return results

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Resets every environment; returns (obs (n, d), infos)."""
        self._check_open()
        seed = _common.check_seed(seed)
        pin = _common.reset_pin(options)

        def args_of(i):
            return (None if seed is None else seed + i,), pin

        results, error = [], None
        try:
            try:
                results = self._call_workers("reset", args_of)
            except WorkerError:
                raise
            except Exception as exc:  # noqa: BLE001 - raised once this process's env is reset
                error = exc
            if self._local is not None:
                args, kwargs = args_of(0)
                results.insert(0, self._local.reset(*args, **kwargs)[:2])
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
        extras, error = self._round()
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

    def _round(self):
        """Steps every environment on the actions in the shared rows: the workers' and this
        process's at once. Returns (extras of ended episodes by environment, the first error)."""
        extras, error = {}, None
        sync = self._sync
        try:
            sync.post_steps()
            if self._local is not None:
                try:
                    if self._local.step_ego_into(self._local_row, True):
                        extras[0] = final_extras(self._rows[0])
                except Exception as exc:  # noqa: BLE001 - raised once every worker answered
                    error = exc
            if not self._cores:
                return extras, error
            dead = sync.wait()
            if dead >= 0:
                raise self._cores[dead].worker._ended()
            if sync.all_plain():
                return extras, error
            for i, c in zip(self._remote, self._cores):
                status = sync.status(i)
                if status == _core.sync_final:
                    extras[i] = final_extras(self._rows[i])
                elif status == _core.sync_error:
                    exc = c.worker.conn.recv()
                    error = error or exc
        except BaseException:  # a dead worker, or an interrupt: the workers are out of step
            self._close_after_worker_death()
            raise
        return extras, error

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
        cores = getattr(self, "_cores", [])
        if polite and getattr(self, "_sync", None) is not None:
            try:  # each worker closes its SUMO and exits
                self._call_workers("close", lambda i: ((), {}))
            except Exception:  # noqa: BLE001 - closing the sockets below ends them anyway
                pass
        for c in cores:
            c.close(polite=False)
        if getattr(self, "_local", None) is not None:
            self._local.close()
            self._local = None
        _common.release_sumo(self)
        if getattr(self, "_sync", None) is not None:
            self._sync.release()  # before the unmap: a step's locals may still hold it
        self._rows = self._columns = self._local_row = self._sync = None
        if getattr(self, "_buffer", None) is not None:
            self._buffer.close()
            self._buffer = None

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("the vector environment is closed")

    @property
    def worker_pids(self) -> list:
        """The process ids of the workers, environment i's at i (None: it runs in this process)."""
        return [None] * (self.num_envs - self.num_remote) + [c.pid for c in self._cores]

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self) -> "VectorEnv":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
