"""Experiments of Part III: FQI with tree ensembles vs DQN on DeepTraffic (thesis 002 ch. 5, reconstructed).

Thesis 002's experiment chapter is missing from the source, so its protocol is reconstructed
(spec sec. 4): every value below that the thesis does not state is a field of
:class:`ProtocolConfig` or :class:`DQNRunConfig` whose provenance tag (the library's configuration
idiom, :mod:`thesis_lib.core.config`) says REC, and the budgets (batch sizes, iterations, runs,
transitions) come from ``profiles.budget("highway")``.

One function per figure or table, each returning plain data:

- :func:`baselines`: the fixed policies under the game's protocol (claim C14);
- :func:`fqi_experiment`: batches R (random) and E (epsilon-greedy around the recovered policy),
  FQI with extra-trees on both, evaluated at every iteration (Figs 5.5 and 5.6; C1, C4-C6);
- :func:`batch_r_seeds`: batch R over several seeds, evaluated at every fifth iteration (Fig 5.5a);
- :func:`dqn_experiment`: DT-DQN's learning curve (C3, C15) and the Fig 5.3 network;
- :func:`data_efficiency`: FQI and DQN at equal numbers of transitions (C2);
- :func:`tree_families`: FQI with each tree family of sec. 3.3 (C7, C12);
- :func:`sb3_reference`: stable-baselines3's DQN on the same env and budget, to calibrate ours;
- :func:`claims`: the Part's ledger, C1 to C16.
"""

from __future__ import annotations

import io
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.profiles import budget
from thesis_lib.core.runner import run_jobs
from thesis_lib.core.seeding import spawn_seeds
from thesis_lib.core.stats import mean_ci
from thesis_lib.highway import deeptraffic as dt
from thesis_lib.highway import env as traffic_env
from thesis_lib.highway import fqi
from thesis_lib.highway.fqi import FQIIteration, QFunction, Transitions, fitted_q_iteration
from thesis_lib.highway.render import render_relative_grid, render_road
from thesis_lib.highway.sb3 import DeepTrafficSB3VecEnv
from thesis_lib.highway.trees import ensemble_kernel, fqi_regressors, make_regressor
from thesis_lib.rl import dqn as dqn_lib
from thesis_lib.rl import tabular

NOTEBOOK_SIMULATOR = "notebooks/highway/deeptraffic.md"
NOTEBOOK_TREES = "notebooks/highway/fqi_trees.md"
NOTEBOOK_DQN = "notebooks/highway/dqn.md"
NOTEBOOK_FQI = "notebooks/highway/fqi_experiments.md"
NOTEBOOK_CLAIMS = "notebooks/highway/conclusions.md"
BASE_SEED = 2020
HELDOUT_SEED = dt.EVALUATION_SEED + 1  # evaluation runs for re-scoring a selected iterate
BASELINES = ("noop", "accelerate", "decelerate", "random", "gap-seeking")
#: The tree families of thesis 002 sec. 3.3 (:func:`thesis_lib.highway.trees.make_regressor`).
TREE_FAMILIES = ("cart", "bagging", "extra-trees", "totally-randomized", "kd-tree")


