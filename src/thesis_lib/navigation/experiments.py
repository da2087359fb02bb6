"""Thesis 001 ch. 5, reconstructed: DDPG trained in the 2-D world, then evaluated without retraining.

The thesis's training results (sec. 5.2.6) and its whole evaluation phase (sec. 5.3: a 3-D simulator,
then the real robot) are missing from the source, so this module runs the protocol the spec
reconstructs (``../shared/specs/navigation.md`` sec. 5.5-5.7 and 8.1; every value there is REC):

- :func:`train_run`: one DDPG run (Algorithm 1 of thesis 001) on ``thesis_lib/MaplessNav-v0`` with
  the laser or the depth camera, the budget of the profile, and a deterministic evaluation on fixed
  episodes every ``eval_every`` steps (spec sec. 5.7); :func:`train_runs`: several seeds as one
  batched model;
- the Part's two trained agents (:data:`AGENTS`): ``working``, the last rung of the ladder from the
  thesis's recipe to an agent that navigates (:data:`LADDER`, issue 19), which every page after the
  ladder evaluates, and ``thesis``, the thesis's recipe as the book reconstructs it;
- :func:`evaluate_run`: a trained actor, deterministic and in eval mode, on one evaluation suite
  (E0 nominal, E1 the "3-D dynamics" stand-in, E2 sensor realism, E3 the "real robot" stand-in,
  E4 larger arenas), 200 fixed-seed episodes each in the book profile;
- the figures of the training and evaluation notebooks, registered under ``navigation/...``.

The ablations of the design choices live in :mod:`thesis_lib.navigation.ablation`, the
deployment mirror (ONNX, the ROS-like node) in :mod:`thesis_lib.navigation.deployment`.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import MISSING, dataclass

import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.profiles import budget
from thesis_lib.core.runner import run_jobs
from thesis_lib.core.seeding import spawn_seeds
from thesis_lib.core.stats import Interval, crossed_interval, episode_interval
from thesis_lib.navigation.batched import train_seeds
from thesis_lib.navigation.controller import ReactiveController
from thesis_lib.navigation.ddpg import DDPGConfig, DDPGResult, NetConfig, NoiseConfig, train
from thesis_lib.navigation.env import MaplessNavEnv, NavConfig, suite
from thesis_lib.navigation.sb3 import ALGOS as SB3_ALGOS
from thesis_lib.navigation.sb3 import SB3Result, train_sb3
from thesis_lib.rl.rollout import run_episodes

BASE_SEED = 2018
EVAL_SEED = 5_300  # the fixed episodes of every evaluation suite (thesis sec. 5.3 is missing; REC)
#: the held-out E0 episodes on which the working recipe is reported (claims C2b, C3b): the ladder was
#: climbed, and every setting chosen, on EVAL_SEED's episodes; these were never used for a choice
REPORT_SEED = 5_400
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

    ``env`` and ``agent`` have no default: :func:`run_config` makes them for a profile (spec sec. 5.6:
    the ``book`` profile keeps the thesis's topology at reduced widths).
    """

    env: NavConfig = setting(
        MISSING,
        "THESIS §5.2.3 / REC §3.6",
        'the training world: E0 with the thesis\'s reset rules (reset_mode="thesis")',
        instance=NavConfig,
    )
    agent: DDPGConfig = setting(
        MISSING,
        "REC §5.6",
        "the agent, with the network widths and the step budget of the profile",
        instance=DDPGConfig,
    )
    label: str = setting(
        "laser", "REC (the book's choice)", "the run's name in progress bars and figures", text=True
    )

    def __post_init__(self) -> None:
        validate(self)


RunConfig.__doc__ = parameters_docstring(RunConfig)


