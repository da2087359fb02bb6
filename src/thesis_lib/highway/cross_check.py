"""The highway-env cross-check of Part III: FQI and DQN on ``highway-fast-v0`` with speed as the reward.

DeepTraffic is a game; highway-env {cite}`leurent2018highway` is a second, independent driving simulator
with other semantics: IDM traffic, vehicles that can collide (there is no safety system), a crash ends
the episode. Running the same two learners there shows which conclusions depend on the game.

The set-up mirrors DeepTraffic (spec sec. 3.4, track B; every value REC): an ego-centred occupancy grid of
the three lanes (presence and relative speed of the cars, 60 m ahead and 20 m behind in 5 m cells) plus
the ego's speed and lane; decisions at 2 Hz (DeepTraffic decides every 0.45 s); the reward is the forward
speed in mph. A crash is terminal, and the score of an episode is its mean speed with the steps after a
crash counted as 0 mph, so crashing costs what it would cost a driver; the crash rate is reported apart.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import gymnasium as gym
import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.profiles import budget
from thesis_lib.core.runner import run_jobs
from thesis_lib.highway.deeptraffic import NOOP, fixed_policy
from thesis_lib.highway.experiments import GreedyQ, baselines, dqn_experiment, fqi_experiment
from thesis_lib.highway.fqi import Transitions, fitted_q_iteration
from thesis_lib.highway.trees import fqi_regressors
from thesis_lib.rl import dqn as dqn_lib

NOTEBOOK = "notebooks/highway/highway_env.md"
BASE_SEED = 2021
MPH_PER_MS = 2.23694
#: DeepTraffic action (noop, accelerate, decelerate, left, right) -> highway-env's DiscreteMetaAction
#: (0 lane left, 1 idle, 2 lane right, 3 faster, 4 slower).
DEEPTRAFFIC_TO_HIGHWAY = {0: 1, 1: 3, 2: 4, 3: 0, 4: 2}
IDLE = DEEPTRAFFIC_TO_HIGHWAY[NOOP]


@dataclass(frozen=True)
class HighwayEnvConfig:
    """The cross-check's settings (spec sec. 3.4, track B): highway-env's defaults (EXT) and this book's
    mirror of DeepTraffic (REC); the class defaults are the thesis profile's sizes, and the profile's
    budget replaces them (:func:`cross_check_config`). Each field carries its provenance."""

    env_id: str = setting(
        "highway-fast-v0",
        "REC §3.4",
        "the highway-env 1.12.1 environment (EXT: 3 lanes, 20 vehicles, simulation at 5 Hz)",
        text=True,
    )
    policy_frequency: int = setting(
        2,
        "REC §3.4",
        "decisions per second (about DeepTraffic's one every 0.45 s)",
        integer=True,
        low=1,
        high=1000,
    )
    duration: int = setting(
        30,
        "EXT §3.4",
        "episode length [s] (highway-fast-v0's default): 60 decisions at 2 Hz",
        integer=True,
        low=1,
        high=100_000,
    )
    grid_ahead_m: float = setting(
        60.0,
        "REC §3.4: the book's choice",
        "reach of the occupancy grid ahead of the ego [m]",
        low=0.0,
        high=10_000.0,
        low_open=True,
    )
    grid_behind_m: float = setting(
        20.0,
        "REC §3.4: the book's choice",
        "reach of the occupancy grid behind the ego [m]",
        low=0.0,
        high=10_000.0,
    )
    grid_step_m: float = setting(
        5.0, "REC §3.4: the book's choice", "length of a grid cell [m]", low=0.0, high=1000.0, low_open=True
    )
    gamma: float = setting(
        0.9,
        "REC §4.4",
        "discount factor of both learners, FQI's on DeepTraffic",
        low=0.0,
        high=1.0,
        high_open=True,
    )
    transitions: int = setting(
        20_000,
        "REC §4.8",
        "transitions of the random batch for FQI (the profile's budget)",
        integer=True,
        low=1,
    )
    fqi_iterations: int = setting(
        30, "REC §4.4", "FQI iterations (the profile's budget)", integer=True, low=1
    )
    n_trees: int = setting(50, "REC §4.4", "extra-trees of FQI", integer=True, low=1)
    min_samples_split: int = setting(
        5, "REC §4.4", "n_min of the extra-trees (the book profile's)", integer=True, low=2
    )
    dqn_steps: int = setting(
        20_000, "REC §4.8", "transitions of DQN training (the profile's budget)", integer=True, low=1
    )
    episodes: int = setting(
        50, "REC §3.4", "scored episodes per policy (the profile's budget)", integer=True, low=1
    )

    def __post_init__(self) -> None:
        validate(self)

    @property
    def steps_per_episode(self) -> int:
        return self.duration * self.policy_frequency


HighwayEnvConfig.__doc__ = parameters_docstring(HighwayEnvConfig)


class SpeedReward(gym.Wrapper):
    """Reward = the ego's forward speed in mph; the observation is the flattened grid, then speed and lane."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        size = int(np.prod(env.observation_space.shape)) + 2
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (size,), np.float32)

    def _observe(self, grid: np.ndarray) -> np.ndarray:
        vehicle = self.env.unwrapped.vehicle
        extra = [vehicle.speed * MPH_PER_MS, float(vehicle.lane_index[2])]
        return np.concatenate([np.nan_to_num(np.asarray(grid, np.float32)).ravel(), extra]).astype(np.float32)

    def reset(self, **kwargs):
        grid, info = self.env.reset(**kwargs)
        return self._observe(grid), info

    def step(self, action):
        grid, _, terminated, truncated, info = self.env.step(int(action))
        vehicle = self.env.unwrapped.vehicle
        forward = float(vehicle.speed * np.cos(vehicle.heading)) * MPH_PER_MS
        return self._observe(grid), forward, terminated, truncated, info


