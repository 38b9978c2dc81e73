"""Worker processes: an environment's SUMO, or a share of the standard test, in a child process.

libsumo runs one simulation per process, so a second environment (or a vector of them) runs its
core in a child: ``/usr/bin/python3 -m rampmerge._worker_main FD`` (the same interpreter as this one),
talking over a socket pair with pickled messages. The child is a fresh interpreter, never a fork:
it inherits no SUMO state and does not re-import the user's ``__main__``. It exits when its
parent closes the socket (or dies).
"""
from __future__ import annotations

import os
import socket
import subprocess
import sys
from multiprocessing.connection import Connection, wait
from typing import Any, Callable, Sequence

_PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class WorkerError(RuntimeError):
    """A worker process ended without answering."""


class Worker:
    """One child process that runs requests (see serve()) and answers each."""

    def __init__(self, kind: str, payload: Any):
        parent, child = socket.socketpair()
        env = dict(os.environ)
        env["PYTHONPATH"] = _PACKAGE_PARENT + (os.pathsep + env["PYTHONPATH"]
                                               if env.get("PYTHONPATH") else "")
        fd = child.fileno()
        self._proc = subprocess.Popen([sys.executable, "-m", "rampmerge._worker_main", str(fd)],
                                      pass_fds=(fd,), env=env, stdin=subprocess.DEVNULL,
                                      close_fds=True)
        child.close()
        self.conn = Connection(parent.detach())
        self.conn.send((kind, payload))

    @property
    def pid(self) -> int:
        return self._proc.pid

    def receive(self) -> Any:
        """The answer to the last request; re-raises the worker's exception."""
        try:
            ok, value = self.conn.recv()
        except (EOFError, OSError):
            code = self._proc.wait()
            raise WorkerError(f"rampmerge worker process {self._proc.pid} ended "
                              f"(exit status {code}) without answering") from None
        if not ok:
            raise value
        return value

    def request(self, name: str, *args: Any, **kwargs: Any) -> None:
        self.conn.send((name, args, kwargs))

    def call(self, name: str, *args: Any, **kwargs: Any) -> Any:
        self.request(name, *args, **kwargs)
        return self.receive()

    def close(self) -> None:
        """Closes the socket and waits for the child to exit."""
        if self.conn is not None:
            try:
                self.conn.close()
            finally:
                self.conn = None
                try:
                    self._proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    self._proc.kill()
                    self._proc.wait()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


class RemoteCore:
    """A rampmerge._core.Core living in a worker process, with the same methods."""

    _STATIC = ("possible_agents", "action_low", "action_high", "scene", "max_steps", "dt",
               "config_seed")

    def __init__(self, kwargs: dict):
        self._worker = Worker("core", kwargs)
        self._static = self._worker.receive()
        self.closed = False

    @property
    def pid(self) -> int:
        return self._worker.pid

    def __getattr__(self, name: str) -> Any:
        static = self.__dict__.get("_static")
        if static is not None and name in static:
            return static[name]
        if name.startswith("_"):
            raise AttributeError(name)
        if name in ("agents", "done", "started", "outcome", "steps", "episode_seed"):
            return self._worker.call("__get__", name)
        return lambda *args, **kwargs: self._worker.call(name, *args, **kwargs)

    def observation_size(self, agent: str) -> int:
        sizes = self._static["observation_sizes"]
        if agent not in sizes:
            raise ValueError(f"unknown agent '{agent}'")
        return sizes[agent]

    def request(self, name: str, *args: Any, **kwargs: Any) -> None:
        """Starts a call without waiting (see receive())."""
        self._worker.request(name, *args, **kwargs)

    def receive(self) -> Any:
        return self._worker.receive()

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            try:
                self._worker.call("close")
            except Exception:
                pass
            self._worker.close()


def run_test_shards(spec: dict, jobs: int) -> list:
    """The standard test's cells split over `jobs` worker processes; their results as text."""
    workers = [Worker("test_shard", dict(spec, index=i, count=jobs)) for i in range(jobs)]
    try:
        return [w.receive() for w in workers]
    finally:
        for w in workers:
            w.close()


# --- the child's side ----------------------------------------------------------------------------

def _describe(core) -> dict:
    d = {name: getattr(core, name) for name in RemoteCore._STATIC}
    d["observation_sizes"] = {a: core.observation_size(a) for a in core.possible_agents}
    return d


def _step_auto(core, action):
    """step_ego, then (same-step autoreset) the next episode if this one ended: the info of the
    new start carries the ended episode's last observation and info as final_obs, final_info."""
    obs, reward, terminated, truncated, info = core.step_ego(action)
    if terminated or truncated:
        final_obs, final_info = obs, info
        core.reset()
        obs, info = core.ego_now()
        info["final_obs"] = final_obs
        info["final_info"] = final_info
    return obs, reward, terminated, truncated, info


def serve(conn: Connection) -> None:
    """Answers requests until the parent closes the connection."""
    from . import _core

    kind, payload = conn.recv()
    if kind == "test_shard":
        try:
            conn.send((True, _core.test_shard(fn=None, **payload)))
        except BaseException as e:  # noqa: BLE001 - sent back to the parent
            conn.send((False, e))
        return
    try:
        core = _core.Core(**payload)
        conn.send((True, _describe(core)))
    except BaseException as e:  # noqa: BLE001
        conn.send((False, e))
        return
    while True:
        try:
            name, args, kwargs = conn.recv()
        except (EOFError, OSError):
            break
        try:
            if name == "__get__":
                result = getattr(core, args[0])
            elif name == "step_auto":
                result = _step_auto(core, *args)
            else:
                result = getattr(core, name)(*args, **kwargs)
            conn.send((True, result))
        except BaseException as e:  # noqa: BLE001
            conn.send((False, e))
        if name == "close":
            break
    core.close()