def run_config(
    profile: str | None = None,
    *,
    sensor: str = "laser",
    label: str | None = None,
    env: dict | None = None,
    agent: dict | None = None,
    net: dict | None = None,
    noise: dict | None = None,
    steps: int | None = None,
) -> RunConfig:
    """The training run of ``profile`` for ``sensor``, with optional changes for an ablation.

    ``env``, ``agent``, ``net`` and ``noise`` are field changes of :class:`NavConfig`,
    :class:`DDPGConfig`, :class:`NetConfig` and :class:`NoiseConfig` (``agent`` may replace the
    profile's batch, warm-up and evaluation settings too); ``steps`` overrides the profile's number of
    env steps.
    """
    if sensor not in SENSORS:
        raise ValueError(f"sensor must be one of {SENSORS}, got {sensor!r}")
    b = budget("navigation", profile)
    net_config = NetConfig(width=b["width"], branch_width=b["branch_width"], **(net or {}))
    settings = dict(
        batch_size=b["batch_size"],
        warmup=b["warmup"],
        total_steps=steps or b["train_steps"],
        eval_every=b["eval_every"],
        eval_episodes=b["eval_episodes"],
    )
    agent_config = DDPGConfig(
        net=net_config, noise=NoiseConfig(**(noise or {})), **(settings | (agent or {}))
    )
    return RunConfig(
        env=NavConfig(sensor=sensor, reset_mode="thesis", **(env or {})),
        agent=agent_config,
        label=label or sensor,
    )


#: The ladder from the thesis's recipe to the working agent (issue 19): each rung adds one change to
#: the rungs before it, as field changes of the env, the agent, the networks and the noise. The
#: thesis's networks cost about 3.5 times more per update than plain ones, so the networks change
#: first: every later rung trains at the working agent's budget on several seeds. The last rung, two
#: gradient updates per env step (a replay ratio of 2, the same env steps), is the working agent.
LADDER: tuple[tuple[str, dict[str, dict]], ...] = (
    ("thesis", {}),
    ("plain networks", {"net": {"topology": "mlp", "norm": "none"}}),
    ("progress reward", {"env": {"reward_progress": 10.0}}),
    ("eq. 5.3 dropped", {"env": {"shaping": "none", "step_cost": 0.0}}),
    (
        "persistent exploration",
        {
            "noise": {"mode": "gaussian", "sigma": 0.2, "eps_decay": 1.0},
            "agent": {"warmup": 5_000, "warmup_actions": "uniform"},
        },
    ),
    ("learner settings", {"agent": {"tau": 0.005, "actor_lr": 1e-3, "critic_lr": 1e-3, "batch_size": 128}}),
    ("DDPG + TD3 fixes", {"agent": {"td3": True}}),
    ("two updates per step", {"agent": {"updates_per_step": 2}}),
)
RUNGS: tuple[str, ...] = tuple(name for name, _ in LADDER)
WORKING = RUNGS[-1]


def rung_config(profile: str | None = None, rung: str = WORKING, *, sensor: str = "laser") -> RunConfig:
    """The run of ladder rung ``rung``: the thesis's run with the changes of every rung up to it, at
    the working agent's budget (``working_steps``; the first rung keeps the thesis's ``train_steps``)."""
    if rung not in RUNGS:
        raise ValueError(f"rung must be one of {RUNGS}, got {rung!r}")
    changes: dict[str, dict] = {"env": {}, "agent": {}, "net": {}, "noise": {}}
    for name, step in LADDER[: RUNGS.index(rung) + 1]:
        for part, fields in step.items():
            changes[part] |= fields
    steps = None if rung == RUNGS[0] else budget("navigation", profile)["working_steps"]
    label = sensor if rung == RUNGS[0] else f"{sensor}, {rung}"
    return run_config(
        profile, sensor=sensor, label=label, steps=steps, **{k: v or None for k, v in changes.items()}
    )


#: The Part's trained agents: ``working``, the ladder's last rung (:data:`WORKING`), trained over the
#: profile's ``working_seeds``; ``thesis``, the thesis's recipe (:func:`run_config`), over its ``seeds``.
AGENTS: tuple[str, ...] = ("working", "thesis")


def _check_agent(agent: str) -> None:
    if agent not in AGENTS:
        raise ValueError(f"agent must be one of {AGENTS}, got {agent!r}")


def agent_config(profile: str | None = None, agent: str = "working", *, sensor: str = "laser") -> RunConfig:
    """The training run of ``agent`` (one of :data:`AGENTS`) with ``sensor`` under ``profile``."""
    _check_agent(agent)
    if agent == "working":
        return rung_config(profile, WORKING, sensor=sensor)
    return run_config(profile, sensor=sensor)


def agent_seeds(profile: str | None = None, agent: str = "working") -> list[int]:
    """The training seeds of ``agent`` under ``profile``."""
    _check_agent(agent)
    return spawn_seeds(
        BASE_SEED, budget("navigation", profile)["working_seeds" if agent == "working" else "seeds"]
    )


