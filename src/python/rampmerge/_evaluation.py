"""Trained policies and the standard test from Python."""
from __future__ import annotations

import json
import os
import warnings
from typing import Any, Callable, Optional, Union

import numpy as np

from . import _common, _core
from ._worker import run_test_shards


class Policy:
    """A trained network of a training checkpoint, without exploration noise.

    ``act(obs) -> float`` maps one scaled state vector (float32, shape (state_dim,)) to an
    acceleration in m/s^2; ``act_batch(obs)`` maps an (n, state_dim) array to n of them. Calling
    the policy is act(). It pickles as its path, so it can be sent to other processes.
    """

    def __init__(self, path: _common.PathLike, network: str = "merge"):
        if network not in ("merge", "traffic"):
            raise ValueError(f"network {network!r}: expected 'merge' or 'traffic'")
        self.path = _common.resolve_file(path, "checkpoint")
        self.network = network
        self._net = _core.Network(self.path, network)
        self.state_dim: int = self._net.state_dim

    def act(self, obs: Any) -> float:
        """The action (m/s^2) for one state vector. ValueError for a wrong shape or a NaN."""
        return self._net.act(obs)

    def act_batch(self, obs: Any) -> np.ndarray:
        """The actions (m/s^2) for the rows of an (n, state_dim) array."""
        return self._net.act_batch(obs)

    __call__ = act

    def __reduce__(self):
        return (Policy, (self.path, self.network))

    def __repr__(self) -> str:
        return f"<rampmerge.Policy {self.network} network of {self.path} ({self.state_dim} inputs)>"


def load_policy(path: _common.PathLike, network: str = "merge") -> Policy:
    """One network of a training checkpoint (``merge`` or ``traffic``) as a Policy."""
    return Policy(path, network)


class _InProcess:
    """Holds this process's SUMO while a standard test runs in it."""


def standard_test(config: _common.PathLike = _common.DEFAULT_CONFIG,
                  ego: Union[str, Policy, Callable[[np.ndarray], float]] = "constant",
                  jobs: int = 2, out: Optional[_common.PathLike] = None,
                  traffic_checkpoint: Optional[_common.PathLike] = None,
                  overrides: Any = None) -> dict:
    """The standard test of docs/model.md §8, as ``rampmerge test`` runs it; returns summary.json.

    ``ego`` is an ego spec (constant, accel, brake, random, ideal, cell_plan, replan,
    checkpoint:PATH), a Policy of load_policy(), or any Python callable obs -> acceleration (obs:
    the merge state vector, float32). ``out``: also write the usual folder (collisions.csv,
    summary.json, tables.md,
    bounds.csv). ``overrides`` changes config keys, e.g. {"test.gaps_m": [5.0]}.

    ``jobs``: specs and Policies run in ``jobs`` worker processes, one SUMO each (results do not
    depend on it). A callable runs in this process with this process's SUMO, so ``jobs`` does not
    apply to it (it warns when jobs > 1); that SUMO must be free (no in-process environment open).
    """
    if isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs < 1:
        raise ValueError(f"jobs: expected a positive integer, got {jobs!r}")
    spec = dict(config=_common.resolve_config(config), overrides=_common.overrides_list(overrides),
                callable=False,
                traffic_checkpoint=(None if traffic_checkpoint is None else
                                    _common.resolve_file(traffic_checkpoint, "traffic_checkpoint")))
    fn = None
    if isinstance(ego, Policy):
        if ego.network != "merge":
            raise ValueError("ego: a traffic network cannot drive the ego (load_policy(path, "
                             "network='merge'))")
        spec["ego"] = "checkpoint:" + ego.path
    elif isinstance(ego, (str, os.PathLike)):
        ego = os.fspath(ego)
        if ego.startswith("checkpoint:"):
            ego = "checkpoint:" + _common.resolve_file(ego[len("checkpoint:"):], "checkpoint")
        spec["ego"] = ego
    elif callable(ego):
        fn = ego
        spec["callable"] = True
        spec["ego"] = "python:" + getattr(ego, "__name__", type(ego).__name__)
    else:
        raise TypeError(f"ego: expected an ego spec, a Policy or a callable, got {type(ego).__name__}")

    cells = _core.test_cells(**spec)  # checks the config, the grid and the checkpoints
    if fn is not None and jobs > 1:
        warnings.warn(f"standard_test: a Python callable ego runs in this process, so jobs={jobs} "
                      "does not apply (it runs as jobs=1); a Policy or an ego spec such as "
                      "'checkpoint:PATH' runs in jobs worker processes", stacklevel=2)
    jobs = 1 if fn is not None else max(1, min(int(jobs), cells))
    holder = _InProcess()
    if jobs == 1 and _common.claim_sumo(holder):
        try:
            shards = [_core.test_shard(fn=fn, index=0, count=1, **spec)]
        finally:
            _common.release_sumo(holder)
    elif fn is not None:
        raise RuntimeError("standard_test: a Python callable ego runs in this process, but this "
                           "process's SUMO is taken by an open environment; close it first")
    else:
        shards = run_test_shards(spec, jobs)
    text = _core.test_summary(shards=shards, out=None if out is None else os.fspath(out), **spec)
    return json.loads(text)
