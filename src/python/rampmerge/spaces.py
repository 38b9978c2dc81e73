"""Observation and action spaces without a hard dependency on gymnasium.

When ``gymnasium`` is importable, :func:`box` returns a real ``gymnasium.spaces.Box``. Otherwise it
returns :class:`Box`, a small class with the same attributes and methods that the environments'
users rely on: ``shape``, ``dtype``, ``low``, ``high``, ``sample()``, ``contains()`` (and ``in``)
and ``seed()``.
"""
from __future__ import annotations

import importlib
from typing import Any, Optional, Sequence

import numpy as np


class Box:
    """A box in R^n: every value within [low, high], of one dtype (gymnasium.spaces.Box's subset)."""

    def __init__(self, low: Any, high: Any, shape: Optional[Sequence[int]] = None,
                 dtype: Any = np.float32, seed: Optional[int] = None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low)
        self.shape = tuple(int(s) for s in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        if np.any(self.low > self.high):
            raise ValueError(f"Box: low {self.low} is above high {self.high}")
        self._np_random: Optional[np.random.Generator] = None
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self) -> np.random.Generator:
        """The generator sample() draws from (seeded by seed(), else from fresh entropy)."""
        if self._np_random is None:
            self.seed(None)
        return self._np_random

    def seed(self, seed: Optional[int] = None) -> list:
        """Seeds sample(); returns the seed as a one-element list (as gymnasium does)."""
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self) -> np.ndarray:
        """A uniform draw from the box."""
        u = self.np_random.uniform(self.low.astype(np.float64), self.high.astype(np.float64),
                                   size=self.shape)
        return np.clip(u.astype(self.dtype), self.low, self.high)

    def contains(self, x: Any) -> bool:
        """Whether x has the box's shape, a castable dtype and lies within [low, high]."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __contains__(self, x: Any) -> bool:
        return self.contains(x)

    def is_bounded(self, manner: str = "both") -> bool:
        """True: every dimension is finite on both sides."""
        return bool(np.all(np.isfinite(self.low)) and np.all(np.isfinite(self.high)))

    def __repr__(self) -> str:
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other: Any) -> bool:
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))


def gymnasium_spaces():
    """gymnasium.spaces if gymnasium is importable, else None."""
    try:
        return importlib.import_module("gymnasium.spaces")
    except ImportError:
        return None


def box(low: float, high: float, shape: Sequence[int], dtype: Any = np.float32):
    """A gymnasium.spaces.Box when gymnasium is importable, else our Box."""
    spaces = gymnasium_spaces()
    cls = spaces.Box if spaces is not None else Box
    return cls(low=np.full(tuple(shape), low, dtype=dtype), high=np.full(tuple(shape), high, dtype=dtype),
               shape=tuple(shape), dtype=dtype)
