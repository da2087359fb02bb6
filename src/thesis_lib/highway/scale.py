"""The book's FQI protocol measured against the thesis-scale one (thesis 002 Fig 5.5, reconstructed).

The ``book`` profile fits FQI on batches of 19,800 transitions, for 20 iterations, with extra-trees
that split nodes of at least 5 samples: the spec's budget for the build (spec sec. 4.8). The
thesis-scale protocol of the ``thesis`` profile is 49,500 transitions, 30 iterations and n_min = 2,
with batch R under 5 seeds. That is about an hour of computing on two cores, too long for the build,
so it is a stored run (:mod:`thesis_lib.core.references`): :func:`thesis_scale_run` calls the build's own
functions (:func:`highway.fqi_experiment_run`, :func:`highway.fqi_seed_run`) under the thesis profile
and keeps the numbers Fig 5.5 plots. :func:`scale_comparison` sets it beside this build's runs.

The build also runs the experiment under one seed only, although batch E depends on everything before
it (batch R, the recovered policy, the batch collected around it). The stored run
``highway-book-seeds`` (:func:`book_seeds_run`) repeats the whole experiment, both batches, at the
build's own protocol under two more seeds; :func:`seed_spread` sets the three seeds side by side.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from thesis_lib.core.profiles import PROFILES
from thesis_lib.core.references import load, register_stored
from thesis_lib.core.runner import run_jobs, warm_cache
from thesis_lib.core.seeding import spawn_seeds
from thesis_lib.core.stats import mean_ci
from thesis_lib.highway import deeptraffic as dt
from thesis_lib.highway import experiments as highway

STORED_DIR = Path(__file__).resolve().parent / "stored"
REFERENCE = "highway-thesis-scale"
REFERENCE_PROFILE = "thesis"


def reference_config() -> dict:
    """What the stored run runs: the thesis-scale protocol, its seeds and its evaluation runs."""
    config = highway.protocol(REFERENCE_PROFILE)
    return {
        "protocol": config,
        "seed": highway.BASE_SEED,
        "batch_r_seeds": [seed for _, seed in highway.batch_r_seed_jobs(REFERENCE_PROFILE)],
        "checkpoints": highway.seed_checkpoints(config),
        "evaluation_seed": dt.EVALUATION_SEED,
        "heldout_seed": highway.HELDOUT_SEED,
    }


@dataclass(frozen=True)
class CurveSummary:
    """FQI on one batch as Fig 5.5 shows it: per iterate, the mean, sd and median over the evaluation
    runs; the best iterate, its held-out mean (runs it was not chosen on) with a 95% interval."""

    mean: np.ndarray
    sd: np.ndarray
    median: np.ndarray
    best_iteration: int
    heldout_mean: float
    heldout_ci: tuple[float, float]
    fit_seconds: float  # mean over iterations, one extra-trees fit

    @property
    def iterations(self) -> np.ndarray:
        return np.arange(1, len(self.mean) + 1)

    @classmethod
    def of(cls, curve: highway.FQICurve) -> CurveSummary:
        mean, low, high = mean_ci(curve.best_heldout_runs_mph)
        return cls(
            curve.mean,
            curve.sd,
            curve.median,
            curve.best_iteration,
            float(mean),
            (float(low), float(high)),
            float(curve.fit_seconds.mean()),
        )

    def data(self) -> dict:
        return {
            "mean": self.mean,
            "sd": self.sd,
            "median": self.median,
            "best_iteration": self.best_iteration,
            "heldout_mean": self.heldout_mean,
            "heldout_ci": self.heldout_ci,
            "fit_seconds": self.fit_seconds,
        }

    @classmethod
    def from_data(cls, d: dict) -> CurveSummary:
        """Back from :meth:`data` as stored (JSON lists)."""
        return cls(
            np.array(d["mean"], float),
            np.array(d["sd"], float),
            np.array(d["median"], float),
            int(d["best_iteration"]),
            float(d["heldout_mean"]),
            tuple(d["heldout_ci"]),
            float(d["fit_seconds"]),
        )


@dataclass(frozen=True)
class Scale:
    """One scale of the protocol: its sizes, FQI on both batches, and batch R over its seeds."""

    label: str
    batch_transitions: int
    fqi_iterations: int
    min_samples_split: int
    batch_r: CurveSummary
    batch_e: CurveSummary
    seeds: highway.BatchRSeeds


def _summary(experiment: highway.FQIExperiment, extra: list[np.ndarray]) -> dict:
    """The stored data: both curves, and batch R's mean speed at the checkpoints, main seed first."""
    config = experiment.config
    iterations = np.array(highway.seed_checkpoints(config))
    means = [experiment.random.mean[iterations - 1], *(runs.mean(axis=1) for runs in extra)]
    return {
        "batch_r": CurveSummary.of(experiment.random).data(),
        "batch_e": CurveSummary.of(experiment.egreedy).data(),
        "rewards_r_mean": float(experiment.rewards_random.mean()),
        "rewards_e_mean": float(experiment.rewards_egreedy.mean()),
        "seed_iterations": iterations,
        "seed_means": np.array(means),
    }


