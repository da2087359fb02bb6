"""The Part's agents by name, and their outcome rates on an evaluation suite (``navigation evaluate``).

A reader who wants to check a number of Part II without a notebook names an agent, a sensor and a
suite; the agent is trained as the book trains it (or read from the cache of an earlier build) and
played, deterministically, on fixed-seed episodes of the suite:

- ``working``: the last rung of the ladder (:data:`~thesis_lib.navigation.experiments.LADDER`),
  every training seed of the profile;
- ``thesis``: the thesis's recipe as the book reconstructs it, every training seed of the profile;
- ``heuristic``: the reactive controller (:mod:`thesis_lib.navigation.controller`), no training;
- ``sb3``: stable-baselines3's DDPG with the thesis recipe's budget (the reference beside the thesis-literal
  agent; laser only);
- ``sb3-td3``: stable-baselines3's TD3 with the working agent's env, budget and learner settings (the
  reference beside the working agent; laser only).

Each rate is the mean over the seeds' episodes, with the per-seed rates and a 95% interval with the
training seed as the unit (:func:`~thesis_lib.navigation.experiments.outcome_interval`: two-way t over
seeds and layouts; Wilson's over the episodes for the controller, which has no training seed, and for a
single seed, whose own variance it then leaves out, as its ``method`` says).
"""

from __future__ import annotations

from thesis_lib.core.profiles import current_profile
from thesis_lib.navigation import experiments as nav
from thesis_lib.navigation.controller import ReactiveController
from thesis_lib.navigation.env import SUITES, suite

AGENTS: tuple[str, ...] = (*nav.AGENTS, "heuristic", "sb3", "sb3-td3")
#: the stable-baselines3 agents and their configurations
SB3_AGENTS = {"sb3": nav.sb3_config, "sb3-td3": nav.sb3_td3_config}


def policies(
    agent: str, sensor: str = "laser", profile: str | None = None
) -> list[tuple[int | None, object]]:
    """``[(training seed, batch policy)]`` of ``agent`` for ``sensor`` under ``profile`` (seed ``None``:
    the controller, which is not trained)."""
    if agent not in AGENTS:
        raise ValueError(f"agent must be one of {', '.join(AGENTS)}; got {agent!r}")
    if sensor not in nav.SENSORS:
        raise ValueError(f"sensor must be one of {', '.join(nav.SENSORS)}; got {sensor!r}")
    if agent == "heuristic":
        return [(None, ReactiveController(suite("E0", sensor=sensor)))]
    if agent in SB3_AGENTS:
        if sensor != "laser":
            raise ValueError(f"the {agent} reference is trained with the laser only; use --sensor laser")
        config = SB3_AGENTS[agent](profile)
        run = nav.run_jobs(nav.sb3_run, [(config, nav.BASE_SEED)], desc=f"SB3 {config.algo.upper()}")[0]
        return [(nav.BASE_SEED, run.result.policy())]
    return [(run.seed, run.result.policy()) for run in nav.agent_runs(profile, agent, sensor)]


def evaluate_agent(
    agent: str,
    *,
    sensor: str = "laser",
    suite_name: str = "E0",
    episodes: int = 100,
    seed: int = nav.EVAL_SEED,
    profile: str | None = None,
) -> dict:
    """``agent``'s goal, collision and time-out rates on ``episodes`` fixed episodes of ``suite_name``.

    Every policy of the agent (one per training seed) plays the same episodes, drawn from ``seed``.
    Returns ``{"agent", "sensor", "suite", "profile", "episodes", "training_seeds", "goal",
    "collision", "timeout"}``, each rate as ``{"rate", "per_seed", "low", "high", "method"}``: the rate
    over every episode played, each seed's rate, and the 95% interval with the training seed as the unit
    (:func:`~thesis_lib.navigation.experiments.outcome_interval`), which says its method.
    """
    if suite_name not in SUITES:
        raise ValueError(f"suite must be one of {', '.join(SUITES)}; got {suite_name!r}")
    if not (isinstance(episodes, int) and episodes >= 1):
        raise ValueError(f"episodes must be an integer >= 1; got {episodes!r}")
    if not (isinstance(seed, int) and seed >= 0):
        raise ValueError(f"seed must be an integer >= 0; got {seed!r}")
    played = policies(agent, sensor, profile)
    env = suite(suite_name, sensor=sensor)
    evaluations = [nav.evaluate_policy(policy, env, episodes=episodes, seed=seed) for _, policy in played]
    n = episodes * len(evaluations)
    result: dict = {
        "agent": agent,
        "sensor": sensor,
        "suite": suite_name,
        "profile": current_profile(profile),
        "episodes": n,
        "training_seeds": [s for s, _ in played if s is not None],
    }
    fixed = agent == "heuristic"
    for outcome in nav.OUTCOMES:
        i = nav.outcome_interval(evaluations, outcome, fixed=fixed)
        per_seed = [float(e.rate(outcome)) for e in evaluations]
        result[outcome] = {
            "rate": i.estimate,
            "per_seed": per_seed,
            "low": i.low,
            "high": i.high,
            "method": i.method,
        }
    return result
