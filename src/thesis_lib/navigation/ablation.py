"""Ablations of thesis 001's design choices (spec sec. 9: claims C4, C6-C9, C13, C15), and the
reduction of the book profile's network widths measured against the spec's wider book networks.

Each ablation changes one setting of the main laser run (:func:`navigation.run_config`), trains one
DDPG agent per ablation seed with the same budget, and evaluates it deterministically on the same
fixed E0 episodes (and, where its claim needs it, on E1 or the large arenas of E4). The unchanged
run, ``baseline``, is trained with the same seeds, so every comparison is at equal experience.

The ``book`` profile trains only the ablations of :data:`REQUIRED` while it builds. The others, a full
training run each, are the stored run ``navigation-ablations-book`` (:mod:`thesis_lib.core.references`):
:func:`stored_ablation_runs` trains and evaluates them with the same code, budget and seeds as the
build, and :func:`ablations` reads their evaluations beside the runs it trained.

The thesis-literal agent reaches the goal too rarely for two of these choices to show, so
:func:`working_ablations` puts them back into the working agent (issue 19), one at a time, over its
seeds and budget: batch normalisation (C15b) and the raw distance input (C6b), scored on E0 and the
large arenas. Under the ``book`` profile they are the stored run ``navigation-working-ablations-book``.

Claim C4 (the Table 5.1 noise keeps the robot moving early in training) concerns the first episodes,
when the actor is still untrained and epsilon is near 1: :func:`early_exploration` plays those
episodes with a freshly initialised actor and each exploration rule, without learning.
"""

from __future__ import annotations

import dataclasses
from dataclasses import MISSING, dataclass
from pathlib import Path

import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.profiles import budget, current_profile
from thesis_lib.core.references import StoredRun, load, register_stored
from thesis_lib.core.runner import run_jobs, warm_cache
from thesis_lib.core.seeding import seed_everything, spawn_seeds
from thesis_lib.navigation import experiments as nav
from thesis_lib.navigation.ddpg import Actor, Exploration, NetConfig, NoiseConfig, actor_policy, epsilon_at
from thesis_lib.navigation.env import MaplessNavEnv, NavConfig, suite

NOTEBOOK = "notebooks/navigation/ablations.md"
ABLATION_SEED = 1_001

#: name -> (claim, field changes of the run): ``env`` NavConfig, ``net`` NetConfig fields. The first
#: three are always run; the others only where the profile's ``all_ablations`` is set.
ABLATIONS: dict[str, tuple[str, dict[str, dict]]] = {
    "baseline": ("-", {}),
    "product reward": ("C8", {"env": {"reward_form": "product"}}),
    "no shaping": ("C7", {"env": {"shaping": "none"}}),
    "raw distance": ("C6", {"env": {"distance_feature": "raw"}}),
    "contact termination": ("C9", {"env": {"collision_rule": "contact"}}),
    "fixed layout": ("C13", {"env": {"layout": "fixed"}}),
    "no normalisation": ("C15", {"net": {"norm": "none"}}),
    "wider networks": ("book widths", {"net": {"width": 256, "branch_width": 64}}),
}
#: extra suites an ablation is evaluated on (E0 always), for the claim it tests.
EXTRA_SUITES: dict[str, tuple[str, ...]] = {
    "baseline": ("E1", "E4-40", "E4-60"),
    "raw distance": ("E4-40", "E4-60"),
    "contact termination": ("E1",),
}


def ablation_config(name: str, profile: str | None = None) -> nav.RunConfig:
    """The laser run of ``profile`` with ablation ``name``'s changes, for the ablation budget.

    The baseline keeps the main run's label, so that when the ablation budget equals the main one
    it *is* the main laser run (read from the cache, not trained twice).
    """
    if name not in ABLATIONS:
        raise ValueError(f"unknown ablation {name!r}; ablations: {', '.join(ABLATIONS)}")
    changes = ABLATIONS[name][1]
    config = nav.run_config(
        profile,
        sensor="laser",
        label=None if name == "baseline" else name,
        env=changes.get("env"),
        steps=budget("navigation", profile)["ablation_steps"],
    )
    if "net" in changes:
        net = dataclasses.replace(config.agent.net, **changes["net"])
        config = dataclasses.replace(config, agent=dataclasses.replace(config.agent, net=net))
    return config


