"""DeepTraffic with clones of the ego, the game's ``otherAgents`` option (spec sec. 3.2), which thesis
002 never uses.

In the game up to ten of the twenty cars can be driven by the player's own policy, each through its
own learning input, deciding on staggered frames; the run's score is then the mean speed of the ego
and its clones. :func:`clones_run` measures what the option changes for two policies of the
observation: doing nothing, and the gap-seeking heuristic (spec sec. 4.5). For each number of clones
it keeps both the game's score and the ego's own speed, since a clone is also traffic for the ego.
Without clones the two policies are the Part's baselines, whose runs :func:`clones` reuses.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.profiles import budget
from thesis_lib.core.runner import run_jobs
from thesis_lib.highway import deeptraffic as dt
from thesis_lib.highway import experiments as highway

POLICIES = ("noop", "gap-seeking")


@dataclass(frozen=True)
class ClonesConfig:
    """The protocol (its environment and evaluation runs) and the numbers of clones to evaluate."""

    protocol: highway.ProtocolConfig = setting(
        highway.ProtocolConfig(),
        "REC §4.5",
        "the protocol whose environment and evaluation runs the baselines use",
        instance=highway.ProtocolConfig,
    )
    counts: tuple[int, ...] = setting(
        (2, 5, 10),
        "REC: the book's choice",
        "numbers of clones evaluated beside none (the game's otherAgents, EXT §3.2, allows 0-10; the "
        "profile's clone_counts, the thesis profile's here)",
        sequence=True,
        min_length=1,
        integer=True,
        low=0,
        high=dt.MAX_OTHER_AGENTS,
    )

    def __post_init__(self) -> None:
        validate(self)


ClonesConfig.__doc__ = parameters_docstring(ClonesConfig)


def clones_config(profile: str | None = None) -> ClonesConfig:
    return ClonesConfig(highway.protocol(profile), tuple(budget("highway", profile)["clone_counts"]))


@dataclass(frozen=True)
class CloneRuns:
    """Per-run speeds (mph) of each policy with each number of clones, shape (len(counts), runs)."""

    counts: tuple[int, ...]
    score: dict[str, np.ndarray]  # the game's: the mean over the ego and its clones
    ego: dict[str, np.ndarray]  # the ego's alone


def clones_run(config: ClonesConfig, seed: int) -> CloneRuns:
    """Evaluate every policy of :data:`POLICIES` with each number of clones of ``config``, on the
    shared evaluation seeds."""
    score: dict[str, list[np.ndarray]] = {name: [] for name in POLICIES}
    ego: dict[str, list[np.ndarray]] = {name: [] for name in POLICIES}
    for n in config.counts:
        env = replace(config.protocol.env, other_agents=n)
        for name in POLICIES:
            result = dt.evaluate(
                highway.baseline_policy(name, env, seed), env, runs=config.protocol.eval_runs
            )
            score[name].append(result.runs_mph)
            ego[name].append(result.ego_runs_mph)
    return CloneRuns(
        config.counts, {k: np.stack(v) for k, v in score.items()}, {k: np.stack(v) for k, v in ego.items()}
    )


def clones(profile: str | None = None) -> CloneRuns:
    """Do-nothing and the gap-seeking heuristic with no clones and the profile's ``clone_counts``
    (10 in the book), ``eval_runs`` runs each."""
    runs = run_jobs(clones_run, [(clones_config(profile), highway.BASE_SEED)], desc="clones")[0]
    alone = highway.baselines(profile)  # no clones: the score is the ego's speed
    return CloneRuns(
        (0, *runs.counts),
        {k: np.vstack([alone[k], v]) for k, v in runs.score.items()},
        {k: np.vstack([alone[k], v]) for k, v in runs.ego.items()},
    )