def agent_label(agent: str, sensor: str) -> str:
    """How figures and tables name ``agent`` trained with ``sensor``: "laser, working agent"."""
    _check_agent(agent)
    return f"{sensor}, {agent} agent"


def training_jobs(profile: str | None = None, agent: str = "working") -> list[tuple[RunConfig, int]]:
    """The training runs of ``agent``: each sensor under the agent's seeds."""
    seeds = agent_seeds(profile, agent)
    return [(agent_config(profile, agent, sensor=sensor), seed) for sensor in SENSORS for seed in seeds]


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
    result = train(
        env,
        config.agent,
        seed=seed,
        eval_env=lockstep_envs(config.env, config.agent.eval_episodes),
        progress_desc=f"DDPG {config.label} (seed {seed})",
    )
    return TrainRun(config, seed, result, time.perf_counter() - start)


def batchable(config: RunConfig) -> bool:
    """Whether the seeds of ``config`` can train as one batched model (:mod:`.batched`)."""
    return config.agent.net.topology == "mlp" and config.agent.net.norm == "none"


def train_runs(config: RunConfig, seeds: tuple[int, ...]) -> list[TrainRun]:
    """The runs ``(config, seed)`` for every seed of ``seeds``, trained in lockstep as one batched model
    (the same runs as :func:`train_run`, to floating-point rounding; ``config`` must be :func:`batchable`)."""
    start = time.perf_counter()
    results = train_seeds(
        [MaplessNavEnv(config.env) for _ in seeds],
        config.agent,
        seeds=list(seeds),
        eval_envs=[lockstep_envs(config.env, config.agent.eval_episodes) for _ in seeds],
        progress_desc=f"DDPG {config.label} (seeds {', '.join(map(str, seeds))})",
    )
    wall = time.perf_counter() - start
    return [TrainRun(config, int(seed), result, wall) for seed, result in zip(seeds, results)]


def trained_seeds(config: RunConfig, seeds: list[int], desc: str | None = None) -> list[TrainRun]:
    """The runs of ``config`` for ``seeds``, from the cache when computed before: one batched job when
    the networks allow it, else one job per seed."""
    if batchable(config):
        return run_jobs(train_runs, [(config, tuple(seeds))], n_jobs=1, desc=desc or f"DDPG {config.label}")[
            0
        ]
    return run_jobs(train_run, [(config, seed) for seed in seeds], desc=desc or f"DDPG {config.label}")


def training_calls(config: RunConfig, seeds: tuple[int, ...]) -> list[tuple]:
    """The :func:`~thesis_lib.core.runner.warm_cache` calls that train ``config`` over ``seeds`` as
    :func:`trained_seeds` does: one batched call where :func:`batchable`, else one call per seed."""
    if batchable(config):
        return [(train_runs, config, tuple(seeds))]
    return [(train_run, config, s) for s in seeds]


def trained(config: RunConfig, seed: int) -> TrainRun:
    """The run ``(config, seed)``, from the cache when it was computed before."""
    return run_jobs(train_run, [(config, seed)], n_jobs=1, desc=f"DDPG {config.label}")[0]


def trained_run(config: RunConfig, seed: int, batch: tuple[int, ...] = ()) -> TrainRun:
    """The run ``(config, seed)`` (cached): from the batched job of the seeds ``batch`` when given."""
    if batch:
        return next(r for r in trained_seeds(config, list(batch)) if r.seed == seed)
    return trained(config, seed)


def agent_runs(profile: str | None = None, agent: str = "working", sensor: str = "laser") -> list[TrainRun]:
    """Every seed's training run of ``agent`` with ``sensor`` under ``profile`` (cached)."""
    return trained_seeds(
        agent_config(profile, agent, sensor=sensor),
        agent_seeds(profile, agent),
        desc=f"DDPG {agent_label(agent, sensor)}",
    )


def agent_calls(profile: str | None = None, agent: str = "working") -> list[tuple]:
    """The :func:`~thesis_lib.core.runner.warm_cache` calls that train ``agent`` with both sensors."""
    seeds = tuple(agent_seeds(profile, agent))
    return [
        c for sensor in SENSORS for c in training_calls(agent_config(profile, agent, sensor=sensor), seeds)
    ]


