"""Thesis 001 ch. 5, reconstructed: DDPG trained in the 2-D world, then evaluated without retraining.

The thesis's training results (sec. 5.2.6) and its whole evaluation phase (sec. 5.3: a 3-D simulator,
then the real robot) are missing from the source, so this module runs the protocol the spec
reconstructs (``../shared/specs/navigation.md`` sec. 5.5-5.7 and 8.1; every value there is REC):

- :func:`train_run`: one DDPG run (Algorithm 1 of thesis 001) on ``thesis_lib/MaplessNav-v0`` with
  the laser or the depth camera, the budget of the profile, and a deterministic evaluation on fixed
  episodes every ``eval_every`` steps (spec sec. 5.7);
- :func:`evaluate_run`: a trained actor, deterministic and in eval mode, on one evaluation suite
  (E0 nominal, E1 the "3-D dynamics" stand-in, E2 sensor realism, E3 the "real robot" stand-in,
  E4 larger arenas), 200 fixed-seed episodes each in the book profile;
- the figures of the training and evaluation notebooks, registered under ``navigation/...``.

The ablations of the design choices live in :mod:`thesis_lib.experiments.navigation_ablation`, the
deployment mirror (ONNX, the ROS-like node) in :mod:`thesis_lib.experiments.navigation_deploy`.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from thesis_lib import plotting_navigation as plots
from thesis_lib.algorithms.ddpg import DDPGConfig, DDPGResult, NetConfig, NoiseConfig, train
from thesis_lib.algorithms.rollout import run_episodes
from thesis_lib.claims import ClaimRecord, Verdict, judge
from thesis_lib.envs.navigation import MaplessNavEnv, NavConfig, suite
from thesis_lib.profiles import budget, current_profile
from thesis_lib.registry import register_claims, register_figure
from thesis_lib.runner import run_jobs, warm_cache
from thesis_lib.seeding import spawn_seeds
from thesis_lib.stats import rate_interval

BASE_SEED = 2018
EVAL_SEED = 5_300  # the fixed episodes of every evaluation suite (thesis sec. 5.3 is missing; REC)
SENSORS: tuple[str, ...] = ("laser", "depth")
#: The suites of spec sec. 8.1 that every trained agent is evaluated on.
EVAL_SUITES: tuple[str, ...] = ("E0", "E1", "E2", "E3", "E4-40", "E4-60")
OUTCOMES: tuple[str, ...] = ("goal", "collision", "timeout")

NOTEBOOK_TRAINING = "notebooks/navigation/training.md"
NOTEBOOK_EVALUATION = "notebooks/navigation/evaluation.md"


# --- configuration ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunConfig:
    """One training run: the training world, the agent, and the evaluation done while it trains.

    ``env`` is the training env (E0 with the thesis's reset rules); ``agent`` carries the network
    widths and the step budget of the profile (spec sec. 5.6: the ``book`` profile keeps the thesis's
    topology at reduced widths).
    """

    env: NavConfig
    agent: DDPGConfig
    label: str = "laser"


def run_config(profile: str | None = None, *, sensor: str = "laser", label: str | None = None,
               env: dict | None = None, agent: dict | None = None, net: dict | None = None,
               noise: dict | None = None, steps: int | None = None) -> RunConfig:
    """The training run of ``profile`` for ``sensor``, with optional changes for an ablation.

    ``env``, ``agent``, ``net`` and ``noise`` are field changes of :class:`NavConfig`,
    :class:`DDPGConfig`, :class:`NetConfig` and :class:`NoiseConfig`; ``steps`` overrides the
    profile's number of env steps.
    """
    if sensor not in SENSORS:
        raise ValueError(f"sensor must be one of {SENSORS}, got {sensor!r}")
    b = budget("navigation", profile)
    net_config = NetConfig(width=b["width"], branch_width=b["branch_width"], **(net or {}))
    agent_config = DDPGConfig(
        net=net_config, noise=NoiseConfig(**(noise or {})), batch_size=b["batch_size"], warmup=b["warmup"],
        total_steps=steps or b["train_steps"], eval_every=b["eval_every"], eval_episodes=b["eval_episodes"],
        **(agent or {}),
    )
    return RunConfig(env=NavConfig(sensor=sensor, reset_mode="thesis", **(env or {})), agent=agent_config,
                     label=label or sensor)


def training_jobs(profile: str | None = None) -> list[tuple[RunConfig, int]]:
    """The main training runs: each sensor under the profile's seeds."""
    seeds = spawn_seeds(BASE_SEED, budget("navigation", profile)["seeds"])
    return [(run_config(profile, sensor=sensor), seed) for sensor in SENSORS for seed in seeds]


# --- training ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrainRun:
    """A finished training run: the DDPG result (logs and actor weights) and its wall-clock time."""

    config: RunConfig
    seed: int
    result: DDPGResult
    wall_time_s: float


def train_run(config: RunConfig, seed: int) -> TrainRun:
    """Train DDPG (Algorithm 1, thesis 001) in the 2-D world of ``config.env`` from ``seed``."""
    start = time.perf_counter()
    env = MaplessNavEnv(config.env)
    result = train(env, config.agent, seed=seed, eval_env=lockstep_envs(config.env, config.agent.eval_episodes),
                   progress_desc=f"DDPG {config.label} (seed {seed})")
    return TrainRun(config, seed, result, time.perf_counter() - start)


def trained(config: RunConfig, seed: int) -> TrainRun:
    """The run ``(config, seed)``, from the cache when it was computed before."""
    return run_jobs(train_run, [(config, seed)], n_jobs=1, desc=f"DDPG {config.label}")[0]


def main_run(profile: str | None = None, sensor: str = "laser") -> TrainRun:
    """The first seed's main training run of ``sensor`` under ``profile`` (cached)."""
    config, seed = next(job for job in training_jobs(profile) if job[0].env.sensor == sensor)
    return trained(config, seed)


# --- evaluation -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Evaluation:
    """Per-episode results of a deterministic policy on fixed-seed episodes of one env setting.

    Arrays have one entry per episode. ``path_ratio`` is the path length over the straight-line
    start-to-target distance (goals only, else NaN); clearances are the minimum range readings in
    metres; ``unsensed`` marks episodes where the robot touched an obstacle with no beam under the
    1 m rule (claim C10), ``contact`` any physical contact. ``mean_linear`` and ``mean_turn`` are the
    episode's means of the commanded linear action and of the absolute angular action (units of
    ``v_max`` and ``omega_max``): they tell a robot that stands still from one that circles.
    """

    outcome: np.ndarray
    steps: np.ndarray
    ret: np.ndarray
    start_distance: np.ndarray
    path_ratio: np.ndarray
    min_clearance: np.ndarray
    mean_clearance: np.ndarray
    unsensed: np.ndarray
    contact: np.ndarray
    mean_linear: np.ndarray
    mean_turn: np.ndarray

    def rate(self, outcome: str) -> float:
        """Fraction of episodes that ended in ``outcome`` (goal, collision or timeout)."""
        if outcome not in OUTCOMES:
            raise ValueError(f"outcome must be one of {OUTCOMES}, got {outcome!r}")
        return float(np.mean(self.outcome == outcome))

    @property
    def success(self) -> float:
        return self.rate("goal")

    @property
    def mean_path_ratio(self) -> float:
        """Mean path length over the straight-line distance, over the goal episodes (NaN without one)."""
        return float(np.nanmean(self.path_ratio)) if np.isfinite(self.path_ratio).any() else float("nan")


#: Episodes of an evaluation played side by side, one env each (:mod:`thesis_lib.algorithms.rollout`).
LANES = 100


def lockstep_envs(env_config: NavConfig, episodes: int) -> list[MaplessNavEnv]:
    """``min(episodes, LANES)`` envs of ``env_config`` with full resets, to evaluate a policy in lockstep."""
    return [MaplessNavEnv(dataclasses.replace(env_config, reset_mode="full")) for _ in range(min(episodes, LANES))]


def evaluate_policy(policy, env_config: NavConfig, *, episodes: int, seed: int) -> Evaluation:
    """Run ``policy`` (observations ``(B, 18)`` -> actions ``(B, 2)``) on ``episodes`` fixed episodes.

    Every episode starts from a full reset with its own seed (spawned from ``seed``), so two policies
    evaluated with the same ``seed`` meet the same layouts, starts and targets. Up to ``LANES``
    episodes run in lockstep, the policy called once per step on all of them.
    """
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    clearances: list[list[float]] = [[] for _ in range(episodes)]
    actions: list[list[np.ndarray]] = [[] for _ in range(episodes)]
    unsensed, contact = np.zeros(episodes, dtype=bool), np.zeros(episodes, dtype=bool)

    def on_step(index: int, action: np.ndarray, reward: float, info: dict) -> None:
        clearances[index].append(float(info["min_range"]))
        actions[index].append(action)
        unsensed[index] |= bool(info["unsensed_contact"])
        contact[index] |= bool(info["physical_contact"])

    played = run_episodes(policy, lockstep_envs(env_config, episodes), spawn_seeds(seed, episodes),
                          reset_options={"mode": "full"}, on_step=on_step)
    outcomes = [e.final_info["outcome"] for e in played]
    start = np.array([float(e.reset_info["d"]) for e in played])
    ratio = np.array([float(e.final_info["path_length"]) / d if o == "goal" else np.nan
                      for e, o, d in zip(played, outcomes, start)])
    return Evaluation(np.array(outcomes), np.array([e.final_info["steps"] for e in played]),
                      np.array([e.total_reward for e in played]), start, ratio,
                      np.array([min(c) for c in clearances]), np.array([np.mean(c) for c in clearances]),
                      unsensed, contact, np.array([np.mean(np.array(a)[:, 0]) for a in actions]),
                      np.array([np.mean(np.abs(np.array(a)[:, 1])) for a in actions]))


@dataclass(frozen=True)
class EvalJob:
    """Evaluate the actor of run ``(run, run_seed)`` on ``env`` (suite ``suite``) for ``episodes`` episodes."""

    run: RunConfig
    run_seed: int
    suite: str
    env: NavConfig
    episodes: int


def evaluate_run(job: EvalJob, seed: int) -> Evaluation:
    """The trained actor of ``job.run`` on ``job.env``, deterministic and in eval mode (spec 3.4)."""
    policy = trained(job.run, job.run_seed).result.policy()
    return evaluate_policy(policy, job.env, episodes=job.episodes, seed=seed)


def suite_config(run: RunConfig, name: str) -> NavConfig:
    """Suite ``name`` (spec sec. 8.1) for the sensor the run was trained with."""
    return suite(name, sensor=run.env.sensor)


def evaluation_jobs(profile: str | None = None) -> list[tuple[EvalJob, int]]:
    """Every main run on every suite, on the same fixed episodes."""
    episodes = budget("navigation", profile)["suite_episodes"]
    return [(EvalJob(run, seed, name, suite_config(run, name), episodes), EVAL_SEED)
            for run, seed in training_jobs(profile) for name in EVAL_SUITES]


def evaluations(profile: str | None = None) -> dict[tuple[str, str], list[Evaluation]]:
    """``{(sensor, suite): [evaluation per seed]}`` for the main runs."""
    jobs = evaluation_jobs(profile)
    return grouped([(job.run.label, job.suite) for job, _ in jobs],
                   run_jobs(evaluate_run, jobs, desc="evaluation suites"))


# --- training curves (figures R1-R6 of the spec) ----------------------------------------------------


@dataclass(frozen=True)
class TrainingCurves:
    """Per-episode logs of several runs, averaged in bins of env steps so seeds can be compared.

    ``values[key]`` has shape ``(n_runs, n_bins)``: the mean of the per-episode log ``key`` over the
    episodes that ended in each bin of ``edges`` (carried forward where a bin saw no episode end).
    ``rates[outcome]`` is the fraction of those episodes that ended in ``outcome``;
    ``eval_steps`` and ``eval_success`` are the deterministic evaluations made during training.
    """

    label: str
    edges: np.ndarray
    values: dict[str, np.ndarray]
    rates: dict[str, np.ndarray]
    eval_steps: np.ndarray
    eval_success: np.ndarray
    eval_collision: np.ndarray
    seeds: tuple[int, ...]
    episodes: tuple[int, ...]
    wall_time_s: tuple[float, ...]

    @property
    def centres(self) -> np.ndarray:
        return 0.5 * (self.edges[1:] + self.edges[:-1])


CURVE_KEYS: tuple[str, ...] = ("return", "steps", "critic_loss", "mean_q", "epsilon", "mean_abs_noise")


def _binned(bins: np.ndarray, values: np.ndarray, n_bins: int) -> np.ndarray:
    out = np.full(n_bins, np.nan)
    for b in range(n_bins):
        chosen = values[(bins == b) & np.isfinite(values)]
        if chosen.size:
            out[b] = chosen.mean()
    for b in range(1, n_bins):  # carry the last value through bins where no episode ended
        if np.isnan(out[b]):
            out[b] = out[b - 1]
    return out


def training_curves(runs: list[TrainRun], *, n_bins: int = 30) -> TrainingCurves:
    """Bin the episode logs of ``runs`` (same config, several seeds) by env steps."""
    if not runs:
        raise ValueError("runs must not be empty")
    total = runs[0].config.agent.total_steps
    edges = np.linspace(0, total, n_bins + 1)
    values: dict[str, list[np.ndarray]] = {key: [] for key in CURVE_KEYS}
    rates: dict[str, list[np.ndarray]] = {outcome: [] for outcome in OUTCOMES}
    for run in runs:
        episodes = run.result.episodes
        bins = np.clip(np.searchsorted(edges, episodes["global_step"], side="left") - 1, 0, n_bins - 1)
        for key in CURVE_KEYS:
            values[key].append(_binned(bins, np.asarray(episodes[key], dtype=float), n_bins))
        for outcome in OUTCOMES:
            rates[outcome].append(_binned(bins, (episodes["outcome"] == outcome).astype(float), n_bins))
    evaluations = [run.result.evaluations for run in runs]
    return TrainingCurves(
        label=runs[0].config.label, edges=edges,
        values={k: np.array(v) for k, v in values.items()}, rates={k: np.array(v) for k, v in rates.items()},
        eval_steps=np.asarray(evaluations[0]["step"]),
        eval_success=np.array([e["success_rate"] for e in evaluations]),
        eval_collision=np.array([e["collision_rate"] for e in evaluations]),
        seeds=tuple(run.seed for run in runs), episodes=tuple(len(run.result.episodes["episode"]) for run in runs),
        wall_time_s=tuple(run.wall_time_s for run in runs),
    )


def grouped(keys, results) -> dict:
    """``{key: [results with that key, in order]}``: the per-seed results of a sweep, by setting."""
    table: dict = {}
    for key, result in zip(keys, results):
        table.setdefault(key, []).append(result)
    return table


def main_runs(profile: str | None = None) -> dict[str, list[TrainRun]]:
    """``{sensor: [run per seed]}`` of the main training runs."""
    jobs = training_jobs(profile)
    return grouped([config.label for config, _ in jobs], run_jobs(train_run, jobs, desc="DDPG main runs"))


@register_figure("navigation/training", title="DDPG training in the 2-D world: return, outcomes, critic, noise",
                 notebook=NOTEBOOK_TRAINING, plot=plots.plot_training)
def training(profile: str | None = None) -> dict[str, TrainingCurves]:
    """Figures R1-R6 of the spec (sec. 7; thesis sec. 5.2.6 is missing): laser and depth runs."""
    return {label: training_curves(runs) for label, runs in main_runs(profile).items()}


# --- evaluation suites (R8), trajectories (R7), robustness (R9), larger arenas (R10) ---------------


@register_figure("navigation/suites", title="The trained agents on suites E0-E4: goal, collision and time-out rates",
                 notebook=NOTEBOOK_EVALUATION, plot=plots.plot_suites)
def suites(profile: str | None = None) -> dict[tuple[str, str], list[Evaluation]]:
    """Figure R8 of the spec (thesis sec. 5.3.1 is missing): every main run on every suite."""
    return evaluations(profile)


#: REC thresholds that name how a time-out happened, on the episode's mean commands: below
#: ``STILL`` (linear) the robot stayed in place (turning on the spot or not); otherwise, above
#: ``CIRCLING`` (absolute angular) it drove in tight circles; else it wandered.
STILL = 0.05
CIRCLING = 0.8
TIMEOUT_KINDS: tuple[str, ...] = ("stayed in place", "circled", "wandered")


def timeout_kinds(evals: list[Evaluation]) -> dict[str, float]:
    """How the time-outs of ``evals`` (pooled) happened: fractions of them per :data:`TIMEOUT_KINDS`
    (NaN when there is no time-out)."""
    linear = np.concatenate([e.mean_linear[e.outcome == "timeout"] for e in evals])
    turn = np.concatenate([e.mean_turn[e.outcome == "timeout"] for e in evals])
    if linear.size == 0:
        return dict.fromkeys(TIMEOUT_KINDS, np.nan)
    still = linear < STILL
    circled = ~still & (turn > CIRCLING)
    return dict(zip(TIMEOUT_KINDS, (float(still.mean()), float(circled.mean()), float((~still & ~circled).mean()))))


@dataclass(frozen=True)
class Behaviour:
    """The E0 evaluations of the main runs by sensor, and the thresholds of :func:`timeout_kinds`."""

    groups: dict[str, list[Evaluation]]
    still: float = STILL
    circling: float = CIRCLING


@register_figure("navigation/behaviour", title="What the trained agents command on E0, episode by episode",
                 notebook=NOTEBOOK_EVALUATION, plot=plots.plot_behaviour)
def behaviour(profile: str | None = None) -> Behaviour:
    """Each main run's E0 episodes (the suite evaluation, no new rollouts), by sensor: the mean
    commands of every episode and how it ended, to see how an agent that does not reach the
    target fails."""
    table = evaluations(profile)
    return Behaviour({sensor: table[(sensor, "E0")] for sensor in SENSORS})


@dataclass(frozen=True)
class Trajectory:
    """One evaluation episode drawn top-down: the layout, the path and how it ended."""

    arena_size: float
    obstacles: tuple[np.ndarray, ...]
    target: np.ndarray
    path: np.ndarray
    outcome: str


@dataclass(frozen=True)
class TrajectoryJob:
    run: RunConfig
    run_seed: int
    suite: str
    episodes: int


def trajectory_run(job: TrajectoryJob, seed: int) -> list[Trajectory]:
    """The paths of the trained policy on the first ``episodes`` fixed episodes of ``job.suite``."""
    policy = trained(job.run, job.run_seed).result.policy()
    env = MaplessNavEnv(suite_config(job.run, job.suite))
    paths = []
    for episode_seed in spawn_seeds(seed, job.episodes):
        obs, _ = env.reset(seed=episode_seed, options={"mode": "full"})
        obstacles, target = tuple(np.array(p) for p in env.obstacle_polygons), np.array(env.target)
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs[None])[0])
            if terminated or truncated:
                break
        paths.append(Trajectory(env.config.arena_size, obstacles, target, np.array(env.trajectory), info["outcome"]))
    return paths