def ablation_seeds(profile: str | None = None) -> list[int]:
    """The first seeds of the main runs: an ablation and the baseline share their initial weights."""
    n = budget("navigation", profile)["ablation_seeds"]
    return spawn_seeds(nav.BASE_SEED, max(n, budget("navigation", profile)["seeds"]))[:n]


REQUIRED: tuple[str, ...] = ("baseline", "product reward", "raw distance")


def ablation_names(profile: str | None = None) -> tuple[str, ...]:
    """The ablations the profile runs: all of them, or only :data:`REQUIRED`."""
    return tuple(ABLATIONS) if budget("navigation", profile)["all_ablations"] else REQUIRED


def ablation_jobs(
    profile: str | None = None, names: tuple[str, ...] | None = None
) -> list[tuple[str, nav.RunConfig, int]]:
    """``(ablation name, run config, seed)`` for every ablation the profile runs (or ``names``), and
    every seed."""
    return [
        (name, ablation_config(name, profile), seed)
        for name in (names or ablation_names(profile))
        for seed in ablation_seeds(profile)
    ]


def evaluation_jobs(
    profile: str | None = None, names: tuple[str, ...] | None = None
) -> list[tuple[str, tuple[nav.EvalJob, int]]]:
    """E0 (and the claim's extra suites) for every ablation run (or those of ``names``), on the fixed
    episodes."""
    episodes = budget("navigation", profile)["sweep_episodes"]
    jobs = []
    for ablation, config, seed in ablation_jobs(profile, names):
        for name in ("E0", *EXTRA_SUITES.get(ablation, ())):
            env = suite(name, sensor="laser", **_carried(config.env))
            jobs.append((ablation, (nav.EvalJob(config, seed, name, env, episodes), nav.EVAL_SEED)))
    return jobs


def _carried(env: NavConfig) -> dict:
    """The training settings that define what the agent observes and how it is scored, which an
    evaluation suite must keep (the distance feature it was trained on; its reward reading)."""
    keep = ("distance_feature", "reward_form", "shaping")
    return {field: getattr(env, field) for field in keep}


@dataclass(frozen=True)
class AblationResults:
    """``evals[(name, suite)]``: one evaluation per seed; ``curves[name]``: the evaluations while training.

    ``stored`` names the ablations read from the stored run (``provenance`` says where it comes from)
    rather than trained by this build.
    """

    evals: dict[tuple[str, str], list[nav.Evaluation]]
    curves: dict[str, nav.EvalCurve]
    claims: dict[str, str]
    stored: tuple[str, ...] = ()
    provenance: str = ""

    @property
    def names(self) -> list[str]:
        return list(self.curves)


STORED_DIR = Path(__file__).resolve().parent / "stored"
STORED_ABLATIONS = "navigation-ablations-book"
STORED_PROFILE = "book"


def stored_names() -> tuple[str, ...]:
    """The ablations the stored run holds: those the ``book`` profile does not train while it builds."""
    return tuple(name for name in ABLATIONS if name not in ablation_names(STORED_PROFILE))


def stored_config() -> dict:
    """What the stored run runs: each ablation's training run and seed, and its evaluations."""
    return {
        "runs": ablation_jobs(STORED_PROFILE, stored_names()),
        "evaluations": evaluation_jobs(STORED_PROFILE, stored_names()),
    }


def _trained(profile: str | None, names: tuple[str, ...]) -> tuple[dict, dict]:
    """Train and evaluate the ablations ``names`` (cached): their curves and their evaluations."""
    jobs = ablation_jobs(profile, names)
    runs = nav.grouped(
        [name for name, _, _ in jobs],
        run_jobs(nav.train_run, [(config, seed) for _, config, seed in jobs], desc="DDPG ablations"),
    )
    evals = _scored(evaluation_jobs(profile, names), "ablation evaluations")
    return {name: nav.eval_curve(r) for name, r in runs.items()}, evals


