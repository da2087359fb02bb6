"""Seeding helpers: the same seed gives the same numbers, bit for bit, on the same machine.

Every stochastic function of the library takes ``seed`` (an int, a ``numpy.random.SeedSequence``
or a ``numpy.random.Generator``); independent streams for repetitions come from
:func:`spawn_seeds`, never from ``seed + i``.
"""

from __future__ import annotations

import random

import numpy as np

SeedLike = int | np.random.SeedSequence | np.random.Generator


def make_rng(seed: SeedLike) -> np.random.Generator:
    """A ``numpy.random.Generator`` from ``seed``; a Generator is returned unchanged."""
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None:
        raise ValueError(
            "seed must be given (an int, SeedSequence or Generator): results must be reproducible"
        )
    return np.random.default_rng(seed)


def spawn_seeds(seed: int, n: int) -> list[int]:
    """``n`` statistically independent integer seeds derived from ``seed`` (via ``SeedSequence.spawn``)."""
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    children = np.random.SeedSequence(seed).spawn(n)
    return [int(child.generate_state(1, dtype=np.uint32)[0]) for child in children]


def seed_everything(seed: int) -> None:
    """Seed Python's ``random`` and, when it is installed, torch (one thread per process)."""
    random.seed(seed)
    try:
        import torch
    except ImportError:  # torch is only needed by the deep-RL Parts
        return
    torch.manual_seed(seed)
    torch.set_num_threads(1)