@register_figure("navigation/trajectories", title="Paths of the trained laser policy in the 2-D world",
                 notebook=NOTEBOOK_EVALUATION, plot=plots.plot_trajectories)
def trajectories(profile: str | None = None, suite_name: str = "E0") -> list[Trajectory]:
    """Figure R7 of the spec: the first laser run on six fixed episodes (the same as every suite's first)."""
    config, seed = training_jobs(profile)[0]
    return run_jobs(trajectory_run, [(TrajectoryJob(config, seed, suite_name, 6), EVAL_SEED)], desc="trajectories")[0]


#: R9: multiples of the E2 sensor noise, and observation latencies in control steps.
NOISE_SCALES: tuple[float, ...] = (0.0, 1.0, 2.0, 4.0, 8.0)
LATENCIES: tuple[int, ...] = (0, 1, 2, 4)


def noisy(config: NavConfig, scale: float) -> NavConfig:
    """``config`` with ``scale`` times the E2 laser noise (spec sec. 8.1): range noise, dropout, jitter."""
    e2 = suite("E2", sensor=config.sensor)
    return dataclasses.replace(
        config, range_noise_const=scale * e2.range_noise_const, range_noise_prop=scale * e2.range_noise_prop,
        range_noise_quad=scale * e2.range_noise_quad, range_dropout=min(1.0, scale * e2.range_dropout),
        beam_jitter_deg=scale * e2.beam_jitter_deg, range_quantum=e2.range_quantum if scale > 0 else 0.0)


