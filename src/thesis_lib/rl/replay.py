"""The experience-replay buffer of DQN (thesis 002, Algorithm 6, lines 2, 8 and 9; spec §4.6) and
of DDPG (thesis 001, sec. 4.2.1.1 and Algorithm 1; navigation spec §2).

Transitions ``(s, a, r, s', terminal)`` (thesis 001, eq. 4.3) live in preallocated numpy arrays.
An action is a discrete index (``action_dim=None``, DQN) or a float32 vector of ``action_dim``
numbers (DDPG's continuous ``[v, omega]``). Until the buffer is full,
each new transition takes the next free slot. Once it is full, a new transition overwrites

- a uniformly random slot (``replacement="random"``): what ConvNetJS ``deepqlearn``, the DeepTraffic
  brain, does. A stored transition then survives a new one with probability ``1 - 1/N``, so the
  buffer holds a geometrically aged sample of the whole past, not just the last ``N`` steps;
- the oldest slot (``replacement="fifo"``): the ring buffer of most DQN implementations, and the
  thesis 001 rule ("when the replay buffer is full the oldest samples is discarded").

Minibatches are drawn uniformly *with* replacement (ConvNetJS draws each of its 64 samples
independently), which makes the drawn data "closer to i.i.d." (thesis 002, sec. 2.5.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REPLACEMENTS: tuple[str, ...] = ("random", "fifo")


def _is_positive_int(value: object) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= 1


@dataclass(frozen=True)
class Batch:
    """A minibatch of ``n`` transitions, one row per transition.

    Attributes
    ----------
    obs, next_obs
        ``(n, obs_dim)`` float32 arrays: ``s_j`` and ``s_{j+1}``.
    actions
        ``a_j``: an ``(n,)`` int64 array of discrete actions, or an ``(n, action_dim)`` float32 array
        of continuous ones.
    rewards
        ``(n,)`` float32 array: ``r_j``.
    terminal
        ``(n,)`` bool array: whether ``s_{j+1}`` is terminal (then the target is ``r_j`` alone).
        A transition cut by a time limit is *not* terminal.
    """

    obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_obs: np.ndarray
    terminal: np.ndarray

    def __len__(self) -> int:
        return len(self.actions)


class ReplayBuffer:
    """A replay memory ``D`` of at most ``capacity`` transitions (Algorithm 6 of thesis 002).

    Parameters
    ----------
    capacity
        The size ``N`` of ``D`` (ConvNetJS ``experience_size``), at least 1.
    obs_dim
        Length of an observation vector, at least 1.
    rng
        The generator used for random-slot replacement and for sampling.
    replacement
        Which slot a new transition overwrites once the buffer is full: ``"random"`` (a uniformly
        random one, as in ConvNetJS ``deepqlearn``) or ``"fifo"`` (the oldest).
    action_dim
        ``None`` (the default): actions are discrete indices, stored as int64. An integer >= 1:
        actions are continuous vectors of that length, stored as float32.
    """

    def __init__(
        self,
        capacity: int,
        obs_dim: int,
        *,
        rng: np.random.Generator,
        replacement: str = "random",
        action_dim: int | None = None,
    ) -> None:
        for name, value in (("capacity", capacity), ("obs_dim", obs_dim)):
            if not _is_positive_int(value):
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if action_dim is not None and not _is_positive_int(action_dim):
            raise ValueError(
                f"action_dim must be None (discrete actions) or an integer >= 1, got {action_dim!r}"
            )
        if replacement not in REPLACEMENTS:
            raise ValueError(f"replacement must be one of {REPLACEMENTS}, got {replacement!r}")
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        self.capacity = int(capacity)
        self.obs_dim = int(obs_dim)
        self.replacement = replacement
        self.action_dim = None if action_dim is None else int(action_dim)
        self._rng = rng
        self._obs = np.zeros((self.capacity, self.obs_dim), dtype=np.float32)
        self._next_obs = np.zeros((self.capacity, self.obs_dim), dtype=np.float32)
        if self.action_dim is None:
            self._actions = np.zeros(self.capacity, dtype=np.int64)
        else:
            self._actions = np.zeros((self.capacity, self.action_dim), dtype=np.float32)
        self._rewards = np.zeros(self.capacity, dtype=np.float32)
        self._terminal = np.zeros(self.capacity, dtype=bool)
        self._size = 0
        self._n_added = 0  # transitions ever added; the oldest slot of a full fifo buffer is n_added % N

    def __len__(self) -> int:
        return self._size

    @property
    def n_added(self) -> int:
        """How many transitions were ever added (some may have been overwritten)."""
        return self._n_added

    def add(
        self, obs: np.ndarray, action: int | np.ndarray, reward: float, next_obs: np.ndarray, terminal: bool
    ) -> int:
        """Store the transition ``(s, a, r, s', terminal)``; return the slot it was written to.

        ``action`` is an int for a discrete buffer, an ``(action_dim,)`` vector for a continuous one.
        """
        obs = np.asarray(obs, dtype=np.float32)
        next_obs = np.asarray(next_obs, dtype=np.float32)
        if obs.shape != (self.obs_dim,) or next_obs.shape != (self.obs_dim,):
            raise ValueError(
                f"obs and next_obs must have shape ({self.obs_dim},), got {obs.shape} and {next_obs.shape}"
            )
        if self.action_dim is not None and np.shape(action) != (self.action_dim,):
            raise ValueError(f"action must have shape ({self.action_dim},), got {np.shape(action)}")
        if self._size < self.capacity:
            slot = self._size
            self._size += 1
        elif self.replacement == "random":
            slot = int(self._rng.integers(self.capacity))
        else:
            slot = self._n_added % self.capacity
        self._obs[slot] = obs
        self._actions[slot] = action
        self._rewards[slot] = reward
        self._next_obs[slot] = next_obs
        self._terminal[slot] = terminal
        self._n_added += 1
        return slot

    def sample(self, n: int) -> Batch:
        """``n`` transitions drawn uniformly with replacement from the stored ones (copies)."""
        if not _is_positive_int(n):
            raise ValueError(f"n must be an integer >= 1, got {n!r}")
        if self._size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        return self._rows(self._rng.integers(self._size, size=int(n)))

    def contents(self) -> Batch:
        """Every stored transition, in slot order (copies)."""
        return self._rows(np.arange(self._size))

    def _rows(self, idx: np.ndarray) -> Batch:
        return Batch(
            self._obs[idx], self._actions[idx], self._rewards[idx], self._next_obs[idx], self._terminal[idx]
        )
