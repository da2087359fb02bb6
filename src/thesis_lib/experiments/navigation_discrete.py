"""Claim C14 of thesis 001: continuous control against a discretised action set.

Chapter 1 of the thesis says continuous actions were chosen so as not to restrict the robot's
movements. The spec's check (sec. 9, C14, marked optional): a DQN over a 5 x 3 grid of (linear,
angular) velocities (:class:`thesis_lib.envs.navigation.DiscreteActions`) in the same world, trained
for the same number of steps and from the same seed as the main laser run, and scored on the same
fixed E0 episodes as the ablations (:mod:`navigation_ablation`).

The DQN is thesis 002's Algorithm 6 with a hard target network (:mod:`thesis_lib.algorithms.dqn`,
the "DQN-tgt" preset: Adam, Huber loss). Its settings follow the DDPG run where the two have a
counterpart (REC): hidden layers as wide as the profile's networks, the critic's learning rate
1e-3, gamma, the replay size, the batch, and a warm-up of pure exploration as long as DDPG's.
Epsilon then falls linearly to 0.05 over the run (ConvNetJS's schedule).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from thesis_lib.algorithms.dqn import DQNConfig, greedy_policy, train_dqn
from thesis_lib.envs.navigation import DISCRETE_ANGULAR, DISCRETE_LINEAR, DiscreteActions, MaplessNavEnv, \
    NavConfig, discrete_action_grid, suite
from thesis_lib.experiments import navigation as nav
from thesis_lib.experiments import navigation_ablation as ab
from thesis_lib.profiles import budget
from thesis_lib.runner import run_jobs


@dataclass(frozen=True)
class DiscreteRunConfig:
    """A DQN run on the discretised world, and the E0 episodes that score it."""

    env: NavConfig
    dqn: DQNConfig
    linear: tuple[float, ...] = DISCRETE_LINEAR
    angular: tuple[float, ...] = DISCRETE_ANGULAR
    eval_episodes: int = 100
    label: str = "DQN, 5 x 3 actions"


def run_config(profile: str | None = None) -> DiscreteRunConfig:
    """The DQN counterpart of the main laser run under ``profile`` (its world, steps, widths, batch)."""
    base = ab.ablation_config("baseline", profile)
    agent = base.agent
    dqn = DQNConfig.dqn_tgt("hard", hidden=(agent.net.width, agent.net.width), init="torch", gamma=agent.gamma,
                            learning_rate=agent.critic_lr, total_steps=agent.total_steps,
                            experience_size=agent.buffer_size, start_learn_threshold=agent.warmup,
                            burnin=agent.warmup, batch_size=agent.batch_size)
    return DiscreteRunConfig(base.env, dqn, eval_episodes=budget("navigation", profile)["sweep_episodes"])


@dataclass(frozen=True)
class DiscreteRun:
    """The trained DQN's greedy policy on the E0 episodes, and its training log."""

    config: DiscreteRunConfig
    seed: int
    e0: nav.Evaluation
    episode_returns: np.ndarray
    wall_time_s: float


def dqn_run(config: DiscreteRunConfig, seed: int) -> DiscreteRun:
    """Train DQN on the discretised world from ``seed``, then play its greedy policy on the fixed E0
    episodes (continuous actions: the grid's row for each chosen index)."""
    start = time.perf_counter()
    grid = discrete_action_grid(config.linear, config.angular)
    env = DiscreteActions(MaplessNavEnv(config.env), grid)
    result = train_dqn(env, config.dqn, seed=seed, progress_desc=f"{config.label} (seed {seed})")
    choose = greedy_policy(result.network.eval())
    e0 = nav.evaluate_policy(lambda obs: grid[choose(obs)], suite("E0", sensor=config.env.sensor),
                             episodes=config.eval_episodes, seed=nav.EVAL_SEED)
    return DiscreteRun(config, seed, e0, result.episode_returns, time.perf_counter() - start)


def jobs(profile: str | None = None) -> list[tuple[DiscreteRunConfig, int]]:
    """One DQN run per ablation seed: the seeds of the DDPG baseline it is compared with."""
    return [(run_config(profile), seed) for seed in ab.ablation_seeds(profile)]


def discrete_runs(profile: str | None = None) -> list[DiscreteRun]:
    """The DQN runs of C14 (cached)."""
    return run_jobs(dqn_run, jobs(profile), desc="DQN, discrete actions")


def grid_table(config: DiscreteRunConfig) -> list[dict[str, float]]:
    """The action grid in physical units (m/s, rad/s) of ``config.env``."""
    grid = discrete_action_grid(config.linear, config.angular)
    return [{"action": i, "v (m/s)": round(float(v) * config.env.v_max, 6),
             "omega (rad/s)": round(float(w) * config.env.omega_max, 6)} for i, (v, w) in enumerate(grid)]