def main_run(profile: str | None = None, sensor: str = "laser") -> TrainRun:
    """The first seed's run of the working agent with ``sensor`` under ``profile`` (cached): the agent
    that the trajectories, the robustness sweeps and the deployment pages use."""
    return agent_runs(profile, "working", sensor)[0]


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


def outcome_table(evals: list[Evaluation], outcome: str = "goal") -> np.ndarray:
    """The seeds x episodes 0/1 table of ``outcome`` of ``evals`` (one evaluation per seed, all on the
    same fixed episodes: column ``k`` is the same layout for every seed)."""
    if outcome not in OUTCOMES:
        raise ValueError(f"outcome must be one of {OUTCOMES}, got {outcome!r}")
    if len({e.outcome.size for e in evals}) != 1:
        raise ValueError(
            "the evaluations must share their episodes (one size), got sizes "
            f"{[e.outcome.size for e in evals]}"
        )
    return np.array([e.outcome == outcome for e in evals], dtype=float)


def outcome_interval(evals: list[Evaluation], outcome: str = "goal", *, fixed: bool = False) -> Interval:
    """The rate of ``outcome`` over the seeds of ``evals`` and the same episodes, with its 95% interval
    over seeds and layouts (:func:`~thesis_lib.core.stats.crossed_interval`); for a ``fixed`` policy
    (the reactive controller: no training seed), Wilson's over its episodes."""
    if fixed:
        if len(evals) != 1:
            raise ValueError(f"a fixed policy has one evaluation, got {len(evals)}")
        return episode_interval(evals[0].outcome == outcome)
    return crossed_interval(outcome_table(evals, outcome))


#: Episodes of an evaluation played side by side, one env each (:mod:`thesis_lib.rl.rollout`).
LANES = 100


def lockstep_envs(env_config: NavConfig, episodes: int) -> list[MaplessNavEnv]:
    """``min(episodes, LANES)`` envs of ``env_config`` with full resets, to evaluate a policy in lockstep."""
    return [
        MaplessNavEnv(dataclasses.replace(env_config, reset_mode="full")) for _ in range(min(episodes, LANES))
    ]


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

    played = run_episodes(
        policy,
        lockstep_envs(env_config, episodes),
        spawn_seeds(seed, episodes),
        reset_options={"mode": "full"},
        on_step=on_step,
    )
    outcomes = [e.final_info["outcome"] for e in played]
    start = np.array([float(e.reset_info["d"]) for e in played])
    ratio = np.array(
        [
            float(e.final_info["path_length"]) / d if o == "goal" else np.nan
            for e, o, d in zip(played, outcomes, start)
        ]
    )
    return Evaluation(
        np.array(outcomes),
        np.array([e.final_info["steps"] for e in played]),
        np.array([e.total_reward for e in played]),
        start,
        ratio,
        np.array([min(c) for c in clearances]),
        np.array([np.mean(c) for c in clearances]),
        unsensed,
        contact,
        np.array([np.mean(np.array(a)[:, 0]) for a in actions]),
        np.array([np.mean(np.abs(np.array(a)[:, 1])) for a in actions]),
    )


@dataclass(frozen=True)
class EvalJob:
    """Evaluate the actor of run ``(run, run_seed)`` on ``env`` (suite ``suite``) for ``episodes``
    episodes; ``batch``: the seeds it was trained with in one batched job (:func:`train_runs`)."""

    run: RunConfig
    run_seed: int
    suite: str
    env: NavConfig
    episodes: int
    batch: tuple[int, ...] = ()  # the seeds the run was trained with as one batched model (empty: alone)


def evaluate_run(job: EvalJob, seed: int) -> Evaluation:
    """The trained actor of ``job.run`` on ``job.env``, deterministic and in eval mode (spec 3.4)."""
    policy = trained_run(job.run, job.run_seed, job.batch).result.policy()
    return evaluate_policy(policy, job.env, episodes=job.episodes, seed=seed)


def agent_eval_job(
    profile: str | None, agent: str, sensor: str, seed: int, suite_name: str, env: NavConfig, episodes: int
) -> EvalJob:
    """The evaluation of ``agent``'s run of ``seed`` (with ``sensor``) on ``env``, named ``suite_name``."""
    config = agent_config(profile, agent, sensor=sensor)
    batch = tuple(agent_seeds(profile, agent)) if batchable(config) else ()
    return EvalJob(config, seed, suite_name, env, episodes, batch)