def first_iterate(config: highway.ProtocolConfig, seed: int) -> dict:
    """Batch R of ``seed`` collected again, FQI's first iterate fitted on it and its greedy policy scored
    on the evaluation runs, as the stored run did: batch R's mean reward and the iterate's mean speed
    (one FQI iteration and one evaluation batch: the regressor of the first iteration does not depend
    on how many follow)."""
    batch = highway.collect_batch(
        dt.fixed_policy("random", seed=seed), config.env, config.batch_transitions, seed
    )
    runs = highway.fqi_final_run(dataclasses.replace(config, fqi_iterations=1), seed)
    return {
        "rewards_mean": float(batch.rewards.mean()),
        "first_mean": float(np.array([runs]).mean(axis=1)[0]),
    }


def thesis_scale_check() -> dict:
    """Collects batch R of the thesis scale again, fits FQI's first iterate on it and scores it on the
    evaluation runs: batch R's mean reward and the first iterate's mean speed must repeat exactly (about
    a minute).

    The other iterates are not repeated: they are the hour the stored run saves.
    """
    again = first_iterate(highway.protocol(REFERENCE_PROFILE), highway.BASE_SEED)
    return {"rewards_r_mean": again["rewards_mean"], "batch_r.mean[0]": again["first_mean"]}


@register_stored(
    REFERENCE,
    read_by=PROFILES,  # every profile shows it beside its own run
    notebook=highway.NOTEBOOK_FQI,
    config=reference_config,
    directory=STORED_DIR,
    check=thesis_scale_check,
)
def thesis_scale_run() -> dict:
    """FQI on batches R and E at the thesis scale, and batch R under its other seeds (long: about an
    hour on two cores; the jobs run side by side, one process per core, and are cached)."""
    config = highway.protocol(REFERENCE_PROFILE)
    seed_jobs = highway.batch_r_seed_jobs(REFERENCE_PROFILE)
    warm_cache(
        [
            (highway.fqi_experiment_run, config, highway.BASE_SEED),
            *((highway.fqi_seed_run, c, s) for c, s in seed_jobs),
        ],
        desc="thesis-scale FQI",
    )
    experiment = run_jobs(highway.fqi_experiment_run, [(config, highway.BASE_SEED)])[0]
    return _summary(experiment, run_jobs(highway.fqi_seed_run, seed_jobs))


@dataclass(frozen=True)
class ScaleComparison:
    """This build's FQI experiment beside the stored thesis-scale one."""

    build: Scale
    thesis: Scale
    provenance: str


def scale_comparison(profile: str | None = None) -> ScaleComparison:
    """Fig 5.5 under ``profile`` and under the thesis-scale protocol (the stored run)."""
    experiment, config = highway.fqi_experiment(profile), highway.protocol(profile)
    build = Scale(
        f"this build ({config.batch_transitions:,} transitions)",
        config.batch_transitions,
        config.fqi_iterations,
        config.min_samples_split,
        CurveSummary.of(experiment.random),
        CurveSummary.of(experiment.egreedy),
        highway.batch_r_seeds(profile),
    )
    run = load(REFERENCE)
    full = highway.protocol(REFERENCE_PROFILE)
    thesis = Scale(
        f"thesis scale ({full.batch_transitions:,} transitions, stored)",
        full.batch_transitions,
        full.fqi_iterations,
        full.min_samples_split,
        CurveSummary.from_data(run.data["batch_r"]),
        CurveSummary.from_data(run.data["batch_e"]),
        highway.BatchRSeeds(run.array("seed_iterations").astype(int), run.array("seed_means")),
    )
    return ScaleComparison(build, thesis, run.describe())