@dataclass(frozen=True)
class Robustness:
    """Success of the first laser run against sensor noise and against observation latency."""

    noise_scales: tuple[float, ...]
    noise: list[Evaluation]
    latencies: tuple[int, ...]
    latency: list[Evaluation]


@register_figure("navigation/robustness", title="Success against sensor noise and observation latency",
                 notebook=NOTEBOOK_EVALUATION, plot=plots.plot_robustness)
def robustness(profile: str | None = None) -> Robustness:
    """Figure R9 of the spec: the first laser run, E0 layouts, one realism knob turned at a time."""
    config, seed = training_jobs(profile)[0]
    episodes = budget("navigation", profile)["sweep_episodes"]
    e0 = suite("E0", sensor="laser")
    envs = [noisy(e0, k) for k in NOISE_SCALES] + [dataclasses.replace(e0, obs_latency=(k, k)) for k in LATENCIES]
    names = [f"noise x{k:g}" for k in NOISE_SCALES] + [f"latency {k}" for k in LATENCIES]
    results = run_jobs(evaluate_run, [(EvalJob(config, seed, name, env, episodes), EVAL_SEED)
                                      for name, env in zip(names, envs)], desc="robustness")
    return Robustness(NOISE_SCALES, results[: len(NOISE_SCALES)], LATENCIES, results[len(NOISE_SCALES):])