def _scored(jobs: list[tuple[str, tuple[nav.EvalJob, int]]], desc: str) -> dict:
    """``{(name, suite): [evaluation per seed]}`` of the ``(name, (evaluation job, episode seed))`` jobs."""
    return nav.grouped(
        [(name, job.suite) for name, (job, _) in jobs],
        run_jobs(nav.evaluate_run, [job for _, job in jobs], desc=desc),
    )


def stored_check() -> dict:
    """Trains the first stored ablation for its first 2,000 steps and repeats its training episodes'
    outcomes and returns in that span, bit for bit (about 30 s).

    A run's first steps do not depend on its length: evaluations draw on none of the training's
    random streams, so the short run plays the long one's first episodes.
    """
    _, config, seed = ablation_jobs(STORED_PROFILE, stored_names())[0]
    return {"check": nav.first_episodes_again(config, (seed,))}


@register_stored(
    STORED_ABLATIONS,
    notebook=NOTEBOOK,
    config=stored_config,
    directory=STORED_DIR,
    check=stored_check,
    unchecked=("navigation/ddpg.py", "navigation/env.py"),
    unchecked_why="it trains the first stored ablation only (no shaping, about 1,000 gradient updates), not "
    "the contact-termination rule, the fixed layout, or the networks without normalisation or wider",
)
def stored_ablation_runs() -> dict:
    """The ablations the book profile does not train while building, trained and evaluated at that
    profile (five runs of 30,000 steps, one of them at the wider widths; the record keeps its
    wall-clock time)."""
    warm_cache(
        [(nav.train_run, config, seed) for _, config, seed in ablation_jobs(STORED_PROFILE, stored_names())],
        desc="stored ablations",
    )
    curves, evals = _trained(STORED_PROFILE, stored_names())
    _, config, seed = ablation_jobs(STORED_PROFILE, stored_names())[0]
    return _record(nav.trained(config, seed), curves, evals)


def _record(first: nav.TrainRun, curves: dict, evals: dict) -> dict:
    """A stored ablation run's data: the first run's first episodes (its check), every ablation's
    evaluation curve, and its evaluations per suite and seed (read back by :func:`_from_stored`)."""
    return {
        "check": nav.first_episodes(first),
        "curves": {name: {"steps": c.steps, "success": c.success} for name, c in curves.items()},
        "evals": [
            {"name": name, "suite": suite, "seeds": [nav.evaluation_data(e) for e in per_seed]}
            for (name, suite), per_seed in evals.items()
        ],
    }


def _from_stored(run: StoredRun) -> tuple[dict, dict]:
    curves = {
        name: nav.EvalCurve(run.array("curves", name, "steps"), run.array("curves", name, "success"))
        for name in run.data["curves"]
    }
    evals = {
        (e["name"], e["suite"]): [nav.evaluation_from_data(s) for s in e["seeds"]] for e in run.data["evals"]
    }
    return curves, evals


def ablations(profile: str | None = None) -> AblationResults:
    """Train and evaluate every ablation the profile runs (cached); under the ``book`` profile, read
    the others from the stored run."""
    curves, evals = _trained(profile, ablation_names(profile))
    stored, provenance = (), ""
    if current_profile(profile) == STORED_PROFILE and stored_names():
        run = load(STORED_ABLATIONS)
        more_curves, more_evals = _from_stored(run)
        curves, evals, stored, provenance = (
            {**curves, **more_curves},
            {**evals, **more_evals},
            tuple(more_curves),
            run.describe(),
        )
    return AblationResults(
        evals, curves, {name: claim for name, (claim, _) in ABLATIONS.items()}, stored, provenance
    )


# --- the working agent's ablations (claims C6b, C15b) ------------------------------------------------