def make_env(config: HighwayEnvConfig) -> gym.Env:
    """``highway-fast-v0`` configured as DeepTraffic's analogue (see the module docstring)."""
    import highway_env  # noqa: F401  (registers the environments)

    grid = {
        "type": "OccupancyGrid",
        "features": ["presence", "vx"],
        "absolute": False,
        "grid_size": [[-config.grid_behind_m, config.grid_ahead_m], [-6.0, 6.0]],
        "grid_step": [config.grid_step_m, 4.0],
        "align_to_vehicle_axes": True,
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = gym.make(
            config.env_id,
            config={
                "observation": grid,
                "policy_frequency": config.policy_frequency,
                "duration": config.duration,
            },
        )
    return SpeedReward(env)


def run_episodes(
    policy, config: HighwayEnvConfig, *, episodes: int, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Per-episode mean speed (mph; steps after a crash count 0) and crash flags."""
    env = make_env(config)
    speeds, crashes = [], []
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed + episode)
        total, crashed = 0.0, False
        for _ in range(config.steps_per_episode):
            obs, reward, terminated, truncated, info = env.step(int(np.asarray(policy(obs[None]))[0]))
            total += reward
            if terminated or truncated:
                crashed = bool(info.get("crashed", False))
                break
        speeds.append(total / config.steps_per_episode)
        crashes.append(crashed)
    return np.array(speeds), np.array(crashes)


def collect_random(config: HighwayEnvConfig, seed: int) -> Transitions:
    """A batch of ``config.transitions`` transitions of the uniform random policy; crashes are terminal."""
    env = make_env(config)
    rng = np.random.default_rng(seed)
    rows: list[tuple] = []
    obs, _ = env.reset(seed=seed)
    episode = 0
    while len(rows) < config.transitions:
        action = int(rng.integers(5))
        next_obs, reward, terminated, truncated, _ = env.step(action)
        rows.append((obs, action, reward, next_obs, terminated))
        obs = next_obs
        if terminated or truncated:
            episode += 1
            obs, _ = env.reset(seed=seed + episode)
    states, actions, rewards, next_states, terminal = map(np.array, zip(*rows))
    return Transitions(
        states.astype(np.float32),
        actions.astype(np.int64),
        rewards.astype(float),
        next_states.astype(np.float32),
        terminal.astype(bool),
    )


@dataclass(frozen=True)
class PolicyScore:
    mph: np.ndarray  # per-episode mean speed
    crashed: np.ndarray


@dataclass(frozen=True)
class Job:
    config: HighwayEnvConfig
    learner: str  # "fqi", "dqn" or "baselines"


def _scaled(env: gym.Env) -> gym.Env:
    """mph / 20 for the network's loss (DeepTraffic's DQN, too, learns from a reward of order 1)."""
    return gym.wrappers.TransformReward(env, lambda r: r / 20.0)


def cross_check_run(job: Job, seed: int) -> dict[str, PolicyScore]:
    """One learner (or the baselines) trained and scored on highway-env."""
    config = job.config
    score = lambda policy: PolicyScore(
        *run_episodes(policy, config, episodes=config.episodes, seed=seed + 10_000)
    )
    if job.learner == "baselines":
        return {
            "idle": score(lambda obs: np.full(len(obs), IDLE)),
            "random": score(fixed_policy("random", seed=seed)),
        }
    if job.learner == "fqi":
        batch = collect_random(config, seed)
        regressors = fqi_regressors(
            "extra-trees",
            n_estimators=config.n_trees,
            min_samples_split=config.min_samples_split,
            random_state=seed,
        )
        result = fitted_q_iteration(
            batch, regressors, n_actions=5, gamma=config.gamma, n_iterations=config.fqi_iterations
        )
        return {"FQI": score(GreedyQ(result.q_function))}
    agent = replace(
        dqn_lib.DQN_TGT,
        total_steps=config.dqn_steps,
        gamma=config.gamma,
        burnin=config.dqn_steps // 5,
        start_learn_threshold=min(1_000, config.dqn_steps // 5),
        experience_size=config.dqn_steps,
        sync_every=max(config.dqn_steps // 20, 10),
    )
    result = dqn_lib.train_dqn(
        _scaled(make_env(config)), agent, seed=seed, progress_desc="DQN on highway-env"
    )
    return {"DQN": score(dqn_lib.greedy_policy(result.network))}


@dataclass(frozen=True)
class CrossCheck:
    highway_env: dict[str, PolicyScore]
    deeptraffic: dict[str, float]  # the same learners and baselines on DeepTraffic (mean mph)
    config: HighwayEnvConfig


def cross_check_config(profile: str | None = None) -> HighwayEnvConfig:
    b = budget("highway", profile)
    return HighwayEnvConfig(
        transitions=b["highway_env_transitions"],
        fqi_iterations=b["highway_env_fqi_iterations"],
        dqn_steps=b["highway_env_dqn_steps"],
        episodes=b["highway_env_episodes"],
    )


def jobs(profile: str | None = None) -> list[tuple[Job, int]]:
    """One job per learner (FQI, DQN) and one for the baselines."""
    return [(Job(cross_check_config(profile), learner), BASE_SEED) for learner in ("fqi", "dqn", "baselines")]


def cross_check(profile: str | None = None) -> CrossCheck:
    """FQI, DQN and the baselines on highway-env (a job each, in parallel), beside DeepTraffic's numbers."""
    config = cross_check_config(profile)
    parts = run_jobs(cross_check_run, jobs(profile), desc="highway-env")
    scores = {name: s for part in parts for name, s in part.items()}
    base = baselines(profile)
    deeptraffic = {
        "idle": float(base["noop"].mean()),
        "random": float(base["random"].mean()),
        "FQI": float(fqi_experiment(profile).random.final_runs_mph.mean()),
        "DQN": float(dqn_experiment(profile).final_runs_mph.mean()),
    }
    return CrossCheck(scores, deeptraffic, config)
