"""rampmerge from Python: the on-ramp merge with SUMO in the loop (docs/python.md).

    import rampmerge
    env = rampmerge.parallel_env(config="configs/three_vehicle.toml", seed=1)
    obs, infos = env.reset()
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({a: 0.0 for a in env.agents})

- parallel_env(): every controllable vehicle, PettingZoo's Parallel API
- gym_env(): the ego alone, Gymnasium's Env API
- vector_env(n): n ego environments in n worker processes, batched numpy arrays
- load_policy(): a trained network of a checkpoint
- standard_test(): the standard test, summary.json as a dict
"""
from __future__ import annotations

import os as _os

_os.environ.setdefault("SUMO_HOME", "/usr/share/sumo")

from . import _core, spaces  # noqa: E402
from ._errors import CheckpointError, ConfigError, Error, NetworkError, SumoError  # noqa: E402
from ._evaluation import Policy, load_policy, standard_test  # noqa: E402
from ._gym import GymEnv  # noqa: E402
from ._parallel import ParallelEnv  # noqa: E402
from ._vector import VectorEnv  # noqa: E402
from ._worker import WorkerError  # noqa: E402
from ._common import DEFAULT_CONFIG as _DEFAULT_CONFIG  # noqa: E402

__version__ = _core.__version__


def parallel_env(config=_DEFAULT_CONFIG, seed=None, traffic_policy=None,
                 max_steps=None, **kwargs) -> ParallelEnv:
    """The merge scene for every controllable vehicle (PettingZoo Parallel API); see ParallelEnv.

    traffic_policy: None (the config's sampling.traffic_policies; reactive traffic are agents),
    "constant", "random", "mixed" (constant or random per vehicle, as rampmerge simulate), or a
    list. More keywords: traffic_checkpoint, render_mode, overrides, worker.
    """
    return ParallelEnv(config=config, seed=seed, traffic_policy=traffic_policy,
                       max_steps=max_steps, **kwargs)


def gym_env(config=_DEFAULT_CONFIG, seed=None, traffic_policy="mixed",
            **kwargs) -> GymEnv:
    """The ego alone (Gymnasium Env API); see GymEnv. More keywords: traffic_checkpoint,
    max_steps, front_merge_policy, render_mode, overrides, worker."""
    return GymEnv(config=config, seed=seed, traffic_policy=traffic_policy, **kwargs)


def vector_env(n, config=_DEFAULT_CONFIG, seed=None, traffic_policy="mixed",
               **kwargs) -> VectorEnv:
    """n ego environments stepped together: environment 0 in this process when its SUMO is free,
    every other one in a worker process; see VectorEnv. More keywords: traffic_checkpoint,
    max_steps, front_merge_policy, overrides, worker (True: every environment in a worker),
    spin_us."""
    return VectorEnv(n, config=config, seed=seed, traffic_policy=traffic_policy, **kwargs)


__all__ = ["parallel_env", "gym_env", "vector_env", "load_policy", "standard_test",
           "ParallelEnv", "GymEnv", "VectorEnv", "Policy", "spaces", "Error", "ConfigError",
           "NetworkError", "CheckpointError", "SumoError", "WorkerError"]