def evaluation_jobs(profile: str | None = None) -> list[tuple[str, EvalJob, int]]:
    """``(agent label, job, episode seed)``: every run of both agents on every suite, on the same
    fixed episodes."""
    episodes = budget("navigation", profile)["suite_episodes"]
    return [
        (
            agent_label(agent, sensor),
            agent_eval_job(profile, agent, sensor, seed, name, suite(name, sensor=sensor), episodes),
            EVAL_SEED,
        )
        for agent in AGENTS
        for sensor in SENSORS
        for seed in agent_seeds(profile, agent)
        for name in EVAL_SUITES
    ]


def evaluations(profile: str | None = None) -> dict[tuple[str, str], list[Evaluation]]:
    """``{(agent label, suite): [evaluation per seed]}`` for both agents (:func:`agent_label`)."""
    jobs = evaluation_jobs(profile)
    return grouped(
        [(label, job.suite) for label, job, _ in jobs],
        run_jobs(evaluate_run, [(job, seed) for _, job, seed in jobs], desc="evaluation suites"),
    )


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
        label=runs[0].config.label,
        edges=edges,
        values={k: np.array(v) for k, v in values.items()},
        rates={k: np.array(v) for k, v in rates.items()},
        eval_steps=np.asarray(evaluations[0]["step"]),
        eval_success=np.array([e["success_rate"] for e in evaluations]),
        eval_collision=np.array([e["collision_rate"] for e in evaluations]),
        seeds=tuple(run.seed for run in runs),
        episodes=tuple(len(run.result.episodes["episode"]) for run in runs),
        wall_time_s=tuple(run.wall_time_s for run in runs),
    )


# --- what a stored run keeps of a training run -------------------------------------------------------


@dataclass(frozen=True)
class EvalCurve:
    """The deterministic evaluations made while training, one row per seed."""

    steps: np.ndarray
    success: np.ndarray  # (seeds, evaluations)


def eval_curve(runs: list[TrainRun]) -> EvalCurve:
    """The evaluations made while training ``runs`` (the seeds of one setting)."""
    evaluations = [run.result.evaluations for run in runs]
    return EvalCurve(np.asarray(evaluations[0]["step"]), np.array([e["success_rate"] for e in evaluations]))


def evaluation_data(evaluation: Evaluation) -> dict:
    """``evaluation`` as plain lists, for a stored run's JSON (:func:`evaluation_from_data` reverses it)."""
    return {f.name: getattr(evaluation, f.name).tolist() for f in dataclasses.fields(Evaluation)}


def evaluation_from_data(data: dict) -> Evaluation:
    """The :class:`Evaluation` stored as ``data`` (JSON keeps NaN as ``None``; they come back as NaN)."""

    def restored(values: list) -> np.ndarray:
        return np.array(values, dtype=float) if any(v is None for v in values) else np.array(values)

    return Evaluation(**{f.name: restored(data[f.name]) for f in dataclasses.fields(Evaluation)})


#: env steps of a stored run's cheap check (:func:`first_episodes_again`)
CHECK_STEPS = 2_000


def first_episodes(run: TrainRun) -> dict:
    """Outcomes and returns of the training episodes that ended within the first ``CHECK_STEPS`` steps."""
    episodes = run.result.episodes
    first = episodes["global_step"] <= CHECK_STEPS
    return {"outcomes": episodes["outcome"][first].tolist(), "returns": episodes["return"][first].tolist()}


def first_episodes_again(config: RunConfig, seeds: tuple[int, ...]) -> dict:
    """:func:`first_episodes` of the first seed's run of ``config``, from runs of only ``CHECK_STEPS``
    steps trained as the long ones were: all ``seeds`` as one batched model where
    :func:`batchable`, else the first seed alone.

    A run's first steps do not depend on its length (evaluations draw on none of the training's random
    streams), so the short run plays the long one's first episodes, bit for bit.
    """
    short = dataclasses.replace(config, agent=dataclasses.replace(config.agent, total_steps=CHECK_STEPS))
    run = train_runs(short, tuple(seeds))[0] if batchable(config) else train_run(short, seeds[0])
    return first_episodes(run)