#: name -> (claim, field changes of the working agent's laser run: ``env`` NavConfig, ``net`` NetConfig
#: fields). The thesis-literal agent reaches the goal too rarely for these two choices to show in its
#: ablations (C6, C15), so they are put back into the working recipe, one at a time.
WORKING_ABLATIONS: dict[str, tuple[str, dict[str, dict]]] = {
    "working agent": ("-", {}),
    "batch normalisation": ("C15b", {"net": {"norm": "bn"}}),
    "raw distance": ("C6b", {"env": {"distance_feature": "raw"}}),
}
#: the ablations proper, all but the working agent itself: what the book profile reads from the stored run
WORKING_CHANGES: tuple[str, ...] = tuple(WORKING_ABLATIONS)[1:]
#: the suites every working-agent ablation is scored on: E0, and the large arenas of the 1/d claim
WORKING_SUITES: tuple[str, ...] = ("E0", "E4-40", "E4-60")
STORED_WORKING = "navigation-working-ablations-book"


def working_config(name: str, profile: str | None = None) -> nav.RunConfig:
    """The working agent's laser run of ``profile`` with the changes of ``name`` (one of
    :data:`WORKING_ABLATIONS`); ``"working agent"`` is that run itself."""
    if name not in WORKING_ABLATIONS:
        raise ValueError(
            f"unknown working-agent ablation {name!r}; choose one of {', '.join(WORKING_ABLATIONS)}"
        )
    config = nav.agent_config(profile, "working")
    changes = WORKING_ABLATIONS[name][1]
    if not changes:
        return config
    agent = dataclasses.replace(
        config.agent, net=dataclasses.replace(config.agent.net, **changes.get("net", {}))
    )
    env = dataclasses.replace(config.env, **changes.get("env", {}))
    return dataclasses.replace(config, env=env, agent=agent, label=f"{config.label}, {name}")


def working_trained(profile: str | None = None) -> tuple[str, ...]:
    """The working-agent ablations ``profile`` trains (under ``book``, only the working agent itself: the
    others are the stored run)."""
    return (
        tuple(WORKING_ABLATIONS)[:1]
        if current_profile(profile) == STORED_PROFILE
        else tuple(WORKING_ABLATIONS)
    )


def working_evaluation_jobs(
    profile: str | None = None, names: tuple[str, ...] = tuple(WORKING_ABLATIONS)
) -> list[tuple[str, tuple[nav.EvalJob, int]]]:
    """``(name, (evaluation job, episode seed))``: every seed of every ablation ``names`` on
    :data:`WORKING_SUITES`, on the fixed episodes of the suites figure (the working agent's own
    evaluations are those of :func:`~thesis_lib.navigation.experiments.evaluation_jobs`)."""
    seeds, episodes = (
        tuple(nav.agent_seeds(profile, "working")),
        budget("navigation", profile)["suite_episodes"],
    )
    jobs = []
    for name in names:
        config = working_config(name, profile)
        batch = seeds if nav.batchable(config) else ()
        for seed in seeds:
            for suite_name in WORKING_SUITES:
                env = suite(suite_name, sensor="laser", distance_feature=config.env.distance_feature)
                jobs.append(
                    (name, (nav.EvalJob(config, seed, suite_name, env, episodes, batch), nav.EVAL_SEED))
                )
    return jobs


def working_calls(profile: str | None = None, names: tuple[str, ...] | None = None) -> list[tuple]:
    """The training calls of the working-agent ablations ``names`` (by default those ``profile`` trains,
    the working agent itself left to the Part's main runs), for :func:`~thesis_lib.core.runner.warm_cache`."""
    names = names if names is not None else working_trained(profile)[1:]
    seeds = tuple(nav.agent_seeds(profile, "working"))
    return [call for name in names for call in nav.training_calls(working_config(name, profile), seeds)]


