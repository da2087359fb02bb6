"""A reference line for :mod:`thesis_lib.navigation.ddpg`: stable-baselines3's DDPG or TD3 on the same env.

SB3's agents are plain MLPs (``net_arch = [width, width]`` for the actor and the critic, ReLU,
the action concatenated with the state at the critic's input), not the thesis's branchy networks
of Figs 5.3 and 5.4, and have no batch normalisation. They are a check that the task is learnable
by a standard, independently written implementation, not a reproduction of the thesis.

What differs from SB3's defaults (and why):

- one update per environment step (``train_freq=1``, ``gradient_steps=1``, Algorithm 1), a
  minibatch of 64, ``tau = 1e-3``, ``gamma = 0.99``, a 100,000-transition buffer and 1,000 warm-up
  steps, the :class:`~thesis_lib.navigation.ddpg.DDPGConfig` defaults; SB3 draws the warm-up
  actions uniformly from the action box;
- Gaussian exploration noise of standard deviation 0.2 *in action units* (the ``"gaussian"`` noise
  mode of :mod:`~thesis_lib.navigation.ddpg` at epsilon = 1, never decayed). SB3 adds its noise to
  the action rescaled to [-1, 1], so the standard deviation passed to it is
  ``0.2 * 2 / (high - low)`` per action (0.4 for ``v`` in [0, 1], 0.2 for ``omega`` in [-1, 1]);
- one learning rate for the actor and the critic (SB3's default 1e-3; the thesis-style agent
  uses 1e-4 for the actor).

TD3's own settings (two critics, policy delay 2, target-policy smoothing) are SB3's defaults.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from torch import nn

ALGOS: tuple[str, ...] = ("ddpg", "td3")
NOISE_SIGMA = 0.2  # action units, spec §3.4 (Table 5.1's sigma)

Policy = Callable[[np.ndarray], np.ndarray]


class EpisodeLog(gym.Wrapper):
    """Records, for every episode that ends, its return, length and outcome (``info["outcome"]``,
    else ``"terminated"``/``"truncated"``), and the global step at which it ended."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.rows: dict[str, list] = {
            key: [] for key in ("episode", "global_step", "steps", "return", "outcome")
        }
        self._steps = 0
        self._return = 0.0
        self._total = 0

    def reset(self, **kwargs: Any):
        self._steps, self._return = 0, 0.0
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        self._total += 1
        self._return += float(reward)
        if terminated or truncated:
            outcome = info.get("outcome")
            if outcome is None or outcome == "none":
                outcome = "terminated" if terminated else "truncated"
            for key, value in (
                ("episode", len(self.rows["episode"])),
                ("global_step", self._total),
                ("steps", self._steps),
                ("return", self._return),
                ("outcome", str(outcome)),
            ):
                self.rows[key].append(value)
        return obs, reward, terminated, truncated, info


def _mlp_actor(obs_dim: int, width: int, action_dim: int) -> nn.Sequential:
    """The layout of SB3's deterministic actor ``mu``: two ReLU layers and a tanh output."""
    return nn.Sequential(
        nn.Linear(obs_dim, width),
        nn.ReLU(),
        nn.Linear(width, width),
        nn.ReLU(),
        nn.Linear(width, action_dim),
        nn.Tanh(),
    )


@dataclasses.dataclass(frozen=True, eq=False)
class SB3Result:
    """What :func:`train_sb3` returns: plain data, picklable.

    Attributes
    ----------
    algo, seed, width, total_steps
        The run's settings.
    episodes
        Arrays ``episode``, ``global_step``, ``steps``, ``return``, ``outcome``, one entry per
        episode that ended during training.
    actor_state
        SB3's actor network (``policy.actor.mu``) ``state_dict`` as numpy arrays.
    action_low, action_high
        The env's action box; the actor's tanh output is rescaled to it.
    wall_time_s
        Seconds spent in :func:`train_sb3`.
    """

    algo: str
    seed: int
    width: int
    total_steps: int
    episodes: dict[str, np.ndarray]
    actor_state: dict[str, np.ndarray]
    action_low: np.ndarray
    action_high: np.ndarray
    wall_time_s: float

    def policy(self) -> Policy:
        """The deterministic policy ``(B, obs_dim)`` numpy -> ``(B, 2)`` numpy (SB3's ``predict`` with
        ``deterministic=True``: tanh output rescaled to the action box, clipped)."""
        obs_dim = self.actor_state["0.weight"].shape[1]
        actor = _mlp_actor(obs_dim, self.width, len(self.action_low))
        actor.load_state_dict({k: torch.from_numpy(np.array(v)) for k, v in self.actor_state.items()})
        actor.eval().requires_grad_(False)
        low, high = self.action_low, self.action_high

        def policy(obs: np.ndarray) -> np.ndarray:
            obs = np.asarray(obs, dtype=np.float32)
            if obs.ndim != 2 or obs.shape[1] != obs_dim:
                raise ValueError(f"obs must be a batch of shape (B, {obs_dim}), got shape {obs.shape}")
            with torch.inference_mode():
                scaled = actor(torch.from_numpy(obs)).numpy()
            return np.clip(low + 0.5 * (scaled + 1.0) * (high - low), low, high).astype(np.float32)

        return policy