def grouped(keys, results) -> dict:
    """``{key: [results with that key, in order]}``: the per-seed results of a sweep, by setting."""
    table: dict = {}
    for key, result in zip(keys, results):
        table.setdefault(key, []).append(result)
    return table


def training(profile: str | None = None, agent: str = "working") -> dict[str, TrainingCurves]:
    """Figures R1-R6 of the spec (sec. 7; thesis sec. 5.2.6 is missing): ``agent``'s laser and depth
    runs, by :func:`agent_label`."""
    return {
        agent_label(agent, sensor): training_curves(agent_runs(profile, agent, sensor)) for sensor in SENSORS
    }


def thesis_training(profile: str | None = None) -> dict[str, TrainingCurves]:
    """:func:`training` of the thesis-literal agent."""
    return training(profile, "thesis")


# --- evaluation suites (R8), trajectories (R7), robustness (R9), larger arenas (R10) ---------------


def controller_run(env: NavConfig, episodes: int) -> Evaluation:
    """The reactive controller (:mod:`~thesis_lib.navigation.controller`) on ``episodes`` fixed episodes
    of ``env`` (the evaluation seed): what a hand-written controller does where the agents are scored."""
    return evaluate_policy(ReactiveController(env), env, episodes=episodes, seed=EVAL_SEED)


def controller_label(sensor: str) -> str:
    """How figures and tables name the reactive controller reading ``sensor``."""
    return f"{sensor}, reactive controller"


def suites(profile: str | None = None) -> dict[tuple[str, str], list[Evaluation]]:
    """Figure R8 of the spec (thesis sec. 5.3.1 is missing): every run of both agents on every suite,
    and the reactive controller on the same episodes (keys ``(controller_label(sensor), suite)``)."""
    table = evaluations(profile)
    episodes = budget("navigation", profile)["suite_episodes"]
    jobs = [
        (controller_label(sensor), name, suite(name, sensor=sensor))
        for sensor in SENSORS
        for name in EVAL_SUITES
    ]
    runs = run_jobs(controller_run, [(env, episodes) for _, _, env in jobs], desc="reactive controller")
    return table | {(label, name): [run] for (label, name, _), run in zip(jobs, runs)}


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
    return dict(
        zip(TIMEOUT_KINDS, (float(still.mean()), float(circled.mean()), float((~still & ~circled).mean())))
    )


@dataclass(frozen=True)
class Behaviour:
    """The E0 evaluations of both agents' runs by :func:`agent_label`, and the thresholds of
    :func:`timeout_kinds`."""

    groups: dict[str, list[Evaluation]]
    still: float = STILL
    circling: float = CIRCLING


def behaviour(profile: str | None = None) -> Behaviour:
    """Each run's E0 episodes (the suite evaluation, no new rollouts), by agent and sensor: the mean
    commands of every episode and how it ended, to see how an agent that does not reach the
    target fails."""
    table = evaluations(profile)
    labels = [agent_label(agent, sensor) for agent in AGENTS for sensor in SENSORS]
    return Behaviour({label: table[(label, "E0")] for label in labels})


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
    """The paths of run ``(run, run_seed)`` (of the batched job ``batch`` if not empty) on ``suite``."""

    run: RunConfig
    run_seed: int
    suite: str
    episodes: int
    batch: tuple[int, ...] = ()


def trajectory_run(job: TrajectoryJob, seed: int) -> list[Trajectory]:
    """The paths of the trained policy on the first ``episodes`` fixed episodes of ``job.suite``."""
    policy = trained_run(job.run, job.run_seed, job.batch).result.policy()
    env = MaplessNavEnv(suite(job.suite, sensor=job.run.env.sensor))
    paths = []
    for episode_seed in spawn_seeds(seed, job.episodes):
        obs, _ = env.reset(seed=episode_seed, options={"mode": "full"})
        obstacles, target = tuple(np.array(p) for p in env.obstacle_polygons), np.array(env.target)
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs[None])[0])
            if terminated or truncated:
                break
        paths.append(
            Trajectory(env.config.arena_size, obstacles, target, np.array(env.trajectory), info["outcome"])
        )
    return paths