def _working(profile: str | None, names: tuple[str, ...]) -> tuple[dict, dict]:
    """Train (cached) and score the working-agent ablations ``names``: their curves and evaluations."""
    seeds = nav.agent_seeds(profile, "working")
    runs = {
        name: nav.trained_seeds(working_config(name, profile), seeds, desc=f"working agent: {name}")
        for name in names
    }
    evals = _scored(working_evaluation_jobs(profile, names), "working-agent ablations")
    return {name: nav.eval_curve(r) for name, r in runs.items()}, evals


def working_stored_config() -> dict:
    """What the stored run of the working-agent ablations runs: each one's training run and seeds, and
    its evaluations."""
    return {
        "runs": [(name, working_config(name, STORED_PROFILE)) for name in WORKING_CHANGES],
        "seeds": nav.agent_seeds(STORED_PROFILE, "working"),
        "evaluations": working_evaluation_jobs(STORED_PROFILE, WORKING_CHANGES),
    }


def working_stored_check() -> dict:
    """Trains the first stored working-agent ablation's first seed (batch normalisation: no batched
    model) for its first 2,000 steps and repeats its training episodes in that span (outcomes and
    returns), bit for bit (about 20 s). The span lies inside the uniform warm-up: the learner is not
    run, and a change to it needs the record re-made."""
    config, seed = (
        working_config(WORKING_CHANGES[0], STORED_PROFILE),
        nav.agent_seeds(STORED_PROFILE, "working")[0],
    )
    return {"check": nav.first_episodes_again(config, (seed,))}


@register_stored(
    STORED_WORKING,
    notebook=NOTEBOOK,
    config=working_stored_config,
    directory=STORED_DIR,
    check=working_stored_check,
    unchecked=("navigation/ddpg.py", "navigation/batched.py", "navigation/env.py"),
    unchecked_why="its 2,000 steps lie inside the 5,000-step uniform warm-up, so no gradient update runs, "
    "and the raw-distance input is not trained",
)
def stored_working_ablations() -> dict:
    """The working-agent ablations, trained and scored at the book profile: batch normalisation (three
    runs of 100,000 steps, one per seed: its networks cannot train as one batched model) and the raw
    distance (one batched job of three seeds); the record keeps its wall-clock time."""
    warm_cache(working_calls(STORED_PROFILE, WORKING_CHANGES), desc="stored working-agent ablations")
    curves, evals = _working(STORED_PROFILE, WORKING_CHANGES)
    first = nav.trained_seeds(
        working_config(WORKING_CHANGES[0], STORED_PROFILE), nav.agent_seeds(STORED_PROFILE, "working")
    )
    return _record(first[0], curves, evals)


def working_ablations(profile: str | None = None) -> AblationResults:
    """The working agent and its ablations on :data:`WORKING_SUITES` (cached); under the ``book``
    profile the ablations are read from the stored run ``navigation-working-ablations-book``."""
    curves, evals = _working(profile, working_trained(profile))
    stored, provenance = (), ""
    if current_profile(profile) == STORED_PROFILE:
        run = load(STORED_WORKING)
        more_curves, more_evals = _from_stored(run)
        curves, evals, stored, provenance = (
            curves | more_curves,
            evals | more_evals,
            tuple(more_curves),
            run.describe(),
        )
    return AblationResults(
        evals, curves, {name: claim for name, (claim, _) in WORKING_ABLATIONS.items()}, stored, provenance
    )


# --- claim C4: the first episodes of training -------------------------------------------------------

#: exploration rules compared by C4: Table 5.1 under the template reading, a true OU process, and
#: the template with a zero mean for the linear velocity.
EXPLORATION_RULES: dict[str, dict] = {
    "template, µ_v = 0.5 (Table 5.1)": {},
    "true OU, µ_v = 0.5": {"mode": "ou"},
    "template, µ_v = 0": {"mu": (0.0, 0.0)},
}
SLOW = 0.05  # m/s: "stuck" (spec C4)