# --- the whole experiment over more seeds, at the build's protocol ------------------------------------

SEEDS_REFERENCE = "highway-book-seeds"
SEEDS_PROFILE = "book"
#: the extra seeds of the stored run: the first two of the thesis scale's extra seeds of batch R
EXTRA_SEEDS = 2


def extra_seeds() -> list[int]:
    return spawn_seeds(highway.BASE_SEED + 29, EXTRA_SEEDS)


def seeds_config() -> dict:
    """What ``highway-book-seeds`` runs: the book protocol, its extra seeds and its evaluation runs."""
    return {
        "protocol": highway.protocol(SEEDS_PROFILE),
        "seeds": extra_seeds(),
        "evaluation_seed": dt.EVALUATION_SEED,
        "heldout_seed": highway.HELDOUT_SEED,
    }


def book_seeds_check() -> dict:
    """For every extra seed, collects batch R again, fits FQI's first iterate on it and scores it on the
    evaluation runs: batch R's mean reward and the first iterate's mean speed must repeat exactly (about
    a minute).

    The other iterates, and batch E, are not repeated: they are the quarter of an hour the stored run
    saves.
    """
    config = highway.protocol(SEEDS_PROFILE)
    again = [first_iterate(config, s) for s in extra_seeds()]
    return {
        "rewards_r_mean": [a["rewards_mean"] for a in again],
        **{f"batch_r[{i}].mean[0]": a["first_mean"] for i, a in enumerate(again)},
    }


@register_stored(
    SEEDS_REFERENCE,
    notebook=highway.NOTEBOOK_FQI,
    config=seeds_config,
    directory=STORED_DIR,
    check=book_seeds_check,
)
def book_seeds_run() -> dict:
    """The FQI experiment of the book profile (batch R, the recovered policy, batch E) under the extra
    seeds (about 8 minutes of one core each; the seeds run side by side)."""
    config = highway.protocol(SEEDS_PROFILE)
    seed_jobs = [(config, seed) for seed in extra_seeds()]
    warm_cache([(highway.fqi_experiment_run, c, s) for c, s in seed_jobs], desc="FQI experiment, more seeds")
    runs = run_jobs(highway.fqi_experiment_run, seed_jobs)
    return {
        "batch_r": [CurveSummary.of(run.random).data() for run in runs],
        "batch_e": [CurveSummary.of(run.egreedy).data() for run in runs],
        "rewards_r_mean": [float(run.rewards_random.mean()) for run in runs],
    }


@dataclass(frozen=True)
class SeedSpread:
    """FQI on both batches under several seeds of the whole experiment (the build's first)."""

    seeds: list[int]
    batch_r: list[CurveSummary]
    batch_e: list[CurveSummary]
    stored: list[bool]  # which seeds come from the stored run
    provenance: str


def seed_spread(profile: str | None = None) -> SeedSpread:
    """This build's experiment and, where the build's protocol is the stored run's, its other seeds."""
    experiment = highway.fqi_experiment(profile)
    spread = SeedSpread(
        [highway.BASE_SEED],
        [CurveSummary.of(experiment.random)],
        [CurveSummary.of(experiment.egreedy)],
        [False],
        "",
    )
    if highway.protocol(profile) != highway.protocol(SEEDS_PROFILE):
        return spread  # the stored seeds ran another protocol: not comparable
    run = load(SEEDS_REFERENCE)
    n = len(run.data["batch_r"])
    stored_curves = {
        batch: [CurveSummary.from_data(d) for d in run.data[batch]] for batch in ("batch_r", "batch_e")
    }
    return SeedSpread(
        [*spread.seeds, *run.config["seeds"]],
        [*spread.batch_r, *stored_curves["batch_r"]],
        [*spread.batch_e, *stored_curves["batch_e"]],
        [False] + [True] * n,
        run.describe(),
    )