def trajectories(profile: str | None = None, suite_name: str = "E0") -> list[Trajectory]:
    """Figure R7 of the spec: the working agent's first laser run on six fixed episodes (the same as
    every suite's first)."""
    job = agent_eval_job(
        profile, "working", "laser", agent_seeds(profile)[0], suite_name, suite(suite_name), 6
    )
    return run_jobs(
        trajectory_run,
        [(TrajectoryJob(job.run, job.run_seed, suite_name, 6, job.batch), EVAL_SEED)],
        desc="trajectories",
    )[0]


#: R9: multiples of the E2 sensor noise, and observation latencies in control steps.
NOISE_SCALES: tuple[float, ...] = (0.0, 1.0, 2.0, 4.0, 8.0)
LATENCIES: tuple[int, ...] = (0, 1, 2, 4)


def noisy(config: NavConfig, scale: float) -> NavConfig:
    """``config`` with ``scale`` times the E2 laser noise (spec sec. 8.1): range noise, dropout, jitter."""
    e2 = suite("E2", sensor=config.sensor)
    return dataclasses.replace(
        config,
        range_noise_const=scale * e2.range_noise_const,
        range_noise_prop=scale * e2.range_noise_prop,
        range_noise_quad=scale * e2.range_noise_quad,
        range_dropout=min(1.0, scale * e2.range_dropout),
        beam_jitter_deg=scale * e2.beam_jitter_deg,
        range_quantum=e2.range_quantum if scale > 0 else 0.0,
    )


@dataclass(frozen=True)
class Robustness:
    """Success of the working agent's first laser run against sensor noise and observation latency."""

    noise_scales: tuple[float, ...]
    noise: list[Evaluation]
    latencies: tuple[int, ...]
    latency: list[Evaluation]


def robustness(profile: str | None = None) -> Robustness:
    """Figure R9 of the spec: the working agent's first laser run, E0 layouts, one realism knob turned
    at a time."""
    seed = agent_seeds(profile)[0]
    episodes = budget("navigation", profile)["sweep_episodes"]
    e0 = suite("E0", sensor="laser")
    envs = [noisy(e0, k) for k in NOISE_SCALES] + [
        dataclasses.replace(e0, obs_latency=(k, k)) for k in LATENCIES
    ]
    names = [f"noise x{k:g}" for k in NOISE_SCALES] + [f"latency {k}" for k in LATENCIES]
    results = run_jobs(
        evaluate_run,
        [
            (agent_eval_job(profile, "working", "laser", seed, name, env, episodes), EVAL_SEED)
            for name, env in zip(names, envs)
        ],
        desc="robustness",
    )
    return Robustness(NOISE_SCALES, results[: len(NOISE_SCALES)], LATENCIES, results[len(NOISE_SCALES) :])


# --- the stable-baselines3 reference ---------------------------------------------------------------


@dataclass(frozen=True)
class SB3Config:
    """stable-baselines3's DDPG on the training env, with the main run's budget and width.

    Not in the thesis or the spec: a calibration of the library's agent against an established
    implementation. No field has a default; :func:`sb3_config` takes them from the profile.
    """

    env: NavConfig = setting(
        MISSING, "REC (the book's choice)", "the main laser run's training world", instance=NavConfig
    )
    algo: str = setting(
        MISSING,
        "REC (the book's choice)",
        'stable-baselines3\'s algorithm ("ddpg": the reference)',
        choices=SB3_ALGOS,
    )
    total_steps: int = setting(
        MISSING, "REC §5.6", "environment steps (the main run's budget)", integer=True, low=1
    )
    width: int = setting(
        MISSING,
        "REC §5.6",
        "units of both hidden layers of the MLP actor and critic (the main run's width)",
        integer=True,
        low=1,
    )
    batch_size: int = setting(MISSING, "REC §5.6", "minibatch size (the main run's)", integer=True, low=1)
    learning_starts: int = setting(
        MISSING,
        "REC §5.5",
        "transitions before the first update (the main run's warm-up)",
        integer=True,
        low=0,
    )
    eval_episodes: int = setting(
        MISSING,
        "REC §8.1",
        "fixed E0 episodes that score the trained policy (the suites' count)",
        integer=True,
        low=1,
    )
    tau: float = setting(
        1e-3,
        "REC §5.5",
        "soft target-update rate (the agent it is set beside)",
        low=0.0,
        high=1.0,
        low_open=True,
    )
    learning_rate: float = setting(
        1e-3,
        "EXT (SB3's default)",
        "one learning rate for the actor and the critic",
        low=0.0,
        low_open=True,
    )
    gradient_steps: int = setting(
        1, "THESIS Algorithm 1", "gradient updates after each env step", integer=True, low=1
    )

    def __post_init__(self) -> None:
        validate(self)


