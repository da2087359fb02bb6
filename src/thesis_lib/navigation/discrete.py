"""Claim C14 of thesis 001: continuous control against a discretised action set.

Chapter 1 of the thesis says continuous actions were chosen so as not to restrict the robot's
movements. The spec's check (sec. 9, C14, marked optional): a DQN over a 5 x 3 grid of (linear,
angular) velocities (:class:`thesis_lib.navigation.env.DiscreteActions`) in the same world, trained
for the same number of steps and from the same seed as the main laser run, and scored on the same
fixed E0 episodes as the ablations (:mod:`thesis_lib.navigation.ablation`).

The DQN is thesis 002's Algorithm 6 with a hard target network (:mod:`thesis_lib.rl.dqn`,
the "DQN-tgt" preset: Adam, Huber loss). Its settings follow the DDPG run where the two have a
counterpart (REC): hidden layers as wide as the profile's networks, the critic's learning rate
1e-3, gamma, the replay size, the batch, and a warm-up of pure exploration as long as DDPG's.
Epsilon then falls linearly to 0.05 over the run (ConvNetJS's schedule).
"""

from __future__ import annotations

import time
from dataclasses import MISSING, dataclass

import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.profiles import budget
from thesis_lib.core.runner import run_jobs
from thesis_lib.navigation import ablation as ab
from thesis_lib.navigation import experiments as nav
from thesis_lib.navigation.env import (
    DISCRETE_ANGULAR,
    DISCRETE_LINEAR,
    DiscreteActions,
    MaplessNavEnv,
    NavConfig,
    discrete_action_grid,
    suite,
)
from thesis_lib.rl.dqn import DQNConfig, greedy_policy, train_dqn


@dataclass(frozen=True)
class DiscreteRunConfig:
    """A DQN run on the discretised world, and the E0 episodes that score it (claim C14).

    The spec asks for a 5 x 3 grid of (linear, angular) velocities and leaves the levels open; they are
    in the action box's units (``linear`` in [0, 1], ``angular`` in [-1, 1]). ``env`` and ``dqn`` have
    no default: :func:`run_config` takes them from the main laser run.
    """

    env: NavConfig = setting(
        MISSING, "THESIS §5.2.3 / REC §3.6", "the main laser run's training world", instance=NavConfig
    )
    dqn: DQNConfig = setting(
        MISSING,
        "REC §9 (C14)",
        "thesis 002's DQN with a hard target network, with the DDPG run's counterparts (widths, learning "
        "rate, gamma, replay, batch, warm-up)",
        instance=DQNConfig,
    )
    linear: tuple[float, ...] = setting(
        DISCRETE_LINEAR,
        "REC §9 (C14)",
        "linear velocity levels of the grid (of v_max)",
        sequence=True,
        min_length=1,
        low=0.0,
        high=1.0,
    )
    angular: tuple[float, ...] = setting(
        DISCRETE_ANGULAR,
        "REC §9 (C14)",
        "angular velocity levels of the grid (of omega_max)",
        sequence=True,
        min_length=1,
        low=-1.0,
        high=1.0,
    )
    eval_episodes: int = setting(
        100,
        "REC §9 (C14)",
        "fixed E0 episodes that score the greedy policy (the ablations' count under the book profile)",
        integer=True,
        low=1,
    )
    label: str = setting(
        "DQN, 5 x 3 actions",
        "REC (the book's choice)",
        "the run's name in progress bars and tables",
        text=True,
    )

    def __post_init__(self) -> None:
        validate(self)


DiscreteRunConfig.__doc__ = parameters_docstring(DiscreteRunConfig)


def run_config(profile: str | None = None) -> DiscreteRunConfig:
    """The DQN counterpart of the main laser run under ``profile`` (its world, steps, widths, batch)."""
    base = ab.ablation_config("baseline", profile)
    agent = base.agent
    dqn = DQNConfig.dqn_tgt(
        "hard",
        hidden=(agent.net.width, agent.net.width),
        init="torch",
        gamma=agent.gamma,
        learning_rate=agent.critic_lr,
        total_steps=agent.total_steps,
        experience_size=agent.buffer_size,
        start_learn_threshold=agent.warmup,
        burnin=agent.warmup,
        batch_size=agent.batch_size,
    )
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
    e0 = nav.evaluate_policy(
        lambda obs: grid[choose(obs)],
        suite("E0", sensor=config.env.sensor),
        episodes=config.eval_episodes,
        seed=nav.EVAL_SEED,
    )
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
    return [
        {
            "action": i,
            "v (m/s)": round(float(v) * config.env.v_max, 6),
            "omega (rad/s)": round(float(w) * config.env.omega_max, 6),
        }
        for i, (v, w) in enumerate(grid)
    ]


# --- every agent of the Part on E0 (the conclusions' headline figure) ---------------------------------


def headline(profile: str | None = None) -> dict[str, list[nav.Evaluation]]:
    """Every agent the Part trains, on the same fixed E0 episodes: both agents' laser and depth runs
    (one evaluation per seed), the reactive controller, stable-baselines3's DDPG, every ablation but
    the baseline (the thesis-literal laser run itself) and the DQN of C14. Here, in the last of the
    Part's experiment modules, because it gathers them all (cached)."""
    suites, ablations = nav.suites(profile), ab.ablations(profile)
    labels = [nav.agent_label(agent, sensor) for agent in nav.AGENTS for sensor in nav.SENSORS]
    groups = {label: suites[(label, "E0")] for label in labels}
    groups[nav.controller_label("laser")] = suites[(nav.controller_label("laser"), "E0")]
    groups["SB3 DDPG"] = [nav.sb3_reference(profile).sb3.e0]
    groups.update(
        {
            name: evals
            for (name, suite), evals in ablations.evals.items()
            if suite == "E0" and name != "baseline"
        }
    )
    groups["DQN, 5 x 3 actions"] = [run.e0 for run in discrete_runs(profile)]
    return groups