def train_sb3(
    env: gym.Env,
    *,
    algo: str = "ddpg",
    total_steps: int,
    width: int,
    seed: int,
    learning_starts: int = 1000,
    batch_size: int = 64,
    gamma: float = 0.99,
    tau: float = 1e-3,
    learning_rate: float = 1e-3,
    buffer_size: int = 100_000,
    gradient_steps: int = 1,
) -> SB3Result:
    """Train SB3's DDPG or TD3 on ``env`` and return its episode log and deterministic policy.

    Parameters
    ----------
    env
        A gymnasium env with a ``Box`` observation and a ``Box`` action of shape ``(2,)`` (it is
        wrapped in :class:`EpisodeLog` and SB3's ``Monitor``; SB3 seeds its first reset).
    algo
        ``"ddpg"`` or ``"td3"``.
    total_steps
        Environment steps, >= 1.
    width
        Units of both hidden layers of the actor and the critic (``net_arch=[width, width]``).
    seed
        SB3's seed (torch, numpy, the env and the action space). Torch runs on one thread.
    learning_starts, batch_size, gamma, tau, learning_rate, buffer_size
        Passed to SB3 (see the module docstring for the defaults' sources).
    gradient_steps
        Gradient updates after each env step (SB3's ``gradient_steps`` with ``train_freq=1``; 1 is
        Algorithm 1's, 2 the working agent's replay ratio).
    """
    from stable_baselines3 import DDPG, TD3
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.noise import NormalActionNoise

    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    for name, value in (
        ("total_steps", total_steps),
        ("width", width),
        ("batch_size", batch_size),
        ("buffer_size", buffer_size),
        ("gradient_steps", gradient_steps),
    ):
        if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= 1):
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    if not (isinstance(learning_starts, (int, np.integer)) and learning_starts >= 0):
        raise ValueError(f"learning_starts must be an integer >= 0, got {learning_starts!r}")
    if not 0.0 <= gamma <= 1.0 or not 0.0 < tau <= 1.0 or not learning_rate > 0:
        raise ValueError(
            f"need gamma in [0, 1], tau in (0, 1], learning_rate > 0; got {gamma}, {tau}, {learning_rate}"
        )
    space = env.action_space
    if not (
        isinstance(space, gym.spaces.Box)
        and space.shape == (2,)
        and np.all(np.isfinite(space.low))
        and np.all(np.isfinite(space.high))
    ):
        raise ValueError(f"env.action_space must be a bounded Box of shape (2,), got {space}")
    start = time.perf_counter()
    torch.set_num_threads(1)
    low, high = space.low.astype(np.float32), space.high.astype(np.float32)
    sigma_scaled = NOISE_SIGMA * 2.0 / (high - low).astype(np.float64)  # SB3 adds noise in [-1, 1] units
    logged = EpisodeLog(env)
    cls = DDPG if algo == "ddpg" else TD3
    model = cls(
        "MlpPolicy",
        logged,
        learning_rate=learning_rate,
        buffer_size=int(buffer_size),
        learning_starts=int(learning_starts),
        batch_size=int(batch_size),
        tau=float(tau),
        gamma=float(gamma),
        train_freq=1,
        gradient_steps=int(gradient_steps),
        action_noise=NormalActionNoise(np.zeros(2), sigma_scaled),
        policy_kwargs=dict(net_arch=dict(pi=[int(width)] * 2, qf=[int(width)] * 2)),
        seed=int(seed),
        device="cpu",
        verbose=0,
    )
    model.set_logger(
        Logger(folder=None, output_formats=[])
    )  # SB3's default makes a /tmp/SB3-* folder per run
    model.learn(total_timesteps=int(total_steps), progress_bar=False)
    result = SB3Result(
        algo=algo,
        seed=int(seed),
        width=int(width),
        total_steps=int(total_steps),
        episodes={
            key: np.array(values, dtype=str if key == "outcome" else (float if key == "return" else np.int64))
            for key, values in logged.rows.items()
        },
        actor_state={k: v.detach().cpu().numpy().copy() for k, v in model.actor.mu.state_dict().items()},
        action_low=low,
        action_high=high,
        wall_time_s=math.nan,
    )
    # the rebuilt policy must agree with SB3's own deterministic predict on stored states
    n_stored = model.replay_buffer.size()
    probe = model.replay_buffer.observations[: min(n_stored, 64), 0].reshape(-1, *env.observation_space.shape)
    if len(probe):
        expected, _ = model.predict(probe, deterministic=True)
        if not np.allclose(result.policy()(probe), expected, atol=1e-5):
            raise RuntimeError(
                "the rebuilt SB3 actor disagrees with model.predict (SB3's actor layout changed?)"
            )
    return dataclasses.replace(result, wall_time_s=time.perf_counter() - start)
