"""The ladder from thesis 001's recipe to an agent that navigates (issue 19).

The thesis-literal agent (its networks, exploration, reward and learner settings, as the book
reconstructs them) reaches the goal in few E0 episodes, while the reactive controller of
:mod:`thesis_lib.navigation.controller` reaches most of them from the same observation. Each rung of
:data:`~thesis_lib.navigation.experiments.LADDER` adds one change to the rungs below it and is trained,
laser only, over the working agent's seeds and budget (``working_seeds``, ``working_steps``), then
scored on the suite E0's fixed episodes, with the controller on the same episodes.

The thesis and smoke profiles train every rung. The book profile trains the first and the last
(the thesis's own runs and the working agent, which every later page of Part II uses) and reads the
six rungs between them from the stored run ``navigation-ladder-book`` (:mod:`thesis_lib.core.references`):
eighteen runs of 100,000 steps do not fit in the build. The stored run was computed by the same
functions, at the same profile, and is checked against the code (:func:`stored_check`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from thesis_lib.core.profiles import budget, current_profile
from thesis_lib.core.references import StoredRun, load, register_stored
from thesis_lib.core.runner import run_jobs, warm_cache
from thesis_lib.core.stats import Interval
from thesis_lib.navigation import experiments as nav
from thesis_lib.navigation.controller import ReactiveController
from thesis_lib.navigation.env import suite

NOTEBOOK = "notebooks/navigation/ladder.md"
#: The working agent's recipe trained with the depth camera (issue 19: the same recipe, both sensors);
#: scored on E0 with the depth camera, beside the controller reading the same camera.
DEPTH = "working recipe, depth camera"
STORED_PROFILE = "book"
STORED_LADDER = "navigation-ladder-book"
STORED_DIR = Path(__file__).resolve().parent / "stored"
#: the rungs the stored run holds (read, not trained, by the book profile): all but the thesis's own runs
#: and the working agent, which the book profile trains while it builds.
STORED_RUNGS: tuple[str, ...] = nav.RUNGS[1:-1]


def ladder_jobs(
    profile: str | None = None, rungs: tuple[str, ...] = nav.RUNGS
) -> list[tuple[str, nav.RunConfig, int]]:
    """``(rung, run config, seed)``: the thesis's own laser runs for the first rung, the working
    agent's seeds for the others."""
    jobs = []
    for rung in rungs:
        if rung == nav.RUNGS[0]:
            jobs += [(rung, c, s) for c, s in nav.training_jobs(profile, "thesis") if c.env.sensor == "laser"]
        else:
            config = nav.rung_config(profile, rung)
            jobs += [(rung, config, s) for s in nav.agent_seeds(profile, "working")]
    return jobs


def depth_jobs(profile: str | None = None) -> list[tuple[nav.RunConfig, int]]:
    """``(run config, seed)`` of the working recipe with the depth camera, over the working seeds (the
    working agent's depth runs)."""
    return [(c, s) for c, s in nav.training_jobs(profile, "working") if c.env.sensor == "depth"]


def _e0(profile: str | None, sensor: str = "laser") -> tuple[nav.NavConfig, int]:
    return suite("E0", sensor=sensor), budget("navigation", profile)["suite_episodes"]


def _runs(profile: str | None, rungs: tuple[str, ...]) -> dict[str, list[nav.TrainRun]]:
    """The training runs of ``rungs`` (cached): the seeds of a rung in one batched job where its
    networks allow it (:func:`~thesis_lib.navigation.experiments.trained_seeds`)."""
    runs: dict[str, list[nav.TrainRun]] = {}
    for rung in rungs:
        jobs = ladder_jobs(profile, (rung,))
        runs[rung] = nav.trained_seeds(jobs[0][1], [s for _, _, s in jobs], desc=f"ladder: {rung}")
    return runs


def training_calls(profile: str | None, rungs: tuple[str, ...]) -> list[tuple]:
    """The :func:`~thesis_lib.core.runner.warm_cache` calls that train ``rungs``."""
    calls = []
    for rung in rungs:
        jobs = ladder_jobs(profile, (rung,))
        calls += nav.training_calls(jobs[0][1], tuple(s for _, _, s in jobs))
    return calls


def _trained(profile: str | None, rungs: tuple[str, ...]) -> tuple[dict, dict]:
    """Train (cached) and score the rungs ``rungs`` on E0: their curves and their evaluations."""
    runs = _runs(profile, rungs)
    jobs = evaluation_jobs(profile, rungs)
    evals = nav.grouped(
        [rung for rung, _ in jobs], run_jobs(nav.evaluate_run, [j for _, j in jobs], desc="ladder E0")
    )
    return {rung: nav.eval_curve(r) for rung, r in runs.items()}, evals