# --- the stable-baselines3 reference ---------------------------------------------------------------


@dataclass(frozen=True)
class SB3Config:
    """stable-baselines3's DDPG on the training env, with the main run's budget and width."""

    env: NavConfig
    algo: str
    total_steps: int
    width: int
    batch_size: int
    learning_starts: int
    eval_episodes: int


@dataclass(frozen=True)
class SB3Run:
    episodes: dict[str, np.ndarray]
    e0: Evaluation
    wall_time_s: float


def sb3_run(config: SB3Config, seed: int) -> SB3Run:
    from thesis_lib.algorithms.ddpg_sb3 import train_sb3

    result = train_sb3(MaplessNavEnv(config.env), algo=config.algo, total_steps=config.total_steps,
                       width=config.width, seed=seed, learning_starts=config.learning_starts,
                       batch_size=config.batch_size)
    e0 = evaluate_policy(result.policy(), suite("E0", sensor=config.env.sensor), episodes=config.eval_episodes,
                         seed=EVAL_SEED)
    return SB3Run(result.episodes, e0, result.wall_time_s)


def sb3_config(profile: str | None = None) -> SB3Config:
    b = budget("navigation", profile)
    return SB3Config(env=run_config(profile).env, algo="ddpg", total_steps=b["train_steps"], width=b["width"],
                     batch_size=b["batch_size"], learning_starts=b["warmup"], eval_episodes=b["suite_episodes"])