SB3Config.__doc__ = parameters_docstring(SB3Config)


@dataclass(frozen=True)
class SB3Run:
    """A finished stable-baselines3 run: its training log, its trained policy's E0 evaluation, and
    the trained run itself (:meth:`SB3Result.policy`)."""

    episodes: dict[str, np.ndarray]
    e0: Evaluation
    wall_time_s: float
    result: SB3Result


def sb3_run(config: SB3Config, seed: int) -> SB3Run:
    result = train_sb3(
        MaplessNavEnv(config.env),
        algo=config.algo,
        total_steps=config.total_steps,
        width=config.width,
        seed=seed,
        learning_starts=config.learning_starts,
        batch_size=config.batch_size,
        tau=config.tau,
        learning_rate=config.learning_rate,
        gradient_steps=config.gradient_steps,
    )
    e0 = evaluate_policy(
        result.policy(), suite("E0", sensor=config.env.sensor), episodes=config.eval_episodes, seed=EVAL_SEED
    )
    return SB3Run(result.episodes, e0, result.wall_time_s, result)


def sb3_config(profile: str | None = None) -> SB3Config:
    b = budget("navigation", profile)
    return SB3Config(
        env=run_config(profile).env,
        algo="ddpg",
        total_steps=b["train_steps"],
        width=b["width"],
        batch_size=b["batch_size"],
        learning_starts=b["warmup"],
        eval_episodes=b["suite_episodes"],
    )


def sb3_td3_config(profile: str | None = None) -> SB3Config:
    """stable-baselines3's TD3 beside the working agent: its training world, env steps, width, batch,
    warm-up, target-update rate, learning rate and updates per step (SB3's MLPs have two hidden layers,
    as the working agent's)."""
    working = agent_config(profile, "working").agent
    return SB3Config(
        env=agent_config(profile, "working").env,
        algo="td3",
        total_steps=working.total_steps,
        width=working.net.width,
        batch_size=working.batch_size,
        learning_starts=working.warmup,
        eval_episodes=budget("navigation", profile)["suite_episodes"],
        tau=working.tau,
        learning_rate=working.critic_lr,
        gradient_steps=working.updates_per_step,
    )


@dataclass(frozen=True)
class Reference:
    """One of the Part's agents (laser runs) and stable-baselines3's run with the same env and budget,
    on the same E0 episodes; ``ours_label`` and ``sb3_label`` name them in the figure."""

    ours: TrainingCurves
    ours_e0: list[Evaluation]
    sb3: SB3Run
    sb3_binned_return: np.ndarray
    sb3_binned_goal: np.ndarray
    ours_label: str
    sb3_label: str


def _reference(profile: str | None, agent: str, config: SB3Config, labels: tuple[str, str]) -> Reference:
    sb3 = run_jobs(sb3_run, [(config, BASE_SEED)], desc=f"SB3 {config.algo.upper()}")[0]
    label = agent_label(agent, "laser")
    ours = training(profile, agent)[label]
    n_bins = len(ours.edges) - 1
    bins = np.clip(np.searchsorted(ours.edges, sb3.episodes["global_step"], side="left") - 1, 0, n_bins - 1)
    return Reference(
        ours,
        evaluations(profile)[(label, "E0")],
        sb3,
        _binned(bins, np.asarray(sb3.episodes["return"], float), n_bins),
        _binned(bins, (np.asarray(sb3.episodes["outcome"]) == "goal").astype(float), n_bins),
        *labels,
    )


def sb3_reference(profile: str | None = None) -> Reference:
    """The thesis-literal agent beside stable-baselines3's DDPG with the same budget."""
    labels = ("thesis_lib DDPG, thesis recipe (Figs 5.3-5.4 nets)", "stable-baselines3 DDPG (MLP)")
    return _reference(profile, "thesis", sb3_config(profile), labels)


def sb3_td3_reference(profile: str | None = None) -> Reference:
    """The working agent beside stable-baselines3's TD3 with its env, budget and learner settings."""
    labels = ("thesis_lib, working agent", "stable-baselines3 TD3")
    return _reference(profile, "working", sb3_td3_config(profile), labels)
