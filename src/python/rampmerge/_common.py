"""Argument checks shared by the environments and the standard test, and the process's one SUMO.

libsumo runs one simulation per process. The first environment (or in-process standard test)
takes this process's SUMO; every later one runs its SUMO in a worker process (see _worker.py).
"""
from __future__ import annotations

import json
import operator
import os
import weakref
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence, Union

from . import _core

DEFAULT_CONFIG = "configs/three_vehicle.toml"
POLICIES = ("constant", "random", "reactive", "sumo")  # sumo: SUMO's own drivers
PathLike = Union[str, os.PathLike]


def resolve_config(config: PathLike) -> str:
    """The config file as an absolute path: as given, else relative to the source tree.

    Raises FileNotFoundError naming the places it looked.
    """
    if config is None:
        raise TypeError("config: expected a path to a config file (e.g. configs/three_vehicle.toml)")
    p = Path(os.fspath(config)).expanduser()
    if p.is_file():
        return str(p.resolve())
    tried = [str(p.resolve())]
    if not p.is_absolute():
        q = Path(_core.source_dir) / p
        if q.is_file():
            return str(q)
        tried.append(str(q))
    raise FileNotFoundError(f"config file '{os.fspath(config)}' not found (looked for "
                            + " and ".join(tried) + ")")


def resolve_file(path: PathLike, what: str) -> str:
    """An existing file as an absolute path; FileNotFoundError naming `what` otherwise."""
    p = Path(os.fspath(path)).expanduser()
    if not p.is_file():
        raise FileNotFoundError(f"{what} '{os.fspath(path)}': no such file")
    return str(p.resolve())


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(int(value))
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if hasattr(value, "item"):  # numpy scalars
        return _toml(value.item())
    raise TypeError(f"overrides: cannot write {value!r} as a TOML value")


def overrides_list(overrides: Optional[Union[Mapping[str, Any], Sequence[str]]]) -> list:
    """Config overrides as "table.key=value" texts, from a dict {"test.gaps_m": [5.0]} or a list."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        return [f"{k}={_toml(v)}" for k, v in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    out = []
    for o in overrides:
        if not isinstance(o, str) or "=" not in o:
            raise ValueError(f"overrides: expected 'table.key=value', got {o!r}")
        out.append(o)
    return out


def check_seed(seed: Any, what: str = "seed") -> Optional[int]:
    """None, or a seed as an int in [0, 2**64)."""
    if seed is None:
        return None
    if isinstance(seed, bool):
        raise TypeError(f"{what}: expected an integer, got {seed!r}")
    try:
        s = operator.index(seed)
    except TypeError:
        raise TypeError(f"{what}: expected an integer, got {seed!r}") from None
    if not 0 <= s < 2 ** 64:
        raise ValueError(f"{what}: must be in [0, 2**64), got {s}")
    return s


def traffic_policies(traffic_policy: Any) -> list:
    """The traffic policies scenarios draw from: [] (the config's), or names."""
    if traffic_policy is None:
        return []
    if isinstance(traffic_policy, str):
        names = ["constant", "random"] if traffic_policy == "mixed" else [traffic_policy]
    else:
        names = list(traffic_policy)
    for n in names:
        if n not in POLICIES:
            raise ValueError(f"traffic_policy: unknown policy {n!r} (expected constant, random, "
                             "reactive, sumo, mixed, or a list of those)")
    return names


OPTION_KEYS = ("ramp_length", "differential", "gap", "policy", "policies", "standard_test",
               "episode_seed", "speed", "mix")


def reset_pin(options: Optional[Mapping[str, Any]]) -> dict:
    """reset()'s options as keyword arguments of the core's reset."""
    if not options:
        return {}
    if not isinstance(options, Mapping):
        raise TypeError(f"options: expected a dict, got {type(options).__name__}")
    unknown = [k for k in options if k not in OPTION_KEYS]
    if unknown:
        raise ValueError(f"options: unknown key {unknown[0]!r} (accepted: {', '.join(OPTION_KEYS)})")
    pin: dict = {}
    for key in ("ramp_length", "differential", "gap", "speed"):
        if options.get(key) is not None:
            v = float(options[key])
            if v != v or v in (float("inf"), float("-inf")):
                raise ValueError(f"options[{key!r}]: expected a finite number, got {options[key]!r}")
            pin[key] = v
    if "policy" in options and "policies" in options:
        raise ValueError("options: give 'policy' or 'policies', not both")
    p = options.get("policy", options.get("policies"))
    if p is not None:
        pin["policies"] = traffic_policies(p)
    if options.get("mix") is not None:
        # a test mix, "constant+random" (the config's test.traffic_mixes); standard_test only
        if not isinstance(options["mix"], str):
            raise TypeError(f"options['mix']: expected a string such as 'constant+random', "
                            f"got {type(options['mix']).__name__}")
        if p is not None:
            raise ValueError("options: give 'policy' or 'mix', not both")
        pin["mix"] = options["mix"]
    if options.get("standard_test"):
        pin["standard_test"] = True
    if options.get("episode_seed") is not None:
        pin["episode_seed"] = check_seed(options["episode_seed"], "options['episode_seed']")
    return pin


# this process's SUMO: who holds it (a weak reference), or None
_owner: Optional[weakref.ref] = None


def sumo_is_free() -> bool:
    """Whether this process's one SUMO is free for an in-process environment."""
    return _owner is None or _owner() is None


def claim_sumo(holder: Any) -> bool:
    """Takes this process's SUMO for `holder` if it is free; returns whether it did."""
    global _owner
    if not sumo_is_free():
        return False
    _owner = weakref.ref(holder)
    return True


def release_sumo(holder: Any) -> None:
    """Gives this process's SUMO back, if `holder` has it."""
    global _owner
    if _owner is not None and _owner() is holder:
        _owner = None


def make_core(holder: Any, worker: Optional[bool], **kwargs):
    """The core of an environment: in this process if its SUMO is free (and worker is not True),
    else in a worker process. worker=False insists on this process."""
    from ._worker import RemoteCore

    if worker is not True:
        if claim_sumo(holder):
            try:
                return _core.Core(**kwargs), False
            except BaseException:
                release_sumo(holder)
                raise
        if worker is False:
            raise RuntimeError("worker=False: this process's SUMO is taken by another environment "
                               "(libsumo runs one simulation per process); close that one first, "
                               "or let this one run in a worker process (worker=None)")
    return RemoteCore(kwargs), True