@dataclass(frozen=True)
class Reference:
    """The main laser runs and stable-baselines3's DDPG with the same budget, on the same E0 episodes."""

    ours: TrainingCurves
    ours_e0: list[Evaluation]
    sb3: SB3Run
    sb3_binned_return: np.ndarray
    sb3_binned_goal: np.ndarray


@register_figure("navigation/sb3-reference", title="The library's DDPG against stable-baselines3's DDPG",
                 notebook=NOTEBOOK_TRAINING, plot=plots.plot_reference)
def sb3_reference(profile: str | None = None) -> Reference:
    sb3 = run_jobs(sb3_run, [(sb3_config(profile), BASE_SEED)], desc="SB3 DDPG")[0]
    ours = training(profile)["laser"]
    n_bins = len(ours.edges) - 1
    bins = np.clip(np.searchsorted(ours.edges, sb3.episodes["global_step"], side="left") - 1, 0, n_bins - 1)
    return Reference(ours, evaluations(profile)[("laser", "E0")], sb3,
                     _binned(bins, np.asarray(sb3.episodes["return"], float), n_bins),
                     _binned(bins, (np.asarray(sb3.episodes["outcome"]) == "goal").astype(float), n_bins))


# --- the whole Part, precomputed ---------------------------------------------------------------------


def precompute(profile: str | None = None) -> int:
    """Train every agent of the Part side by side (one process per core) and cache the runs.

    Longest first: the wider ablation, the main runs, the other ablations, stable-baselines3, the
    discrete-action DQN of C14; then the evaluations. Returns how many runs were computed.
    """
    from thesis_lib.experiments import navigation_ablation, navigation_discrete

    ablation_calls = navigation_ablation.precompute_calls(profile)
    calls = [*ablation_calls[:1], *((train_run, c, s) for c, s in training_jobs(profile)), *ablation_calls[1:],
             (sb3_run, sb3_config(profile), BASE_SEED),
             *((navigation_discrete.dqn_run, c, s) for c, s in navigation_discrete.jobs(profile))]
    done = warm_cache(calls, desc="Part II training")
    eval_calls = [(evaluate_run, job, seed) for job, seed in evaluation_jobs(profile)]
    eval_calls += [(evaluate_run, job, seed) for _, (job, seed) in navigation_ablation.evaluation_jobs(profile)]
    return done + warm_cache(eval_calls, desc="Part II evaluations")


# --- the claims ledger C1-C15 (spec sec. 9) ----------------------------------------------------------

NOTEBOOK_CLAIMS = "notebooks/navigation/conclusions.md"
MISSING = "n/a (missing from source)"
#: the success rate on E0 that the ledger calls "learned map-less navigation" (REC: the thesis
#: reports no rate).
LEARNED = 0.5


