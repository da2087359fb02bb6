"""A reference driver for DeepTraffic: a hand-written lane-change rule, the yardstick of Part III's
learners, as the reactive controller is Part II's.

Every learner of thesis 002 levels off near the same speed, so a reader needs to know what the game
allows a simple rule to reach with the same view of the road. The rule is the one public solutions of
the game converge on (read in public DeepTraffic submissions, re-stated here in our own words):

1. a lane is *blocked* when the nearest car ahead in it, within ``horizon`` patches, drives slower than
   ``block_mph``;
2. where the ego's lane is blocked, it moves to the adjacent lane with the best *speed utility* (the
   speed of that lane's nearest car ahead, or the game's top speed where the lane is free within the
   horizon), if that lane is better than its own and passes a rear check: no car alongside, and either
   ``rear_gap`` free patches behind or a car behind no faster than the ego;
3. otherwise it accelerates (the game's own safety system brakes behind a slower car), and while a lane
   change is under way it does nothing.

It reads the ``compact`` observation of :mod:`thesis_lib.highway.deeptraffic` (per lane: free patches
ahead and behind, the speeds of the cars there, a car alongside; then the ego's speed, lane, gas and
mid-change flag). Its three thresholds are chosen on selection runs (:data:`SELECTION_SEED`), never on
the runs it is reported on (:func:`reference_driver` scores it on the evaluation runs every policy of
the Part shares, and on the held-out runs).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np

from thesis_lib.core.runner import run_jobs
from thesis_lib.highway import deeptraffic as dt
from thesis_lib.highway import experiments as highway

#: The runs the thresholds are chosen on: never those any policy is reported on.
SELECTION_SEED = dt.EVALUATION_SEED + 2
#: At most this many selection runs score each candidate (the medians of two candidates a few tenths of
#: a mph apart are then told apart; the chosen one is scored again on the full evaluation).
SELECTION_RUNS = 200


@dataclass(frozen=True)
class ReferenceRule:
    """The reference driver's thresholds (REC: chosen on selection runs, see :func:`choose`)."""

    block_mph: float = 70.0  # a car ahead slower than this ...
    horizon: int = 14  # ... within this many patches blocks the lane
    rear_gap: int = 3  # free patches behind needed in the target lane when the car behind is faster

    def __post_init__(self) -> None:
        if not 0.0 < self.block_mph <= dt.MAX_MPH:
            raise ValueError(f"block_mph={self.block_mph!r} must lie in (0, {dt.MAX_MPH:g}] mph")
        for name in ("horizon", "rear_gap"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
                raise ValueError(f"{name}={value!r} must be a non-negative integer (patches)")


def reference_policy(rule: ReferenceRule, config: dt.DeepTrafficConfig) -> dt.Policy:
    """The reference driver with thresholds ``rule``, on observations of ``config`` (its ``compact``
    encoding, with at least one lane on each side of the ego)."""
    if config.observation != "compact":
        raise ValueError(f"the reference driver reads observation='compact', not {config.observation!r}")
    if config.lanes_side < 1:
        raise ValueError("the reference driver needs the lanes beside the ego: lanes_side >= 1")
    if rule.horizon > config.patches_ahead:
        raise ValueError(
            f"horizon={rule.horizon} patches is beyond the observation's patches_ahead={config.patches_ahead}"
        )
    lanes, centre = config.window_lanes, config.lanes_side

    def policy(obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=float)
        if obs.ndim != 2 or obs.shape[1] != config.obs_dim:
            raise ValueError(f"observations must have shape (B, {config.obs_dim}), got {obs.shape}")
        free_ahead, mph_ahead = obs[:, :lanes], obs[:, lanes : 2 * lanes]
        free_behind, mph_behind = obs[:, 2 * lanes : 3 * lanes], obs[:, 3 * lanes : 4 * lanes]
        alongside = obs[:, 4 * lanes : 5 * lanes]
        ego_mph, mid_change = obs[:, 5 * lanes], obs[:, 5 * lanes + 3]
        open_ahead = free_ahead >= rule.horizon
        utility = np.where(open_ahead, dt.MAX_MPH, mph_ahead) + 1e-3 * free_ahead  # ties: the longer gap
        blocked = ~open_ahead[:, centre] & (mph_ahead[:, centre] < rule.block_mph)
        action = np.where(mid_change > 0, dt.NOOP, dt.ACCELERATE)
        best = utility[:, centre].copy()
        for offset, move in ((-1, dt.LEFT), (1, dt.RIGHT)):
            lane = centre + offset
            rear_clear = (free_behind[:, lane] >= rule.rear_gap) | (mph_behind[:, lane] <= ego_mph)
            safe = (alongside[:, lane] == 0) & rear_clear
            better = blocked & (mid_change == 0) & safe & (utility[:, lane] > best)
            action = np.where(better, move, action)
            best = np.where(better, utility[:, lane], best)
        return action

    return policy


@dataclass(frozen=True)
class ReferenceJob:
    """One evaluation of the reference driver: its thresholds, the simulator and the runs."""

    rule: ReferenceRule
    env: dt.DeepTrafficConfig
    runs: int


def reference_run(job: ReferenceJob, seed: int) -> dt.Evaluation:
    """The reference driver of ``job`` on ``job.runs`` runs drawn from ``seed`` (cached by the runner)."""
    return dt.evaluate(reference_policy(job.rule, job.env), job.env, runs=job.runs, seed=seed)


#: The thresholds tried on the selection runs (REC): from the public solutions' 70 mph and 14 patches
#: down to a rule that changes lanes at the first slow car close ahead. The rear gap counts the patches
#: the observation sees behind the ego's body (one under the book's window of five behind).
GRID = {"block_mph": (50.0, 55.0, 60.0, 65.0, 70.0), "horizon": (3, 6, 10, 14), "rear_gap": (0, 1, 3)}


def candidates(grid: dict[str, tuple] = GRID) -> list[ReferenceRule]:
    """Every combination of ``grid``'s thresholds, in order."""
    names = list(grid)
    return [ReferenceRule(**dict(zip(names, values))) for values in itertools.product(*grid.values())]


@dataclass(frozen=True)
class Choice:
    """The thresholds chosen on the selection runs, and every candidate's median there."""

    rule: ReferenceRule
    tried: tuple[ReferenceRule, ...]
    selection_medians: np.ndarray


def choose(env: dt.DeepTrafficConfig, runs: int, grid: dict[str, tuple] = GRID) -> Choice:
    """Score every candidate of ``grid`` on ``runs`` selection runs (:data:`SELECTION_SEED`) and keep the
    one with the highest median, the game's score (the first of equal medians)."""
    tried = candidates(grid)
    env = replace(env, observation="compact")
    scores = run_jobs(
        reference_run,
        [(ReferenceJob(rule, env, runs), SELECTION_SEED) for rule in tried],
        desc="reference driver, selection runs",
    )
    medians = np.array([s.median for s in scores])
    return Choice(tried[int(np.argmax(medians))], tuple(tried), medians)


@dataclass(frozen=True)
class ReferenceDriver:
    """The reference driver under a profile: the thresholds chosen on selection runs, and its scores on
    the evaluation runs every policy of the Part is scored on and on the held-out runs."""

    choice: Choice
    evaluation: dt.Evaluation
    heldout: dt.Evaluation
    selection_runs: int


def reference_driver(profile: str | None = None) -> ReferenceDriver:
    """The reference driver in the simulator of ``profile``'s FQI protocol (its window, engine and run
    length, read through the ``compact`` encoding), its thresholds chosen on as many selection runs as
    the protocol's evaluation has."""
    config = highway.protocol(profile)
    env, runs = replace(config.env, observation="compact"), config.eval_runs
    grid = GRID if runs >= 100 else {k: v[:2] for k, v in GRID.items()}  # smoke: a corner of the grid
    selection_runs = min(runs, SELECTION_RUNS)
    choice = choose(env, selection_runs, grid)
    evaluation, heldout = run_jobs(
        reference_run,
        [(ReferenceJob(choice.rule, env, runs), seed) for seed in (dt.EVALUATION_SEED, highway.HELDOUT_SEED)],
        desc="reference driver",
    )
    return ReferenceDriver(choice, evaluation, heldout, selection_runs)


def summary(driver: ReferenceDriver) -> dict:
    """:class:`ReferenceDriver` as plain data: the chosen thresholds, the selection, and both scores."""
    return {
        "rule": {
            "block_mph": driver.choice.rule.block_mph,
            "horizon": driver.choice.rule.horizon,
            "rear_gap": driver.choice.rule.rear_gap,
        },
        "selection": {
            "seed": SELECTION_SEED,
            "runs": driver.selection_runs,
            "candidates": len(driver.choice.tried),
            "best_median": float(np.max(driver.choice.selection_medians)),
        },
        "evaluation": {"seed": dt.EVALUATION_SEED, **driver.evaluation.summary()},
        "heldout": {"seed": highway.HELDOUT_SEED, **driver.heldout.summary()},
    }