# --- the protocol --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ProtocolConfig:
    """The reconstructed FQI protocol of thesis 002 ch. 5 (spec sec. 4.2-4.5).

    The thesis states, through the captions of its figures, the regressor (extra-trees), the two
    batches (pure random; epsilon-greedy around a recovered policy) and the 500 evaluation runs;
    every other value is REC. The class defaults are the thesis-scale sizes (spec sec. 4.8); the
    profiles' budgets replace them (:func:`protocol`). Each field carries its provenance.
    """

    env: dt.DeepTrafficConfig = setting(
        dt.DeepTrafficConfig(observation="compact"),
        "REC §4.2",
        'the state: the "relative grid" of Fig 5.4 is unknown; the compact relative encoding (per lane: free '
        "patches and speed of the car ahead and behind, a car alongside; the ego's speed, lane, gas, "
        "lane-change flag), 29 features for a 5-lane, 20 + 5 patch window",
        instance=dt.DeepTrafficConfig,
    )
    gamma: float = setting(0.9, "REC §4.4", "discount factor of FQI", low=0.0, high=1.0, high_open=True)
    epsilon: float = setting(
        0.2,
        "REC §4.3",
        "exploration rate of the epsilon-greedy behaviour that collects batch E (the thesis names the "
        "epsilon-greedy batch, not its epsilon)",
        low=0.0,
        high=1.0,
    )
    regressor: str = setting(
        "extra-trees",
        "THESIS Fig 5.5",
        'the FQI regressor ("FQI with extra trees"; the other tree families of sec. 3.3 for the '
        "comparisons); extra-trees with K = all inputs, no bootstrap (spec §4.4)",
        choices=TREE_FAMILIES,
    )
    batch_transitions: int = setting(
        49_500,
        "REC §4.3",
        "transitions per batch, whole runs of 66 decisions (about 50,000: 750 runs; the profile's budget, "
        "spec §4.8)",
        integer=True,
        low=1,
    )
    fqi_iterations: int = setting(
        30, "REC §4.4", "FQI iterations T (the profile's budget)", integer=True, low=1
    )
    n_trees: int = setting(
        50,
        "REC §4.4",
        "trees of the ensemble M (Ernst et al. 2005; the profile's budget)",
        integer=True,
        low=1,
    )
    min_samples_split: int = setting(
        2,
        "REC §4.4",
        "n_min, the smallest node that is split (Ernst et al. 2005; the profile's budget, 5 in the book)",
        integer=True,
        low=2,
    )
    eval_runs: int = setting(
        500,
        "THESIS Fig 5.5",
        'evaluation runs of 2000 frames per policy ("average speed over 500 runs"; the profile\'s budget)',
        integer=True,
        low=1,
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.batch_transitions % self.env.full_decisions:
            raise ValueError(
                f"batch_transitions must be a multiple of {self.env.full_decisions} (whole runs)"
            )


ProtocolConfig.__doc__ = parameters_docstring(ProtocolConfig)


def protocol(profile: str | None = None, **changes) -> ProtocolConfig:
    """The protocol with the profile's budgets (and any field overridden by ``changes``)."""
    b = budget("highway", profile)
    config = ProtocolConfig(
        batch_transitions=b["batch_transitions"],
        fqi_iterations=b["fqi_iterations"],
        n_trees=b["n_trees"],
        min_samples_split=b["min_samples_split"],
        eval_runs=b["eval_runs"],
    )
    return replace(config, **changes)


@dataclass
class GreedyQ:
    """The greedy policy of a Q-function, ties toward action 0 (spec sec. 4.5); picklable."""

    q_function: QFunction

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.q_function.greedy(obs)


@dataclass
class EpsilonGreedy:
    """With probability epsilon a uniformly random action, else ``policy``'s (the batch E behaviour)."""

    policy: dt.Policy
    epsilon: float
    seed: int
    _rng: np.random.Generator = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        actions = np.asarray(self.policy(obs))
        explore = self._rng.random(len(obs)) < self.epsilon
        return np.where(explore, self._rng.integers(0, len(dt.ACTIONS), size=len(obs)), actions)


def collect_batch(policy: dt.Policy, env: dt.DeepTrafficConfig, n_transitions: int, seed: int) -> Transitions:
    """A batch of whole runs of 66 decisions following ``policy`` (spec sec. 4.3).

    Transitions are never terminal: DeepTraffic has no terminal states, and the end of a run is a
    truncation, so FQI always bootstraps (spec sec. 6 item 13).
    """
    decisions = env.full_decisions
    if n_transitions % decisions:
        raise ValueError(
            f"n_transitions={n_transitions} must be a multiple of the {decisions} decisions of a run"
        )
    runs = n_transitions // decisions
    batch = dt.TrafficBatch(env, dt.run_keys(seed, runs))
    states, actions, rewards, next_states = [], [], [], []
    obs = batch.observe()
    for _ in range(decisions):
        action = np.asarray(policy(obs))
        next_obs, reward = batch.decide(action)
        states.append(obs), actions.append(action), rewards.append(reward), next_states.append(next_obs)
        obs = next_obs

    def stack(rows: list[np.ndarray]) -> np.ndarray:  # run-major order: each run's decisions in a row
        return np.stack(rows, axis=1).reshape(runs * decisions, *rows[0].shape[1:])

    return Transitions(
        stack(states),
        stack(actions),
        stack(rewards),
        stack(next_states),
        np.zeros(runs * decisions, dtype=bool),
    )


# --- baselines ----------------------------------------------------------------------------------------


def baseline_policy(name: str, env: dt.DeepTrafficConfig, seed: int) -> dt.Policy:
    """A baseline of spec sec. 4.5 by name (:data:`BASELINES`)."""
    if name == "gap-seeking":
        return dt.gap_seeking_policy(env)
    return dt.fixed_policy(name, seed=seed)


def baselines_run(config: ProtocolConfig, seed: int) -> dict[str, np.ndarray]:
    """Per-run mph of every baseline policy, on the shared evaluation seeds."""
    return {
        name: dt.evaluate(baseline_policy(name, config.env, seed), config.env, runs=config.eval_runs).runs_mph
        for name in BASELINES
    }


def baselines(profile: str | None = None) -> dict[str, np.ndarray]:
    """The fixed policies (do-nothing, accelerate, decelerate, random, gap-seeking) over
    ``eval_runs`` runs."""
    return run_jobs(baselines_run, [(protocol(profile), BASE_SEED)], desc="baselines")[0]


# --- FQI over iterations (Figs 5.5, 5.6) -------------------------------------------------------------


@dataclass(frozen=True)
class FQICurve:
    """FQI on one batch: the greedy policy's evaluation and the convergence record at each iteration."""

    mean: np.ndarray  # per-iteration mean over runs (mph)
    sd: np.ndarray
    median: np.ndarray
    ci_low: np.ndarray  # 95% bootstrap interval of the mean over runs
    ci_high: np.ndarray
    sup_diff: np.ndarray  # ||Q_n - Q_{n-1}||_inf on the batch rows
    q_min: np.ndarray
    q_max: np.ndarray
    lower_bound: np.ndarray  # eq. 3.5, the sharp form
    upper_bound: np.ndarray
    abs_bound: float  # B_r / (1 - gamma)
    within_bounds: np.ndarray
    fit_seconds: np.ndarray
    best_iteration: int  # 1-based
    best_runs_mph: np.ndarray  # on the evaluation runs that chose it
    best_heldout_runs_mph: np.ndarray  # on other runs (HELDOUT_SEED): an unbiased score
    final_runs_mph: np.ndarray

    @property
    def iterations(self) -> np.ndarray:
        return np.arange(1, len(self.mean) + 1)


def _regressors(config: ProtocolConfig, seed: int):
    """The protocol's regressor at each FQI iteration. One thread: a forest's threaded predict sums its
    trees in a varying order, and the rounding differences flip near-ties of the max in the targets, so
    runs would not repeat exactly."""
    return fqi_regressors(
        config.regressor,
        n_estimators=config.n_trees,
        min_samples_split=config.min_samples_split,
        random_state=seed,
        n_jobs=1,
    )


def _fqi_curve(
    batch: Transitions, config: ProtocolConfig, seed: int, desc: str
) -> tuple[FQICurve, QFunction]:
    """Run FQI and evaluate the greedy policy of every iterate; return the curve and the best iterate.

    Each iterate is evaluated in a background thread while the next one is fitted (the tree fits run
    outside Python's lock), at most one evaluation at a time. The scores depend only on the iterate and
    the evaluation seeds, so the overlap changes the timing, not the numbers.
    """
    evaluations: list[Future] = []
    pool = ThreadPoolExecutor(max_workers=1)

    def evaluate(n: int, q_function: QFunction) -> None:
        if evaluations:
            evaluations[-1].result()  # keep one evaluation in flight
        policy = GreedyQ(q_function)  # each iterate is a new regressor, so this one stays as it is
        evaluations.append(
            pool.submit(lambda: (policy, dt.evaluate(policy, config.env, runs=config.eval_runs).runs_mph))
        )

    with pool:
        result = fitted_q_iteration(
            batch,
            _regressors(config, seed),
            n_actions=len(dt.ACTIONS),
            gamma=config.gamma,
            n_iterations=config.fqi_iterations,
            callback=evaluate,
            progress_desc=desc,
        )
        policies, per_run = zip(*(future.result() for future in evaluations))
    best = int(np.argmax([r.mean() for r in per_run]))  # the first of equal means
    # the best iterate is chosen on the evaluation runs, so its score there is biased upwards:
    # score it again on runs it was not chosen on
    heldout = dt.evaluate(policies[best], config.env, runs=config.eval_runs, seed=HELDOUT_SEED).runs_mph
    runs = np.array(per_run)
    low, high = zip(*(mean_ci(r)[1:] for r in runs)) if len(runs[0]) > 1 else (runs.mean(1), runs.mean(1))
    iterations: list[FQIIteration] = result.iterations
    curve = FQICurve(
        mean=runs.mean(axis=1),
        sd=runs.std(axis=1, ddof=1),
        median=np.median(runs, axis=1),
        ci_low=np.array(low, float),
        ci_high=np.array(high, float),
        sup_diff=np.array([it.sup_diff for it in iterations]),
        q_min=np.array([it.q_min for it in iterations]),
        q_max=np.array([it.q_max for it in iterations]),
        lower_bound=np.array([it.lower_bound for it in iterations]),
        upper_bound=np.array([it.upper_bound for it in iterations]),
        abs_bound=iterations[0].abs_bound,
        within_bounds=np.array([it.within_abs_bound and it.within_sharp_bounds for it in iterations]),
        fit_seconds=np.array([it.fit_seconds for it in iterations]),
        best_iteration=best + 1,
        best_runs_mph=runs[best],
        best_heldout_runs_mph=heldout,
        final_runs_mph=runs[-1],
    )
    return curve, policies[best].q_function


@dataclass(frozen=True)
class FQIExperiment:
    """Both batches of thesis 002 Fig 5.5/5.6 and FQI on each."""

    config: ProtocolConfig
    rewards_random: np.ndarray  # batch R's rewards (mph), Fig 5.6a
    rewards_egreedy: np.ndarray  # batch E's, Fig 5.6b
    random: FQICurve  # Fig 5.5a
    egreedy: FQICurve  # Fig 5.5b
    animation_gif: bytes  # the best batch-E policy driving, for the book


def fqi_experiment_run(config: ProtocolConfig, seed: int) -> FQIExperiment:
    """Batch R, FQI on it, the recovered policy (its best iterate), batch E around it, FQI on E."""
    batch_r = collect_batch(dt.fixed_policy("random", seed=seed), config.env, config.batch_transitions, seed)
    curve_r, recovered = _fqi_curve(batch_r, config, seed, "FQI on batch R")
    behaviour = EpsilonGreedy(GreedyQ(recovered), config.epsilon, seed + 1)
    batch_e = collect_batch(behaviour, config.env, config.batch_transitions, seed + 1)
    curve_e, best_e = _fqi_curve(batch_e, config, seed + 1000, "FQI on batch E")
    return FQIExperiment(
        config,
        batch_r.rewards,
        batch_e.rewards,
        curve_r,
        curve_e,
        animation_gif(GreedyQ(best_e), config.env, seed=seed),
    )


def fqi_experiment(profile: str | None = None) -> FQIExperiment:
    """The cached FQI experiment under ``profile``: one seed, every iterate evaluated (the other seeds
    of batch R are :func:`batch_r_seeds`; see the chapter for the budget)."""
    return run_jobs(fqi_experiment_run, [(protocol(profile), BASE_SEED)], desc="FQI experiment")[0]


@dataclass(frozen=True)
class Fig55:
    """The data of thesis 002 Fig 5.5: the FQI experiment, and the levels drawn beside it."""

    experiment: FQIExperiment
    baselines: dict[str, np.ndarray]
    dqn_mean: float
    batch_r_seeds: BatchRSeeds


def fig_5_5(profile: str | None = None) -> Fig55:
    """Fig 5.5 (a, b): FQI over iterations on both batches, with do-nothing, random and DT-DQN, and
    batch R over several seeds."""
    return Fig55(
        fqi_experiment(profile),
        baselines(profile),
        float(dqn_experiment(profile).final_runs_mph.mean()),
        batch_r_seeds(profile),
    )


def fig_5_6(profile: str | None = None) -> FQIExperiment:
    """Fig 5.6 (a, b): the reward distributions of batches R and E."""
    return fqi_experiment(profile)


def fqi_bound(profile: str | None = None) -> FQIExperiment:
    """Eq. 3.5 at every iterate of the FQI experiment, and the successive gaps."""
    return fqi_experiment(profile)


def animation_gif(
    policy: dt.Policy, env: dt.DeepTrafficConfig, *, seed: int, decisions: int = 12, frame_step: int = 3
) -> bytes:
    """A GIF of ``policy`` driving one road, its perception window drawn on (every
    ``frame_step``-th frame)."""
    from PIL import Image

    batch = dt.TrafficBatch(env, dt.run_keys(seed + 7, 1))
    images: list[Image.Image] = []

    def draw(b: dt.TrafficBatch) -> None:
        if b.frame % frame_step == 0:
            images.append(Image.fromarray(render_road(b, 0, overlay="perception", scale=1)))

    obs = batch.observe()
    for _ in range(decisions):
        obs, _ = batch.decide(np.asarray(policy(obs)), on_frame=draw)
    out = io.BytesIO()
    images[0].save(out, format="GIF", save_all=True, append_images=images[1:], duration=45, loop=0)
    return out.getvalue()


# --- DQN (Fig 5.3, the learning curve) --------------------------------------------------------------


@dataclass(frozen=True)
class DQNRunConfig:
    """DT-DQN on DeepTraffic (spec sec. 4.6; every value REC, the thesis's being lost with its ch. 5).

    ``n_envs`` roads are stepped together, each transition still followed by one update. ConvNetJS
    drives one road; 50 roads make a transition about three times cheaper to simulate than 10 (the
    batched frame's cost is mostly per call, not per road). Each field carries its provenance.
    """

    env: dt.DeepTrafficConfig = setting(
        dt.DeepTrafficConfig(observation="grid", reward="deeptraffic"),
        "REC §4.6",
        "the game's own learning input (the grid cut-out, map / 100) over FQI's 5-lane, 20 + 5 patch window: "
        "125 inputs; the reward is the game's (N - 60) / 20, the signal its ConvNetJS brain learned from "
        "(affine in mph, so the same task)",
        instance=dt.DeepTrafficConfig,
    )
    dqn: dqn_lib.DQNConfig = setting(
        dqn_lib.DT_DQN,
        "REC §4.6",
        "the agent: the ConvNetJS-like DT-DQN of thesis_lib.rl.dqn.DT_DQN, with the profile's number of "
        "transitions",
        instance=dqn_lib.DQNConfig,
    )
    n_envs: int = setting(
        50,
        "REC: the book's choice",
        "roads stepped together, each transition followed by its own update (ConvNetJS drives one)",
        integer=True,
        low=1,
    )
    eval_every: int = setting(
        10_000,
        "REC §4.6",
        "transitions between two evaluations of the greedy policy (the profile's budget)",
        integer=True,
        low=1,
    )
    eval_runs: int = setting(
        50,
        "REC §4.6",
        "runs of each evaluation along the learning curve (the profile's budget)",
        integer=True,
        low=1,
    )
    final_eval_runs: int = setting(
        500,
        "REC §4.6",
        "runs of the final policy's evaluation (the 500 runs of the thesis's Fig 5.5)",
        integer=True,
        low=1,
    )

    def __post_init__(self) -> None:
        validate(self)


DQNRunConfig.__doc__ = parameters_docstring(DQNRunConfig)


def dqn_config(profile: str | None = None) -> DQNRunConfig:
    """DT-DQN (spec sec. 4.6) with the profile's number of transitions; burn-in and memory shrink with it."""
    b = budget("highway", profile)
    steps = b["dqn_steps"]
    agent = replace(
        dqn_lib.DT_DQN,
        total_steps=steps,
        burnin=min(dqn_lib.DT_DQN.burnin, steps // 10),
        experience_size=min(dqn_lib.DT_DQN.experience_size, steps),
    )
    return DQNRunConfig(
        dqn=agent,
        eval_every=b["dqn_eval_every"],
        eval_runs=b["dqn_eval_runs"],
        final_eval_runs=b["eval_runs"],
    )


@dataclass(frozen=True)
class DQNRun:
    """One DT-DQN training run (thesis 002 Algorithm 6): its evaluation curve and its final policy."""

    config: DQNRunConfig
    seed: int
    steps: np.ndarray  # transitions at each evaluation
    mean: np.ndarray  # mean speed (mph) of the greedy policy over eval_runs runs
    sd: np.ndarray
    final_runs_mph: np.ndarray  # the final policy over final_eval_runs runs
    behaviour_mph: np.ndarray  # mean speed of each training episode (epsilon-greedy), in order
    layers: list[dict]  # the network, for Fig 5.3
    wall_time_s: float


def dqn_run(config: DQNRunConfig, seed: int) -> DQNRun:
    """Train DT-DQN, evaluating the greedy policy every ``eval_every`` transitions."""
    eval_env = replace(config.env, reward="mph")

    def evaluate(policy: dt.Policy) -> tuple[float, float]:
        result = dt.evaluate(policy, eval_env, runs=config.eval_runs)
        return result.mean, result.sd

    envs = traffic_env.DeepTrafficVectorEnv(config.n_envs, **asdict(config.env))
    result = dqn_lib.train_dqn(
        envs, config.dqn, seed=seed, eval_fn=evaluate, eval_every=config.eval_every, progress_desc="DT-DQN"
    )
    final = dt.evaluate(dqn_lib.greedy_policy(result.network), eval_env, runs=config.final_eval_runs)
    steps, values = zip(*result.eval_curve)
    per_decision = result.episode_returns / result.episode_lengths  # in the training reward's units
    behaviour = (per_decision + 3.0) / 0.075 if config.env.reward == "deeptraffic" else per_decision
    return DQNRun(
        config,
        seed,
        np.array(steps),
        np.array([v[0] for v in values]),
        np.array([v[1] for v in values]),
        final.runs_mph,
        behaviour,
        dqn_lib.layer_table(result.network),
        result.wall_time_s,
    )


@dataclass(frozen=True)
class DQNSeeds:
    """DT-DQN trained from several seeds (the same configuration)."""

    runs: list[DQNRun]

    @property
    def config(self) -> DQNRunConfig:
        return self.runs[0].config

    @property
    def steps(self) -> np.ndarray:
        return self.runs[0].steps

    @property
    def curves(self) -> np.ndarray:
        """Mean speed at each evaluation, shape (seeds, evaluations)."""
        return np.array([run.mean for run in self.runs])

    @property
    def final_runs_mph(self) -> np.ndarray:
        """The final policies over the full evaluation, shape (seeds, runs)."""
        return np.array([run.final_runs_mph for run in self.runs])


def dqn_jobs(profile: str | None = None) -> list[tuple[DQNRunConfig, int]]:
    config = dqn_config(profile)
    return [(config, seed) for seed in spawn_seeds(BASE_SEED, budget("highway", profile)["seeds"])]


def dqn_experiment(profile: str | None = None) -> DQNSeeds:
    """DT-DQN under the profile's budget, from ``budget("highway")["seeds"]`` seeds."""
    return DQNSeeds(run_jobs(dqn_run, dqn_jobs(profile), desc="DT-DQN"))


def fig_5_3(profile: str | None = None) -> list[dict]:
    """The layers of the DT-DQN network (built, not trained: the drawing needs only its shape)."""
    config = dqn_config(profile)
    network = dqn_lib.QNetwork(config.env.obs_dim, len(dt.ACTIONS), config.dqn.hidden)
    return dqn_lib.layer_table(network)


# --- stable-baselines3 reference -------------------------------------------------------------------


@dataclass(frozen=True)
class SB3Config:
    """stable-baselines3's DQN with its own defaults, on the same env, transitions and gamma as DT-DQN.

    Fifty roads stepped together (as DT-DQN's), a training round every step (fifty transitions) with
    fifteen gradient steps: about SB3's default of one update per four transitions. Not in the thesis:
    a reference that calibrates the book's DQN; each field carries its provenance.
    """

    env: dt.DeepTrafficConfig = setting(
        dt.DeepTrafficConfig(observation="grid", reward="deeptraffic"),
        "REC §4.6",
        "DT-DQN's environment: the game's learning grid and reward",
        instance=dt.DeepTrafficConfig,
    )
    total_steps: int = setting(
        50_000,
        "REC §4.8",
        "transitions of training, DT-DQN's (the profile's budget; 50,000 in the book)",
        integer=True,
        low=1,
    )
    gamma: float = setting(0.9, "REC §4.6", "discount factor, DT-DQN's", low=0.0, high=1.0)
    n_envs: int = setting(
        50, "REC: the book's choice", "roads stepped together, as DT-DQN's", integer=True, low=1
    )
    gradient_steps: int = setting(
        15,
        "REC: the book's choice",
        "gradient steps per training round of n_envs transitions: about SB3's default of one update per four "
        "transitions",
        integer=True,
        low=1,
    )
    eval_runs: int = setting(
        500,
        "REC §4.5",
        "evaluation runs of the final greedy policy (the profile's budget)",
        integer=True,
        low=1,
    )

    def __post_init__(self) -> None:
        validate(self)


SB3Config.__doc__ = parameters_docstring(SB3Config)


def sb3_run(config: SB3Config, seed: int) -> np.ndarray:
    """Train SB3's DQN and return the per-run mph of its greedy policy."""
    import torch
    from stable_baselines3 import DQN
    from stable_baselines3.common.logger import Logger

    torch.set_num_threads(1)
    envs = DeepTrafficSB3VecEnv(config.n_envs, seed=seed, **asdict(config.env))
    model = DQN(
        "MlpPolicy",
        envs,
        gamma=config.gamma,
        train_freq=1,
        gradient_steps=config.gradient_steps,
        learning_starts=1_000,
        buffer_size=min(100_000, config.total_steps),
        seed=seed,
        device="cpu",
        target_update_interval=max(config.total_steps // 50, 100),
        verbose=0,
    )
    model.set_logger(Logger(folder=None, output_formats=[]))  # else SB3 makes a /tmp/SB3-* folder per run
    model.learn(total_timesteps=config.total_steps)

    def policy(obs: np.ndarray) -> np.ndarray:
        return model.predict(obs, deterministic=True)[0]

    return dt.evaluate(policy, replace(config.env, reward="mph"), runs=config.eval_runs).runs_mph


def sb3_config(profile: str | None = None) -> SB3Config:
    """The SB3 reference with DT-DQN's transitions and the main evaluation's runs."""
    b = budget("highway", profile)
    return SB3Config(total_steps=b["dqn_steps"], eval_runs=b["eval_runs"])


def sb3_reference(profile: str | None = None) -> np.ndarray:
    """Per-run mph of stable-baselines3's DQN after the profile's budget (cached)."""
    return run_jobs(sb3_run, [(sb3_config(profile), BASE_SEED)], desc="SB3 DQN")[0]


# --- data efficiency (C2) ------------------------------------------------------------------------------


def _random_batch_fqi(config: ProtocolConfig, seed: int, evaluate_at: tuple[int, ...]) -> np.ndarray:
    """FQI on a pure-random batch of ``config.batch_transitions``, collected and fitted as batch R of
    :func:`fqi_experiment_run` is under the same seed: per-run mph of the greedy policy of the iterates
    ``evaluate_at`` (1-based), shape ``(len(evaluate_at), eval_runs)``, on the evaluation runs of Fig 5.5."""
    batch = collect_batch(dt.fixed_policy("random", seed=seed), config.env, config.batch_transitions, seed)
    scores: dict[int, np.ndarray] = {}

    def evaluate(n: int, q_function: QFunction) -> None:
        if n in evaluate_at:
            scores[n] = dt.evaluate(GreedyQ(q_function), config.env, runs=config.eval_runs).runs_mph

    fitted_q_iteration(
        batch,
        _regressors(config, seed),
        n_actions=len(dt.ACTIONS),
        gamma=config.gamma,
        n_iterations=config.fqi_iterations,
        callback=evaluate,
    )
    return np.array([scores[n] for n in evaluate_at])


def fqi_final_run(config: ProtocolConfig, seed: int) -> np.ndarray:
    """FQI on a random batch of ``config.batch_transitions``: per-run mph of the last iterate."""
    return _random_batch_fqi(config, seed, (config.fqi_iterations,))[0]


#: The extra seeds of batch R evaluate every SEED_EVAL_EVERY-th iterate, and the last.
SEED_EVAL_EVERY = 5


def seed_checkpoints(config: ProtocolConfig) -> tuple[int, ...]:
    """The FQI iterations at which the extra seeds of batch R are evaluated."""
    return tuple(
        sorted({*range(SEED_EVAL_EVERY, config.fqi_iterations + 1, SEED_EVAL_EVERY), config.fqi_iterations})
    )


def fqi_seed_run(config: ProtocolConfig, seed: int) -> np.ndarray:
    """Batch R of Fig 5.5a under another seed: per-run mph at each of :func:`seed_checkpoints`."""
    return _random_batch_fqi(config, seed, seed_checkpoints(config))


def batch_r_seed_jobs(profile: str | None = None) -> list[tuple[ProtocolConfig, int]]:
    """The seeds of batch R beyond the main experiment's, as many as make the profile's ``batch_r_seeds``."""
    n = budget("highway", profile)["batch_r_seeds"]
    return [(protocol(profile), seed) for seed in spawn_seeds(BASE_SEED + 29, n - 1)]


@dataclass(frozen=True)
class BatchRSeeds:
    """FQI on batch R over several seeds (the main experiment's first) at :func:`seed_checkpoints`."""

    iterations: np.ndarray  # (checkpoints,) 1-based
    means: np.ndarray  # (seeds, checkpoints): each seed's mean speed over the evaluation runs (mph)


def batch_r_seeds(profile: str | None = None) -> BatchRSeeds:
    """The main experiment's batch R at the checkpoints, and the extra seeds' runs (cached)."""
    iterations = np.array(seed_checkpoints(protocol(profile)))
    main = fqi_experiment(profile).random.mean[iterations - 1]
    extra = run_jobs(fqi_seed_run, batch_r_seed_jobs(profile), desc="FQI on batch R, more seeds")
    return BatchRSeeds(iterations, np.array([main, *(runs.mean(axis=1) for runs in extra)]))


def size_jobs(profile: str | None = None) -> list[tuple[ProtocolConfig, int]]:
    """FQI on random batches of a quarter and a half of the main batch size (whole runs), one job per seed."""
    main = protocol(profile)
    run = main.env.full_decisions
    sizes = sorted({max(run, main.batch_transitions // k // run * run) for k in (4, 2)})
    seeds = spawn_seeds(BASE_SEED + 17, budget("highway", profile)["seeds"])
    return [(replace(main, batch_transitions=n), seed) for n in sizes for seed in seeds]


@dataclass(frozen=True)
class DataEfficiency:
    fqi_transitions: np.ndarray  # batch sizes
    fqi_means: list[np.ndarray]  # per size: the mean speed of each seed's last iterate
    dqn: DQNSeeds
    sb3_mean: float
    baselines: dict[str, float]


def data_efficiency(profile: str | None = None) -> DataEfficiency:
    """FQI (random batches of a quarter and a half of the main size, and batch R at the main size, each
    over several seeds; the last iterate) against DT-DQN's curves, with SB3's DQN and the baselines."""
    jobs = size_jobs(profile)
    runs = run_jobs(fqi_final_run, jobs, desc="FQI by batch size")
    sizes = sorted({config.batch_transitions for config, _ in jobs})
    means = [
        np.array([r.mean() for (config, _), r in zip(jobs, runs) if config.batch_transitions == n])
        for n in sizes
    ]
    means.append(batch_r_seeds(profile).means[:, -1])  # the main size: batch R over its seeds
    base = baselines(profile)
    return DataEfficiency(
        fqi_transitions=np.array([*sizes, protocol(profile).batch_transitions]),
        fqi_means=means,
        dqn=dqn_experiment(profile),
        sb3_mean=float(sb3_reference(profile).mean()),
        baselines={name: float(base[name].mean()) for name in ("noop", "random")},
    )


# --- the tree families of sec. 3.3 (C7, C12) --------------------------------------------------------------


@dataclass(frozen=True)
class TreeFamilyConfig:
    """FQI with one tree family of thesis 002 sec. 3.3 on a small random batch (spec sec. 4.4)."""

    protocol: ProtocolConfig = setting(
        ProtocolConfig(),
        "REC §4.4",
        "the protocol whose environment, batch size, iterations, trees and evaluation runs the comparison "
        "uses (the profile's small_protocol)",
        instance=ProtocolConfig,
    )
    family: str = setting(
        "extra-trees",
        "THESIS §3.3",
        "the tree family: CART, tree bagging, extra-trees, totally randomized trees (frozen structure, spec "
        "§6.11) or the kd-tree (spec §6.12)",
        choices=TREE_FAMILIES,
    )

    def __post_init__(self) -> None:
        validate(self)


TreeFamilyConfig.__doc__ = parameters_docstring(TreeFamilyConfig)


@dataclass(frozen=True)
class TreeFamilyRun:
    family: str
    sup_diff: np.ndarray
    within_bounds: np.ndarray
    runs_mph: np.ndarray  # the last iterate's greedy policy
    kernel_row_sum_error: float  # max |sum_i k(x_i, z) - 1| over query points (eq. 3.3)
    kernel_prediction_error: float  # max |sum_i k(x_i, z) y_i - prediction(z)| (eq. 3.2)
    fit_seconds: float


def tree_family_run(config: TreeFamilyConfig, seed: int) -> TreeFamilyRun:
    """FQI with one regressor family on a small random batch; convergence, kernel and final policy."""
    p = config.protocol
    batch = collect_batch(dt.fixed_policy("random", seed=seed), p.env, p.batch_transitions, seed)
    result = fitted_q_iteration(
        batch,
        _regressors(replace(p, regressor=config.family), seed),
        n_actions=len(dt.ACTIONS),
        gamma=p.gamma,
        n_iterations=p.fqi_iterations,
    )
    # eq. 3.3-3.4 on a fresh fit of the family to the rewards: the kernel's rows sum to one and its
    # weights reproduce the regressor's predictions
    inputs = np.column_stack([batch.states, batch.actions])
    queries = np.column_stack([batch.next_states[:200], np.zeros(min(200, len(batch)))])
    probe = make_regressor(
        config.family,
        n_estimators=p.n_trees,
        min_samples_split=p.min_samples_split,
        random_state=seed,
        n_jobs=1,
    ).fit(inputs, batch.rewards)
    kernel = ensemble_kernel(probe, inputs, queries)
    runs_mph = dt.evaluate(GreedyQ(result.q_function), p.env, runs=p.eval_runs).runs_mph
    return TreeFamilyRun(
        family=config.family,
        sup_diff=np.array([it.sup_diff for it in result.iterations]),
        within_bounds=np.array([it.within_abs_bound and it.within_sharp_bounds for it in result.iterations]),
        runs_mph=runs_mph,
        kernel_row_sum_error=float(np.abs(np.asarray(kernel.sum(axis=1)).ravel() - 1).max()),
        kernel_prediction_error=float(np.abs(kernel @ batch.rewards - probe.predict(queries)).max()),
        fit_seconds=float(sum(it.fit_seconds for it in result.iterations)),
    )


def tree_families(profile: str | None = None) -> dict[str, TreeFamilyRun]:
    runs = run_jobs(tree_family_run, tree_jobs(profile), desc="tree families")
    return {run.family: run for run in runs}


def encoding_jobs(profile: str | None = None) -> list[tuple[TreeFamilyConfig, int]]:
    """Extra-trees FQI on the same small random batch seen through the compact and the relative encoding."""
    small = small_protocol(profile)
    return [
        (
            TreeFamilyConfig(replace(small, env=replace(small.env, observation=obs)), "extra-trees"),
            BASE_SEED + 5,
        )
        for obs in ("compact", "relative")
    ]


def encodings(profile: str | None = None) -> dict[str, TreeFamilyRun]:
    """The cost of the state encoding: FQI with the compact (29) and the full relative (129) features."""
    runs = run_jobs(tree_family_run, encoding_jobs(profile), desc="encodings")
    return {config.protocol.env.observation: run for (config, _), run in zip(encoding_jobs(profile), runs)}


def small_protocol(profile: str | None = None) -> ProtocolConfig:
    """The protocol at the size of the comparisons (tree families, reward scales)."""
    b = budget("highway", profile)
    return protocol(
        profile,
        batch_transitions=b["tree_transitions"],
        fqi_iterations=b["tree_iterations"],
        eval_runs=b["tree_eval_runs"],
    )


def tree_jobs(profile: str | None = None) -> list[tuple[TreeFamilyConfig, int]]:
    return [(TreeFamilyConfig(small_protocol(profile), family), BASE_SEED + 5) for family in TREE_FAMILIES]


# --- fitted value iteration and Gordon's theorem (C8); Fig 3.1 ---------------------------------------------


@dataclass(frozen=True)
class FVICheck:
    gamma: float
    averager_gaps: np.ndarray  # ||V_{t+1} - V_t||_inf on a random MDP, k-NN averager
    averager_error: float  # ||V_FVI - V_exact fixed point of Pi T*||_inf after the run
    counterexample_ls: np.ndarray  # |w_t| of least squares on the two-state example
    counterexample_avg: np.ndarray  # ||V_t||_inf of the averager on it


def fvi_check(profile: str | None = None, gamma: float = 0.9, n_iterations: int = 60) -> FVICheck:
    """Theorem 3 on a random 30-state MDP with a 3-NN averager on 12 support states, and the
    two-state example on which least squares diverges (``gamma > 5/6``) while an averager converges."""
    del profile  # exact and instant: the same under every profile
    mdp = tabular.random_mdp(30, 4, gamma=gamma, seed=BASE_SEED)
    rng = np.random.default_rng(BASE_SEED)
    features = rng.random((30, 2))
    support = np.sort(rng.choice(30, size=12, replace=False))
    averager = fqi.KNNAverager(features, k=3)
    run = fqi.fitted_value_iteration(mdp, support, averager, n_iterations=n_iterations)
    longer = fqi.fitted_value_iteration(mdp, support, averager, n_iterations=n_iterations * 10)
    example, phi = fqi.tsitsiklis_van_roy_example(gamma)
    start = np.array([1.0, 2.0])
    ls = fqi.fitted_value_iteration(example, [0, 1], fqi.LeastSquaresLinear(phi), n_iterations=120, V0=start)
    avg = fqi.fitted_value_iteration(example, [0, 1], fqi.KNNAverager(phi, k=2), n_iterations=120, V0=start)
    return FVICheck(
        gamma,
        run.sup_diffs,
        float(np.abs(run.values - longer.values).max()),
        np.abs(ls.values_history[:, 0]),
        np.abs(avg.values_history).max(axis=1),
    )


@dataclass(frozen=True)
class TreePartition:
    inputs: np.ndarray
    targets: np.ndarray
    tree: object  # a fitted DecisionTreeRegressor


def fig_3_1(profile: str | None = None) -> TreePartition:
    """A CART tree with six leaves fitted on noisy samples of a 2-D function."""
    from sklearn.tree import DecisionTreeRegressor

    del profile
    rng = np.random.default_rng(BASE_SEED)
    x = rng.random((300, 2))
    y = np.sin(3 * x[:, 0]) + (x[:, 1] > 0.6) + 0.1 * rng.standard_normal(300)
    tree = DecisionTreeRegressor(max_leaf_nodes=6, random_state=0).fit(x, y)
    return TreePartition(x, y, tree)


# --- pictures of the simulator (Figs 5.1, 5.2, 5.4) ------------------------------------------------------


@dataclass(frozen=True)
class RoadSnapshot:
    road: np.ndarray  # Fig 5.1
    safety: np.ndarray  # Fig 5.2a
    perception: np.ndarray  # Fig 5.2b
    relative: np.ndarray  # Fig 5.4
    ego_mph: float
    window: tuple[int, int, int]


def road_snapshot(profile: str | None = None, decisions: int = 25) -> RoadSnapshot:
    """One road after ``decisions`` decisions of the gap-seeking policy, drawn four ways."""
    del profile
    env = protocol().env
    batch = dt.TrafficBatch(env, dt.run_keys(BASE_SEED, 1))
    policy, obs = dt.gap_seeking_policy(env), batch.observe()
    for _ in range(decisions):
        obs, _ = batch.decide(policy(obs))
    return RoadSnapshot(
        render_road(batch, 0),
        render_road(batch, 0, overlay="safety"),
        render_road(batch, 0, overlay="perception"),
        render_relative_grid(batch, 0),
        float(batch.ego_mph[0]),
        (env.lanes_side, env.patches_ahead, env.patches_behind),
    )


def fig_5_1(profile: str | None = None) -> RoadSnapshot:
    return road_snapshot(profile)


def fig_5_2(profile: str | None = None) -> RoadSnapshot:
    return road_snapshot(profile)


def fig_5_4(profile: str | None = None) -> RoadSnapshot:
    return road_snapshot(profile)


# --- the ledger --------------------------------------------------------------------------------------------


def _mph(runs: np.ndarray) -> str:
    return f"{np.mean(runs):.1f} ± {np.std(runs, ddof=1):.1f} mph (median {np.median(runs):.1f})"


@dataclass(frozen=True)
class RewardIdentity:
    """C16: the game's reward against mph on one batch, and FQI trained on each."""

    max_gap: float  # max |r_game - (0.075 mph - 3)|
    agreement: dict[str, float]  # per tree family: share of (batch state) greedy actions that agree
    agreement_untied: dict[str, float]  # the same, over states whose two best actions differ (mph model)
    mph: dict[str, tuple[float, float]]  # extra-trees: mean speed of the policies learned from each reward


def reward_identity_run(config: ProtocolConfig, seed: int) -> RewardIdentity:
    mph_batch = collect_batch(
        dt.fixed_policy("random", seed=seed), config.env, config.batch_transitions, seed
    )
    game_env = replace(config.env, reward="deeptraffic")
    game_batch = collect_batch(dt.fixed_policy("random", seed=seed), game_env, config.batch_transitions, seed)
    gap = float(np.abs(game_batch.rewards - (0.075 * mph_batch.rewards - 3.0)).max())
    agreement, untied, speeds = {}, {}, {}
    for family in ("kd-tree", "extra-trees"):
        policies = []
        for batch in (mph_batch, game_batch):
            result = fitted_q_iteration(
                batch,
                _regressors(replace(config, regressor=family), seed),
                n_actions=len(dt.ACTIONS),
                gamma=config.gamma,
                n_iterations=config.fqi_iterations,
            )
            policies.append(GreedyQ(result.q_function))
        same = policies[0](mph_batch.states) == policies[1](mph_batch.states)
        # where two actions have exactly equal values, rounding decides which the greedy policy takes
        top_two = np.sort(policies[0].q_function.values(mph_batch.states), axis=1)[:, -2:]
        clear = top_two[:, 1] - top_two[:, 0] > 1e-6
        agreement[family], untied[family] = float(same.mean()), float(same[clear].mean())
        if family == "extra-trees":
            speeds[family] = tuple(
                dt.evaluate(policy, config.env, runs=config.eval_runs).mean for policy in policies
            )
    return RewardIdentity(gap, agreement, untied, speeds)


def reward_identity(profile: str | None = None) -> RewardIdentity:
    return run_jobs(reward_identity_run, [(small_protocol(profile), BASE_SEED + 3)], desc="reward identity")[
        0
    ]