def evaluation_jobs(profile: str | None, rungs: tuple[str, ...]) -> list[tuple[str, tuple[nav.EvalJob, int]]]:
    """``(rung, (E0 evaluation job, episode seed))`` for every run of ``rungs``."""
    env, episodes = _e0(profile)
    jobs = []
    for rung in rungs:
        runs = ladder_jobs(profile, (rung,))
        seeds = tuple(s for _, _, s in runs)
        for _, config, seed in runs:
            batch = seeds if nav.batchable(config) else ()
            jobs.append((rung, (nav.EvalJob(config, seed, "E0", env, episodes, batch), nav.EVAL_SEED)))
    return jobs


def depth_evaluation_jobs(profile: str | None) -> list[tuple[nav.EvalJob, int]]:
    """``(E0 evaluation job with the depth camera, episode seed)`` for every seed of :data:`DEPTH`."""
    env, episodes = _e0(profile, "depth")
    return [
        (nav.agent_eval_job(profile, "working", "depth", seed, "E0", env, episodes), nav.EVAL_SEED)
        for _, seed in depth_jobs(profile)
    ]


def report_jobs(profile: str | None) -> list[tuple[str, tuple[nav.EvalJob, int]]]:
    """``(agent, (E0 evaluation job, episode seed))``: the working agent (laser) and :data:`DEPTH` on the
    held-out E0 episodes of :data:`~thesis_lib.navigation.experiments.REPORT_SEED`, never used to choose
    a rung (claims C2b and C3b are reported on them)."""
    jobs = []
    for name, sensor in ((nav.WORKING, "laser"), (DEPTH, "depth")):
        env, episodes = _e0(profile, sensor)
        jobs += [
            (
                name,
                (nav.agent_eval_job(profile, "working", sensor, seed, "E0", env, episodes), nav.REPORT_SEED),
            )
            for seed in nav.agent_seeds(profile, "working")
        ]
    return jobs


def _controller(profile: str | None, sensor: str, seed: int) -> nav.Evaluation:
    """The reactive controller reading ``sensor`` on the E0 episodes of ``seed``."""
    env, episodes = _e0(profile, sensor)
    return nav.evaluate_policy(ReactiveController(env), env, episodes=episodes, seed=seed)


@dataclass(frozen=True)
class Ladder:
    """Every rung's E0 evaluations (one per seed) and training curves, with the controller's E0
    evaluation on the same episodes; ``stored`` names the rungs read from the stored run. ``evals``
    also holds :data:`DEPTH`, the working recipe with the depth camera, scored on E0 with that camera,
    and ``depth_controller`` is the controller reading the same camera. ``report`` holds the working
    agent and :data:`DEPTH` on the held-out E0 episodes (:func:`report_jobs`), ``report_controllers``
    the controller with the laser and the depth camera on them."""

    rungs: tuple[str, ...]
    evals: dict[str, list[nav.Evaluation]]
    curves: dict[str, nav.EvalCurve]
    controller: nav.Evaluation
    stored: tuple[str, ...]
    provenance: str
    depth_controller: nav.Evaluation
    report: dict[str, list[nav.Evaluation]]
    report_controllers: tuple[nav.Evaluation, nav.Evaluation]

    def interval(self, rung: str, outcome: str = "goal") -> Interval:
        """The rate of ``outcome`` of ``rung`` over its seeds and the E0 episodes, with its 95% interval
        over seeds and layouts (:func:`~thesis_lib.navigation.experiments.outcome_interval`)."""
        return nav.outcome_interval(self.evals[rung], outcome)

    def pooled(self, rung: str, outcome: str = "goal") -> tuple[float, int]:
        """The rate of ``outcome`` over all the episodes of all the seeds of ``rung``, and their number."""
        outcomes = np.concatenate([e.outcome for e in self.evals[rung]])
        return float(np.mean(outcomes == outcome)), int(outcomes.size)


def live_rungs(profile: str | None = None) -> tuple[str, ...]:
    """The rungs the profile trains while it builds (under ``book``, all but :data:`STORED_RUNGS`)."""
    stored = STORED_RUNGS if current_profile(profile) == STORED_PROFILE else ()
    return tuple(r for r in nav.RUNGS if r not in stored)


def stored_config() -> dict:
    """What the stored run runs: each stored rung's training runs and seeds, and their E0 evaluations."""
    return {
        "runs": ladder_jobs(STORED_PROFILE, STORED_RUNGS),
        "evaluations": evaluation_jobs(STORED_PROFILE, STORED_RUNGS),
    }