def _mean(values) -> float:
    values = [v for v in values if np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


def _success(evals: list[Evaluation]) -> float:
    return _mean([e.success for e in evals])


def learned_verdict(m: tuple[float, float, float]) -> Verdict:
    """E0 success >= 0.5: confirmed; the evaluation goal rate rose by 0.1 or more while training:
    partly (learning, not yet navigation, within the budget); otherwise refuted within the budget."""
    success, first, last = m
    if success >= LEARNED:
        return Verdict.CONFIRMED
    return Verdict.PARTLY if last - first >= 0.1 else Verdict.REFUTED


def c12_verdict(m: dict) -> Verdict:
    """C12: parity below 1e-5 or within twice the float32 rounding of the actor itself; fp16 weights
    and activations change the E0 success rate by 5 points at most; the p99 latency of every engine
    a tenth of the 200 ms control period or less. All three: confirmed; some: partly."""
    parity = m["parity_max"] < m["parity_target"] or m["parity_max"] <= 2 * m["noise_floor"]
    fp16 = abs(m["success_change_fp16"]) <= 0.05
    latency = m["p99_max_ms"] <= 0.1 * m["control_period_ms"]
    return _relative_verdict(int(parity) + int(fp16) + int(latency), 3)


def c12_text(m: dict) -> str:
    p99 = ", ".join(f"{engine} {ms:.2f} ms" for engine, ms in m["p99_ms"].items())
    return (f"ONNX parity {m['parity_max']:.1e} (float32 rounding of torch itself {m['noise_floor']:.1e}); fp16 "
            f"max action change {m['fp16_max_deviation']:.1e}, E0 success {m['success_torch']:.0%} (torch) / "
            f"{m['success_onnx']:.0%} (ONNX) / {m['success_fp16']:.0%} (fp16) over {m['episodes']} episodes; "
            f"p99 {p99}")


def c14_verdict(m: tuple[float, float, float, float]) -> Verdict:
    """C14 from (DDPG success, DQN success, DDPG path ratio, DQN path ratio): continuous control is
    borne out by as many goals as the discrete agent, and by paths no longer than its where both
    reach goals (a path ratio of an agent with no goal does not count)."""
    success = int(m[0] >= m[1])
    if not (np.isfinite(m[2]) and np.isfinite(m[3])):
        return Verdict.NOT_TESTABLE if m[0] == m[1] == 0 else Verdict.CONFIRMED if m[0] > m[1] else \
            Verdict.REFUTED
    return _relative_verdict(success + int(m[2] <= m[3]), 2)


def success_interval(evals: list[Evaluation]) -> tuple[float, float, float]:
    """The goal rate of ``evals`` (one per seed) and its 95% interval (:func:`stats.rate_interval`)."""
    return rate_interval(np.array([e.success for e in evals]), len(evals[0].outcome))


def separated_verdict(m: tuple[tuple[float, float, float], tuple[float, float, float]]) -> Verdict:
    """A claim that setting A succeeds more often than setting B, from their (rate, low, high): confirmed
    or refuted only when the two 95% intervals are disjoint; where they overlap, the runs cannot tell."""
    (a, a_low, a_high), (b, b_low, b_high) = m
    if a_low > b_high:
        return Verdict.CONFIRMED
    if b_low > a_high:
        return Verdict.REFUTED
    return Verdict.NOT_TESTABLE


def separated_text(m: tuple[tuple[float, float, float], ...]) -> str:
    """``"3% (1%-8%)"``-style rates, and whether the intervals overlap."""
    rates = " vs ".join(f"{r:.0%} ({low:.0%}-{high:.0%})" for r, low, high in m)
    tell = "overlap, so these runs cannot tell the settings apart" if separated_verdict(m) is Verdict.NOT_TESTABLE \
        else "are disjoint"
    return f"{rates}; the 95% intervals {tell}"


def _relative_verdict(better: int, of: int) -> Verdict:
    return Verdict.CONFIRMED if better == of else Verdict.PARTLY if better else Verdict.REFUTED


@register_claims("navigation", notebook=NOTEBOOK_CLAIMS)
def claims(profile: str | None = None) -> list[ClaimRecord]:
    """Claims C1-C15 of thesis 001 (spec sec. 9), measured under ``profile``."""
    from thesis_lib.algorithms.ddpg import Actor, Critic, parameter_counts
    from thesis_lib.experiments import navigation_ablation as ab
    from thesis_lib.experiments import navigation_deploy, navigation_discrete

    profile = current_profile(profile)
    curves, table = training(profile), evaluations(profile)
    abl, early = ab.ablations(profile), ab.early_exploration(profile)
    discrete = navigation_discrete.discrete_runs(profile)
    n_seeds, n_ablation = len(curves["laser"].seeds), len(abl.evals[("baseline", "E0")])
    counts = (parameter_counts(Actor(NetConfig()))[2], parameter_counts(Critic(NetConfig()))[2])
    finite = all(np.isfinite(c.values["critic_loss"][:, -1]).all() for c in curves.values())

    def learned(sensor: str) -> tuple[float, float, float]:
        c = curves[sensor]
        return _success(table[(sensor, "E0")]), float(c.eval_success[:, 0].mean()), float(c.eval_success[:, -1].mean())

    def e0(name: str, stat) -> float:
        return _mean([stat(e) for e in abl.evals[(name, "E0")]])

    def slow(rule: str) -> float:
        return _mean([r.slow_fraction for r in early[rule]])

    def timeouts(rule: str) -> float:
        return _mean([r.rate("timeout") for r in early[rule]])

    template, mu0 = "template, µ_v = 0.5 (Table 5.1)", "template, µ_v = 0"
    eps_last = float(np.mean(curves["laser"].values["epsilon"][:, -1]))
    e4 = {name: _mean([_success(abl.evals[(name, s)]) for s in ("E4-40", "E4-60")])
          for name in ("baseline", "raw distance")}
    unsensed = {sensor: _mean([e.unsensed.mean() for s in ("E0", "E1") for e in table[(sensor, s)]])
                for sensor in SENSORS}
    transfer = {s: _mean([_success(table[(sensor, s)]) for sensor in SENSORS]) for s in ("E0", "E1", "E2", "E3")}
    c12 = navigation_deploy.c12(profile)
    def contact_e1(name: str) -> float:
        return _mean([e.contact.mean() for e in abl.evals[(name, "E1")]])

    def min_clear(name: str) -> float:
        return e0(name, lambda e: np.median(e.min_clearance))

    def if_run(names: tuple[str, ...], **kwargs) -> ClaimRecord:
        """``judge(**kwargs)`` (with ``measured`` a thunk) where the ablations ``names`` were run, by
        this build or in the stored run (which the measured text then names)."""
        if all(name in abl.curves for name in names):
            stored = [name for name in names if name in abl.stored]
            fmt = kwargs["fmt"]
            if stored:
                kwargs["fmt"] = lambda m: f"{fmt(m)}; {', '.join(stored)}: from the stored run {ab.STORED_ABLATIONS}"
            return judge(**{**kwargs, "measured": kwargs["measured"]()})
        return ClaimRecord(kwargs["id"], kwargs["statement"], kwargs["source"], kwargs.get("thesis_value"),
                           f"not run under the {profile} profile: the ablation ({', '.join(names)}) runs where "
                           "the profile sets all_ablations (THESIS_PROFILE=thesis)", Verdict.NOT_TESTABLE)

    seeds_note = f" ({n_ablation} seed per ablation; a single seed cannot separate the settings from chance)"

    records = [
        judge(id="C1", statement="The actor and critic of Figs 5.3-5.4 (5 x 512 laser blocks, 512 + 100 branches, "
              "BN + ReLU, concatenation, sigmoid/tanh heads) form a trainable DDPG agent; Keras-style totals "
              "1,386,798 / 1,492,369 under the spec's reading", source="thesis 001 sec. 5.2.4-5.2.5",
              thesis_value=MISSING, measured=(counts, finite),
              predicate=lambda m: m[0] == (1_386_798, 1_492_369) and m[1],
              fmt=lambda m: f"full-width totals {m[0][0]:,} / {m[0][1]:,}; the book-profile runs train with "
              f"finite critic losses: {m[1]}"),
        judge(id="C2", statement="DDPG with the 18-D state and the eq. 5.3 reward learns map-less navigation "
              f"in the 2-D world (criterion REC: E0 success >= {LEARNED:.0%})", source="thesis 001 ch. 1",
              thesis_value=MISSING, measured=learned("laser"), predicate=learned_verdict,
              fmt=lambda m: f"laser E0 success {m[0]:.0%} (mean of {n_seeds} seeds); evaluation goal rate "
              f"{m[1]:.0%} at the start of training, {m[2]:.0%} at the end"),
        judge(id="C3", statement="A depth-camera variant (90-degree FOV, 16 beams from the front) can be trained "
              "as well", source="thesis 001 sec. 5.2.1, Fig 5.2b", thesis_value=MISSING,
              measured=learned("depth"), predicate=learned_verdict,
              fmt=lambda m: f"depth E0 success {m[0]:.0%} (laser {learned('laser')[0]:.0%}); evaluation goal rate "
              f"{m[1]:.0%} -> {m[2]:.0%}"),
        judge(id="C4", statement="The OU mean mu_v = 0.5 keeps the agent from getting stuck with near-zero "
              "velocities early in training", source="thesis 001 sec. 5.2.1, Table 5.1", thesis_value=None,
              measured=(slow(template), slow(mu0), timeouts(template), timeouts(mu0), slow("true OU, µ_v = 0.5")),
              predicate=lambda m: _relative_verdict(int(m[0] < m[1]) + int(m[2] <= m[3]), 2),
              fmt=lambda m: f"steps below 0.05: {m[0]:.1%} (Table 5.1) vs {m[1]:.1%} (mu_v = 0), true OU "
              f"{m[4]:.1%}; early time-outs {m[2]:.0%} vs {m[3]:.0%}"),
        judge(id="C5", statement="Decaying epsilon (0.995 per episode) moves training from exploration to "
              "exploitation: the noise is about 0 at the end (criterion REC: epsilon < 0.05)",
              source="thesis 001 sec. 5.2.1, eq. 5.2", thesis_value=None,
              measured=(eps_last, float(np.mean(curves["laser"].values["mean_abs_noise"][:, 0])),
                        float(np.mean(curves["laser"].values["mean_abs_noise"][:, -1]))),
              predicate=lambda m: Verdict.CONFIRMED if m[0] < 0.05 else Verdict.PARTLY if m[2] < m[1] else
              Verdict.REFUTED,
              fmt=lambda m: f"epsilon at the last episodes {m[0]:.2f}; mean |a - mu(s)| {m[1]:.2f} -> {m[2]:.2f}"),
        judge(id="C6", statement="The reciprocal distance 1/d lets a policy trained in 20 x 20 m work at the "
              "larger distances of bigger worlds (40 x 40, 60 x 60 m), better than a raw distance input",
              source="thesis 001 sec. 5.2.1", thesis_value=None,
              measured=(e4["baseline"], e4["raw distance"], e0("baseline", lambda e: e.success)),
              predicate=lambda m: _relative_verdict(int(m[0] > m[1]) + int(m[0] >= 0.5 * m[2] > 0), 2),
              fmt=lambda m: f"E4 success (mean of 40 and 60 m) 1/d {m[0]:.0%} vs raw d {m[1]:.0%}; 1/d on E0 "
              f"{m[2]:.0%}" + seeds_note),
        if_run(("no shaping",), id="C7", statement="The eq. 5.3 reward encourages short paths and clearance from "
               "obstacles, compared with the terminal rewards alone (and a step cost)", source="thesis 001 sec. 5.2.2",
              thesis_value=None,
              measured=lambda: tuple(e0(n, stat) for n in ("baseline", "no shaping")
                                     for stat in (lambda e: e.mean_path_ratio, lambda e: np.mean(e.mean_clearance))),
              predicate=lambda m: Verdict.NOT_TESTABLE if not (np.isfinite(m[0]) and np.isfinite(m[2])) else
              _relative_verdict(int(m[0] <= m[2]) + int(m[1] >= m[3]), 2),
              fmt=lambda m: f"path ratio {m[0]:.2f} vs {m[2]:.2f} (no shaping); mean clearance {m[1]:.2f} m vs "
              f"{m[3]:.2f} m" + seeds_note),
        judge(id="C8", statement="Under the product reading -d n^2 the agent is rewarded for hugging obstacles: "
              "lower clearance and more collisions than under the ratio -d/n^2",
              source="thesis 001 sec. 5.2.2 (consequence)", thesis_value=None,
              measured=(e0("product reward", lambda e: np.mean(e.mean_clearance)),
                        e0("baseline", lambda e: np.mean(e.mean_clearance)),
                        e0("product reward", lambda e: e.rate("collision")),
                        e0("baseline", lambda e: e.rate("collision"))),
              predicate=lambda m: _relative_verdict(int(m[0] < m[1]) + int(m[2] > m[3]), 2),
              fmt=lambda m: f"mean clearance {m[0]:.2f} m (product) vs {m[1]:.2f} m (ratio); collisions "
              f"{m[2]:.0%} vs {m[3]:.0%}" + seeds_note),
        if_run(("contact termination",), id="C9", statement="Ending episodes by the 1 m sensor rule makes the "
               "learned behaviour safer than ending them on physical contact", source="thesis 001 sec. 5.2.3",
              thesis_value=None,
              measured=lambda: (min_clear("baseline"), min_clear("contact termination"), contact_e1("baseline"),
                                contact_e1("contact termination")),
              predicate=lambda m: _relative_verdict(int(m[0] > m[1]) + int(m[2] < m[3]), 2),
              fmt=lambda m: f"median minimum clearance on E0 {m[0]:.2f} m (sensor rule) vs {m[1]:.2f} m "
              f"(contact); E1 contact rate {m[2]:.0%} vs {m[3]:.0%}" + seeds_note),
        judge(id="C10", statement="The sensor rule still misses some real contacts (180-degree FOV, corners "
              "beyond 1 m); the depth camera (90 degrees) misses more", source="thesis 001 sec. 5.2.3 (geometry)",
              thesis_value=None, measured=(unsensed["laser"], unsensed["depth"]),
              predicate=lambda m: _relative_verdict(int(max(m) > 0) + int(m[1] > m[0]), 2),
              fmt=lambda m: f"episodes with an unsensed contact on E0 and E1: laser {m[0]:.1%}, depth {m[1]:.1%}"),
        judge(id="C11", statement="A policy trained only in 2-D transfers without retraining to more precise "
              "dynamics and sensing (E1-E3 against E0; criterion REC: E3 keeps >= 80% of the E0 success)",
              source="thesis 001 sec. 5.1 (3-D stage)", thesis_value=MISSING,
              measured=tuple(transfer[s] for s in ("E0", "E1", "E2", "E3")),
              predicate=lambda m: Verdict.NOT_TESTABLE if m[0] == 0 else Verdict.CONFIRMED if m[3] >= 0.8 * m[0]
              else Verdict.PARTLY if m[3] >= 0.5 * m[0] else Verdict.REFUTED,
              fmt=lambda m: f"success (laser and depth, mean) E0 {m[0]:.0%}, E1 {m[1]:.0%}, E2 {m[2]:.0%}, "
              f"E3 {m[3]:.0%}"),
        judge(id="C12", statement="The trained network can be deployed with an optimised runtime: ONNX parity "
              "< 1e-5 (or at float32 rounding), fp16 weights change E0 success by <= 5 points, p99 latency "
              "far below the 200 ms control period", source="thesis 001 ch. 1 (TensorRT)", thesis_value=None,
              measured=c12, predicate=c12_verdict, fmt=c12_text),
        if_run(("fixed layout",), id="C13", statement="Re-drawing start, target and obstacles at random gives "
               "better learning and generalisation than one fixed layout", source="thesis 001 sec. 5.2.3",
              thesis_value=None,
              measured=lambda: (success_interval(abl.evals[("baseline", "E0")]),
                                success_interval(abl.evals[("fixed layout", "E0")])),
              predicate=separated_verdict,
              fmt=lambda m: f"success on unseen E0 layouts, random layouts vs one fixed layout: {separated_text(m)}"),
        judge(id="C14", statement="Continuous control was preferred over discrete actions so as not to restrict "
              "the robot's movements: DDPG against a DQN over a 5 x 3 action grid, same world, steps and seed",
              source="thesis 001 ch. 1", thesis_value=None,
              measured=(e0("baseline", lambda e: e.success), _mean([r.e0.success for r in discrete]),
                        e0("baseline", lambda e: e.mean_path_ratio), _mean([r.e0.mean_path_ratio for r in discrete])),
              predicate=c14_verdict,
              fmt=lambda m: f"E0 success DDPG {m[0]:.0%} vs DQN {m[1]:.0%}; path ratio (goals) {m[2]:.2f} vs "
              f"{m[3]:.2f}" + seeds_note),
        if_run(("no normalisation",), id="C15", statement="Batch normalisation helps (the thesis's design choice)",
              source="thesis 001 sec. 4.1, 5.2.4", thesis_value=None,
              measured=lambda: (success_interval(abl.evals[("baseline", "E0")]),
                                success_interval(abl.evals[("no normalisation", "E0")])),
              predicate=separated_verdict,
              fmt=lambda m: f"E0 success with BN vs without: {separated_text(m)}"),
    ]
    return records
