"""Worker processes: an environment's SUMO, or a share of the standard test, in a child process.

libsumo runs one simulation per process, so a second environment (or a vector of them) runs its
core in a child: ``/usr/bin/python3 -m rampmerge._worker_main FD`` (the same interpreter as this one),
talking over a socket pair. The child is a fresh interpreter, never a fork: it inherits no SUMO
state and does not re-import the user's ``__main__``. It exits when its parent closes the socket
(or dies).

The protocol: every request starts with one tag byte, ``c`` (a call): a pickled (name, args,
kwargs) follows and a pickled (ok, value) answers it. A vector environment's steps do not use the
socket: the action and the results live in a shared memory block (StepBuffer), and the two sides
hand a step over through a slot of counters in that block (rampmerge._core.sync_*, see
src/python/vector_sync.hpp): spinning while each process has a core of its own, else sleeping on
a futex. An ended episode is reset in C++ at once, its final observation and info written into
the row beside the new episode's. Only what is rare goes over the socket: calls (the parent posts
the slot to make the worker read one) and a step's exception.
"""
from __future__ import annotations

import mmap
import os
import socket
import subprocess
import sys
from multiprocessing.connection import Connection
from typing import Any, Optional, Sequence

import numpy as np

from . import _core

_PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class WorkerError(RuntimeError):
    """A worker process ended without answering, or an interrupt in this process lost its answer."""


# an episode's outcome is one byte of the shared block: its index here (the C++ enum's order)
OUTCOMES = tuple(_core.outcome_names)
LANES = tuple(_core.lane_names)  # a row's final_lane, likewise (255: none)
_CALL = b"c"  # the tag of a request (a call)


class Worker:
    """One child process that runs requests (see serve()) and answers each.

    ``share``: more file descriptors the child inherits under the same numbers (the shared
    memory of a vector environment).
    """

    def __init__(self, kind: str, payload: Any, share: Sequence[int] = ()):
        self.conn = None
        parent, child = socket.socketpair()
        env = dict(os.environ)
        env["PYTHONPATH"] = _PACKAGE_PARENT + (os.pathsep + env["PYTHONPATH"]
                                               if env.get("PYTHONPATH") else "")
        fd = child.fileno()
        self._proc = subprocess.Popen([sys.executable, "-m", "rampmerge._worker_main", str(fd)],
                                      pass_fds=(fd, *share), env=env, stdin=subprocess.DEVNULL,
                                      close_fds=True)
        child.close()
        self.conn = Connection(parent.detach())
        self.fd = self.conn.fileno()
        self._lost: Optional[str] = None  # why an answer was lost (the stream is out of step)
        self.conn.send((kind, payload))

    @property
    def pid(self) -> int:
        return self._proc.pid

    def _ended(self) -> WorkerError:
        try:
            code = self._proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            code = "unknown: still running"
        return WorkerError(f"rampmerge worker process {self._proc.pid} ended (exit status "
                           f"{code}) without answering")

    def _check(self) -> None:
        if self._lost is not None:
            raise WorkerError(f"rampmerge worker process {self._proc.pid}: an earlier call was "
                              f"interrupted ({self._lost}), so its answer is lost; close this "
                              "environment and make a new one")

    def _interrupted(self, e: BaseException) -> None:
        # a KeyboardInterrupt (or another exception of this process) mid-exchange: the answer
        # still comes, or half of it came, so nothing after it can be read safely
        self._lost = type(e).__name__

    def receive(self) -> Any:
        """The answer to the last call; re-raises the worker's exception."""
        self._check()
        try:
            ok, value = self.conn.recv()
        except (EOFError, OSError):
            raise self._ended() from None
        except BaseException as e:
            self._interrupted(e)
            raise
        if not ok:
            raise value
        return value

    def request(self, name: str, *args: Any, **kwargs: Any) -> None:
        """Starts a call without waiting for its answer (see receive())."""
        self.send_tag(_CALL)
        try:
            self.conn.send((name, args, kwargs))
        except OSError:
            raise self._ended() from None
        except BaseException as e:
            self._interrupted(e)
            raise

    def send_tag(self, tag: bytes) -> None:
        """Sends one tag byte (see the module comment)."""
        self._check()
        try:
            os.write(self.fd, tag)
        except OSError:
            raise self._ended() from None

    def call(self, name: str, *args: Any, **kwargs: Any) -> Any:
        self.request(name, *args, **kwargs)
        return self.receive()

    def close(self) -> None:
        """Closes the socket and waits for the child to exit (it exits when it sees the socket
        closed)."""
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

    def __init__(self, kwargs: dict, share: Sequence[int] = ()):
        self._worker = Worker("core", kwargs, share)
        self._static = self._worker.receive()
        self.closed = False

    @property
    def pid(self) -> int:
        return self._worker.pid

    @property
    def worker(self) -> Worker:
        return self._worker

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

    def close(self, polite: bool = True) -> None:
        """Closes the core and its worker; ``polite=False`` only closes the socket (for a worker
        whose protocol state is unknown, e.g. after another worker died mid-step)."""
        if not self.closed:
            self.closed = True
            if polite:
                try:
                    self._worker.call("close")
                except Exception:
                    pass
            self._worker.close()


