"""Fixed-seed episodes of a deterministic batch policy, several environments stepped in lockstep.

Evaluating a policy means many complete episodes, each from ``env.reset(seed=s)``. Playing them one
after the other calls the policy once per step on a batch of one, and for a small network that call
costs more than the environment step. Here ``len(envs)`` episodes run side by side ("lanes"): at
each step the policy is called once on the observations of every running episode, and a lane whose
episode ends starts the next seed. Each episode is still determined by its seed alone, so the
episodes do not depend on the number of lanes (up to the policy's floating-point batch effects:
a network evaluated on a batch of 64 and on a batch of 1 may differ in the last bit).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

#: A deterministic policy on a batch: ``(B, obs_dim)`` float32 -> ``(B, action_dim)``.
BatchPolicy = Callable[[np.ndarray], np.ndarray]
#: Called after every step as ``on_step(episode_index, action, reward, info)`` (the clipped action).
StepHook = Callable[[int, np.ndarray, float, dict], None]


def env_list(envs: gym.Env | Sequence[gym.Env] | None) -> list[gym.Env]:
    """``envs`` as a list: one env becomes a list of one, ``None`` an empty list."""
    if envs is None:
        return []
    return [envs] if isinstance(envs, gym.Env) else list(envs)


@dataclass(frozen=True)
class Episode:
    """One finished episode: its seed, the ``info`` of its reset and of its last step, and totals."""

    seed: int
    reset_info: dict
    final_info: dict
    steps: int
    total_reward: float
    terminated: bool
    truncated: bool


def run_episodes(
    policy: BatchPolicy,
    envs: gym.Env | Sequence[gym.Env],
    seeds: Sequence[int],
    *,
    reset_options: dict | None = None,
    on_step: StepHook | None = None,
) -> list[Episode]:
    """Play one episode per seed with ``policy``, ``len(envs)`` at a time; episodes in ``seeds`` order.

    Actions are clipped to the first env's ``action_space`` (a ``Box``); every env must share it.
    ``reset_options`` is passed to every ``reset``. ``on_step`` sees every step of every episode
    (the episode's index in ``seeds``, the executed action, the reward, the step's ``info``).
    """
    envs = env_list(envs)
    if not envs:
        raise ValueError("envs must hold at least one environment")
    space = envs[0].action_space
    if not isinstance(space, gym.spaces.Box) or any(env.action_space != space for env in envs[1:]):
        raise ValueError(
            f"every env needs the same Box action space, got {[env.action_space for env in envs]}"
        )
    low, high = space.low.astype(np.float32), space.high.astype(np.float32)
    pending = iter(enumerate(int(s) for s in seeds))
    episodes: dict[int, Episode] = {}
    running: dict[int, list] = {}  # lane -> [episode index, seed, reset info, obs, steps, total reward]

    def start(lane: int) -> None:
        job = next(pending, None)
        if job is None:
            running.pop(lane, None)
            return
        index, seed = job
        obs, info = envs[lane].reset(seed=seed, options=reset_options)
        running[lane] = [index, seed, info, np.asarray(obs, dtype=np.float32), 0, 0.0]

    for lane in range(len(envs)):
        start(lane)
    while running:
        lanes = sorted(running)
        actions = np.asarray(policy(np.stack([running[lane][3] for lane in lanes])), dtype=np.float32)
        if actions.shape != (len(lanes), *space.shape):
            raise ValueError(
                f"policy returned shape {actions.shape} for {len(lanes)} observations, "
                f"expected {(len(lanes), *space.shape)}"
            )
        for lane, action in zip(lanes, np.clip(actions, low, high)):
            state = running[lane]
            obs, reward, terminated, truncated, info = envs[lane].step(action)
            state[3], state[4], state[5] = (
                np.asarray(obs, dtype=np.float32),
                state[4] + 1,
                state[5] + float(reward),
            )
            if on_step is not None:
                on_step(state[0], action, float(reward), info)
            if terminated or truncated:
                episodes[state[0]] = Episode(
                    state[1], state[2], info, state[4], state[5], bool(terminated), bool(truncated)
                )
                start(lane)
    return [episodes[index] for index in range(len(episodes))]