def stored_check() -> dict:
    """Trains the first stored rung's seeds, as one batched model, for their first 2,000 steps and repeats
    the first seed's training episodes in that span (outcomes and returns), bit for bit (about 20 s)."""
    jobs = ladder_jobs(STORED_PROFILE, STORED_RUNGS[:1])
    return {"check": nav.first_episodes_again(jobs[0][1], tuple(s for _, _, s in jobs))}


@register_stored(
    STORED_LADDER,
    notebook=NOTEBOOK,
    config=stored_config,
    directory=STORED_DIR,
    check=stored_check,
    unchecked=("navigation/ddpg.py", "navigation/batched.py", "navigation/env.py"),
    unchecked_why="it trains the first stored rung only (plain networks, about 1,000 gradient updates), not "
    "the later rungs' progress reward, uniform warm-up, TD3 fixes or two updates per step",
)
def stored_ladder_runs() -> dict:
    """The rungs between the thesis's recipe and the working agent, trained and scored on E0 at the book
    profile: six batched jobs of three seeds, 100,000 steps each (the record keeps its wall-clock time)."""
    warm_cache(training_calls(STORED_PROFILE, STORED_RUNGS), desc="stored ladder rungs")
    curves, evals = _trained(STORED_PROFILE, STORED_RUNGS)
    first = _runs(STORED_PROFILE, STORED_RUNGS[:1])[STORED_RUNGS[0]][0]
    return {
        "check": nav.first_episodes(first),
        "curves": {rung: {"steps": c.steps, "success": c.success} for rung, c in curves.items()},
        "evals": [
            {"rung": rung, "seeds": [nav.evaluation_data(e) for e in per_seed]}
            for rung, per_seed in evals.items()
        ],
    }


def _from_stored(run: StoredRun) -> tuple[dict, dict]:
    curves = {
        rung: nav.EvalCurve(run.array("curves", rung, "steps"), run.array("curves", rung, "success"))
        for rung in run.data["curves"]
    }
    evals = {e["rung"]: [nav.evaluation_from_data(s) for s in e["seeds"]] for e in run.data["evals"]}
    return curves, evals


def precompute_calls(profile: str | None = None) -> tuple[list[tuple], list[tuple]]:
    """The training calls of the rungs the profile trains (the thesis's own runs left to the main
    runs) and the E0 evaluations of every live rung, for :func:`thesis_lib.core.runner.warm_cache`."""
    rungs = live_rungs(profile)
    training = training_calls(profile, tuple(r for r in rungs if r != nav.RUNGS[0]))
    depth = depth_jobs(profile)
    training += nav.training_calls(depth[0][0], tuple(s for _, s in depth))
    evaluation = [(nav.evaluate_run, job, seed) for _, (job, seed) in evaluation_jobs(profile, rungs)]
    evaluation += [(nav.evaluate_run, job, seed) for job, seed in depth_evaluation_jobs(profile)]
    evaluation += [(nav.evaluate_run, job, seed) for _, (job, seed) in report_jobs(profile)]
    return training, evaluation


def ladder(profile: str | None = None) -> Ladder:
    """Train and score every rung the profile trains (cached), with the controller on the same episodes;
    and the working recipe (laser and depth) and the controller on the held-out E0 episodes."""
    live = live_rungs(profile)
    curves, evals = _trained(profile, live)
    depth = depth_jobs(profile)  # trained first, once, so that the parallel evaluations read the cache
    nav.trained_seeds(depth[0][0], [s for _, s in depth], desc=f"ladder: {DEPTH}")
    evals[DEPTH] = run_jobs(nav.evaluate_run, depth_evaluation_jobs(profile), desc="ladder E0, depth")
    jobs = report_jobs(profile)
    report = nav.grouped(
        [name for name, _ in jobs], run_jobs(nav.evaluate_run, [j for _, j in jobs], desc="E0 held out")
    )
    controllers = [_controller(profile, sensor, nav.EVAL_SEED) for sensor in ("laser", "depth")]
    held_out = tuple(_controller(profile, sensor, nav.REPORT_SEED) for sensor in ("laser", "depth"))
    stored, provenance = tuple(r for r in nav.RUNGS if r not in live), ""
    if stored:
        run = load(STORED_LADDER)
        more_curves, more_evals = _from_stored(run)
        curves, evals, provenance = curves | more_curves, evals | more_evals, run.describe()
    return Ladder(
        nav.RUNGS, evals, curves, controllers[0], stored, provenance, controllers[1], report, held_out
    )