class StepBuffer:
    """The shared memory of a vector environment: a 64-byte hand-off slot per environment (see
    the module comment), then one row per environment holding its action, its step's results
    (obs, reward, terminated, truncated, x, speed, fault, outcome code) and, when the step ended
    the episode, the ended step's observation and info (row_dtype's final_* fields).

    It is an anonymous memfd mapped by the parent and by each worker (which inherits the
    descriptor), so no name exists in /dev/shm and the memory is freed once the last process
    unmaps it, also when a process is killed.
    """

    def __init__(self, n: int, obs_size: int, fd: int, owner: bool):
        self.n, self.obs_size, self.fd, self.owner = n, obs_size, fd, owner
        self.dtype = row_dtype(obs_size)
        self.header = n * _core.sync_slot_size
        self.size = self.header + n * self.dtype.itemsize
        if owner:
            os.ftruncate(fd, self.size)
        self._map = mmap.mmap(fd, self.size)
        self.block = np.ndarray((self.size,), np.uint8, buffer=self._map)
        self.rows = np.ndarray((n,), dtype=self.dtype, buffer=self._map, offset=self.header)

    @staticmethod
    def new_fd() -> int:
        """An empty memfd for a StepBuffer (sized once the observation size is known)."""
        return os.memfd_create("rampmerge-vector", os.MFD_CLOEXEC)

    def row_bytes(self, index: int) -> np.ndarray:
        """Environment `index`'s row as bytes (what Core.step_ego_into writes into)."""
        size = self.dtype.itemsize
        return np.ndarray((size,), np.uint8, buffer=self._map, offset=self.header + index * size)

    def close(self) -> None:
        """Unmaps the block (and closes the descriptor, if this process created it)."""
        if self._map is not None:
            self.rows = self.block = None
            self._map.close()
            self._map = None
            if self.owner:
                os.close(self.fd)


def row_dtype(obs_size: int) -> np.dtype:
    """One environment's row: action and results, and an ended episode's final observation and
    info, padded to a 64-byte cache line. Core.step_ego_into (env_core.cpp) writes it at these
    offsets."""
    names = ["action", "reward", "x", "speed", "terminated", "truncated", "fault", "outcome",
             "final_step", "final_x", "final_speed", "final_fault", "final_collided", "final_lane",
             "final_outcome", "obs", "final_obs"]
    formats = ["<f8", "<f8", "<f8", "<f8", "u1", "u1", "u1", "u1", "<i4", "<f8", "<f8", "u1", "u1",
               "u1", "u1", ("<f4", (obs_size,)), ("<f4", (obs_size,))]
    offsets = [0, 8, 16, 24, 32, 33, 34, 35, 36, 40, 48, 56, 57, 58, 59, 64, 64 + 4 * obs_size]
    itemsize = -(-(64 + 8 * obs_size) // 64) * 64
    return np.dtype({"names": names, "formats": formats, "offsets": offsets,
                     "itemsize": itemsize})


def final_extras(row) -> dict:
    """The ended episode's final_obs and final_info from a row (a record of row_dtype) that
    Core.step_ego_into(autoreset=True) reset: the info as Core's (GymEnv.step's) for that step."""
    lane = int(row["final_lane"])
    info = {"outcome": OUTCOMES[row["final_outcome"]], "x": float(row["final_x"]),
            "speed": float(row["final_speed"]),
            "lane": LANES[lane] if lane < len(LANES) else "none",
            "fault": bool(row["final_fault"]), "collided": bool(row["final_collided"]),
            "step": int(row["final_step"])}
    return {"final_obs": row["final_obs"].copy(), "final_info": info}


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


class _StepRow:
    """A worker's row of the vector environment's StepBuffer, as bytes the core writes into."""

    def __init__(self, fd: int, index: int, n: int, obs_size: int, spin_us: int):
        self.buffer = StepBuffer(n, obs_size, fd, owner=False)
        self.index, self.spin_us = index, spin_us
        self.block = self.buffer.block
        self.bytes = self.buffer.row_bytes(index)

    def close(self) -> None:
        self.block = self.bytes = None
        self.buffer.close()


def _send_exception(conn: Connection, e: BaseException) -> None:
    try:
        conn.send(e)
    except Exception:  # noqa: BLE001 - an exception that does not pickle
        conn.send(RuntimeError(f"{type(e).__name__}: {e}"))


def _serve_steps(core, row: _StepRow, conn: Connection) -> bool:
    """A vector environment's steps (in C++, _core.sync_serve) until a call comes; False once the
    parent is gone. A step's exception goes over the socket before the step is answered."""
    while True:
        try:
            why = _core.sync_serve(core, row.block, row.index, row.bytes, conn.fileno(),
                                   row.spin_us)
        except BaseException as e:  # noqa: BLE001 - sent back to the parent
            _send_exception(conn, e)
            _core.sync_finish(row.block, row.index, _core.sync_error)
            continue
        return why == "call"


def serve(conn: Connection) -> None:
    """Answers requests until the parent closes the connection."""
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
    fd = conn.fileno()
    row: Optional[_StepRow] = None
    while True:
        if row is not None and not _serve_steps(core, row, conn):
            break
        try:
            tag = os.read(fd, 1)
        except OSError:
            break
        if not tag:
            break
        if tag != _CALL:
            break  # not our protocol: give up rather than guess
        try:
            name, args, kwargs = conn.recv()
        except (EOFError, OSError):
            break
        try:
            if name == "__get__":
                result = getattr(core, args[0])
            elif name == "__attach__":  # (fd, index, n, obs_size, spin_us) of a StepBuffer
                row = _StepRow(*args)
                result = None
            else:
                result = getattr(core, name)(*args, **kwargs)
            conn.send((True, result))
        except BaseException as e:  # noqa: BLE001
            conn.send((False, e))
        if name == "close":
            break
    if row is not None:
        row.close()
    core.close()