@dataclass(frozen=True)
class EarlyExploration:
    """The first ``episodes`` of training under one exploration rule, with an untrained actor.

    ``slow_fraction``: fraction of steps whose executed linear velocity is below 0.05 (normalised
    units, v_max = 1 m/s); ``outcome``: per episode; ``v``: the executed linear velocities.
    """

    rule: str
    slow_fraction: float
    outcome: np.ndarray
    steps: np.ndarray
    v: np.ndarray

    def rate(self, outcome: str) -> float:
        return float(np.mean(self.outcome == outcome))


@dataclass(frozen=True)
class EarlyConfig:
    """The first episodes of a training run under one exploration rule (claim C4), played by
    :func:`early_run`; :func:`early_jobs` makes one per rule and seed, no field has a default."""

    rule: str = setting(
        MISSING, "REC §9 (C4)", "the exploration rule's name, a key of EXPLORATION_RULES", text=True
    )
    noise: NoiseConfig = setting(
        MISSING,
        "THESIS Table 5.1 / REC §9 (C4)",
        "the main run's exploration with the rule's changes",
        instance=NoiseConfig,
    )
    net: NetConfig = setting(
        MISSING,
        "REC §5.6",
        "the main run's networks (the actor stays at its initial weights)",
        instance=NetConfig,
    )
    env: NavConfig = setting(
        MISSING,
        "THESIS §5.2.3 / REC §3.6",
        "the main run's training world, thesis reset rules",
        instance=NavConfig,
    )
    episodes: int = setting(
        MISSING,
        "REC §9 (C4)",
        "episodes played from the start of training (the profile's early_episodes)",
        integer=True,
        low=1,
    )

    def __post_init__(self) -> None:
        validate(self)


EarlyConfig.__doc__ = parameters_docstring(EarlyConfig)


def early_run(config: EarlyConfig, seed: int) -> EarlyExploration:
    """Play the first ``episodes`` of a training run (thesis reset rules, epsilon decaying per
    episode) with the actor at its initial weights: before the warm-up ends nothing is learned."""
    seed_everything(seed)
    actor = Actor(config.net)
    policy = actor_policy(actor.eval())
    explore = Exploration(config.noise, np.random.default_rng(seed))
    env = MaplessNavEnv(config.env)
    low, high = env.action_space.low, env.action_space.high
    obs, _ = env.reset(seed=seed)
    outcomes, steps, velocities = [], [], []
    for episode in range(config.episodes):
        explore.reset()
        eps = epsilon_at(config.noise, episode=episode, step=0)
        n = 0
        while True:
            action = np.clip(explore(policy(obs[None])[0], eps), low, high)
            velocities.append(float(action[0]))
            obs, _, terminated, truncated, info = env.step(action.astype(np.float32))
            n += 1
            if terminated or truncated:
                break
        outcomes.append(info["outcome"])
        steps.append(n)
        obs, _ = env.reset()
    v = np.array(velocities)
    return EarlyExploration(config.rule, float(np.mean(v < SLOW)), np.array(outcomes), np.array(steps), v)


def early_jobs(profile: str | None = None) -> list[tuple[EarlyConfig, int]]:
    base = nav.run_config(profile)
    episodes = budget("navigation", profile)["early_episodes"]
    return [
        (
            EarlyConfig(
                rule, dataclasses.replace(base.agent.noise, **changes), base.agent.net, base.env, episodes
            ),
            seed,
        )
        for rule, changes in EXPLORATION_RULES.items()
        for seed in spawn_seeds(ABLATION_SEED, 3)
    ]


def early_exploration(profile: str | None = None) -> dict[str, list[EarlyExploration]]:
    """Claim C4: slow steps and time-outs in the first episodes, per exploration rule and seed."""
    jobs = early_jobs(profile)
    return nav.grouped(
        [config.rule for config, _ in jobs], run_jobs(early_run, jobs, desc="early exploration")
    )


def precompute_calls(profile: str | None = None) -> list:
    """The training calls of this module, for the Part's :func:`navigation.precompute`."""
    calls = [(nav.train_run, config, seed) for _, config, seed in ablation_jobs(profile)]
    return sorted(calls, key=lambda call: -call[1].agent.net.width)  # the wider (slower) runs first
