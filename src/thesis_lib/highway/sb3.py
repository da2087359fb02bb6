"""DeepTraffic roads as a stable-baselines3 ``VecEnv``, so that SB3's agents train on the batched simulator.

SB3 has its own vector-env interface (``step_async`` / ``step_wait``, ``dones``, a list of info
dicts with ``terminal_observation``); this adapter exposes :class:`DeepTrafficVectorEnv` through it.
Every episode ends in a truncation (the end of the run), which SB3 bootstraps through
``TimeLimit.truncated``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from thesis_lib.highway.env import DeepTrafficVectorEnv


class DeepTrafficSB3VecEnv(VecEnv):
    """``num_envs`` DeepTraffic roads for SB3; ``settings`` are :class:`DeepTrafficConfig` fields."""

    def __init__(self, num_envs: int, *, seed: int, **settings: Any) -> None:
        self.roads = DeepTrafficVectorEnv(num_envs, **settings)
        super().__init__(num_envs, self.roads.single_observation_space, self.roads.single_action_space)
        self._next_seed: int | None = seed
        self._actions = np.zeros(num_envs, dtype=np.int64)

    def reset(self) -> np.ndarray:
        obs, _ = self.roads.reset(seed=self._next_seed)
        self._next_seed = None
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.int64).reshape(self.num_envs)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.roads.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.nonzero(dones)[0]:
            infos[i] = {
                "terminal_observation": info["final_obs"][i],
                "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
            }
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: None | int | Sequence[int] = None) -> list[Any]:
        return [getattr(self.roads, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: None | int | Sequence[int] = None) -> None:
        setattr(self.roads, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        raise AttributeError(f"the DeepTraffic roads share one simulator; it has no per-road {method_name!r}")

    def env_is_wrapped(self, wrapper_class: type, indices: None | int | Sequence[int] = None) -> list[bool]:
        return [False] * len(self._get_indices(indices))
