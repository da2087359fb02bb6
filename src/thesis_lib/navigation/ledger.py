"""Part II's claims ledger (C1-C15, spec sec. 9), judged from the runs of every experiment module of
the Part, and :func:`precompute`, which starts every run of the Part, two processes at a time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from thesis_lib.core.claims import (
    MIN_SEEDS,
    ClaimRecord,
    Verdict,
    all_of,
    interval_verdict,
    judge,
)
from thesis_lib.core.profiles import current_profile
from thesis_lib.core.runner import warm_cache
from thesis_lib.core.stats import (
    Interval,
    crossed_interval,
    difference_interval,
    power_text,
    seed_interval,
    seeds_needed,
    welch_interval,
)
from thesis_lib.navigation import ablation as ab
from thesis_lib.navigation import deployment as navigation_deploy
from thesis_lib.navigation import discrete as navigation_discrete
from thesis_lib.navigation import ladder as navigation_ladder
from thesis_lib.navigation.ddpg import Actor, Critic, NetConfig, parameter_counts
from thesis_lib.navigation.experiments import (
    BASE_SEED,
    EVAL_SEED,
    REPORT_SEED,
    SENSORS,
    Evaluation,
    agent_calls,
    agent_label,
    evaluate_run,
    evaluation_jobs,
    evaluations,
    outcome_interval,
    outcome_table,
    sb3_config,
    sb3_run,
    sb3_td3_config,
    training,
)

# --- the whole Part, precomputed ---------------------------------------------------------------------


def precompute(profile: str | None = None) -> int:
    """Train every agent of the Part side by side (one process per core) and cache the runs.

    Longest first: the working agent (laser and depth), stable-baselines3's TD3 beside it, the other
    rungs of the ladder and the working agent's ablations the profile trains, the wider ablation, the
    thesis-literal agent, the other ablations, stable-baselines3's DDPG, the discrete-action DQN of
    C14; then the evaluations. Returns
    how many runs were computed.
    """
    ablation_calls = ab.precompute_calls(profile)
    ladder_training, ladder_evaluations = navigation_ladder.precompute_calls(profile)
    calls = [
        *agent_calls(profile, "working"),
        (sb3_run, sb3_td3_config(profile), BASE_SEED),
        *ladder_training,
        *ab.working_calls(profile),
        *ablation_calls[:1],
        *agent_calls(profile, "thesis"),
        *ablation_calls[1:],
        (sb3_run, sb3_config(profile), BASE_SEED),
        *((navigation_discrete.dqn_run, c, s) for c, s in navigation_discrete.jobs(profile)),
    ]
    done = warm_cache(calls, desc="Part II training")
    eval_calls = [(evaluate_run, job, seed) for _, job, seed in evaluation_jobs(profile)]
    eval_calls += [(evaluate_run, job, seed) for _, (job, seed) in ab.evaluation_jobs(profile)]
    eval_calls += ladder_evaluations
    eval_calls += [
        (evaluate_run, job, seed)
        for _, (job, seed) in ab.working_evaluation_jobs(profile, ab.working_trained(profile)[1:])
    ]
    return done + warm_cache(eval_calls, desc="Part II evaluations")


# --- the claims ledger C1-C15 (spec sec. 9) ----------------------------------------------------------

NOTEBOOK_CLAIMS = "notebooks/navigation/conclusions.md"
MISSING = "n/a (missing from source)"

#: float rounding allowed where a measured rate meets a threshold (rates are means of ratios of counts,
#: so a rate exactly at a threshold can land a few ulps below it)
ROUNDING = 1e-9


def _at_least(value: float, threshold: float) -> bool:
    """``value >= threshold`` up to :data:`ROUNDING` (False for NaN)."""
    return bool(value >= threshold - ROUNDING)


def _relative_verdict(better: int, of: int) -> Verdict:
    """Confirmed when all ``of`` comparisons go the claim's way, refuted when none does, else partly."""
    return Verdict.CONFIRMED if better == of else Verdict.PARTLY if better else Verdict.REFUTED


def _mean(values) -> float:
    values = [v for v in values if np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


def _success(evals: list[Evaluation]) -> float:
    return _mean([e.success for e in evals])


#: the wording shared by the rows that compare two settings without a margin
NO_MARGIN = "no margin: any difference in the claimed direction counts (a choice)"

# C1 (sec. 5.2.4-5.2.5) ------------------------------------------------------------------------------

#: actor / critic totals (trainable + BN moving statistics) under the spec's reading of Figs 5.3-5.4
C1_TOTALS = (1_386_798, 1_492_369)
C1_TOLERANCE = (
    f"exact: the totals must equal {C1_TOTALS[0]:,} / {C1_TOTALS[1]:,} (integer counts, so no margin; the "
    "book's count, the thesis's table being missing), and every thesis-literal run's last critic loss must "
    "be finite"
)


def c1_verdict(m: tuple[tuple[int, int], bool]) -> bool:
    """C1 from ((actor total, critic total), all critic losses finite): both totals exact, and finite."""
    counts, finite = m
    return tuple(counts) == C1_TOTALS and bool(finite)


# C2, C3 (ch. 1; sec. 5.2.1) -------------------------------------------------------------------------

#: the success rate on E0 that the ledger calls "learned map-less navigation" (REC: the thesis
#: reports no rate).
LEARNED = 0.5
#: the rise of the evaluation goal rate during training that the ledger calls "learning" (REC)
LEARNING_RISE = 0.1


def learned_tolerance(agent: str) -> str:
    """C2 / C3's tolerance for ``agent`` (both thresholds are choices: the thesis prints no rate)."""
    return (
        f"the {agent}'s E0 success (mean over seeds) >= {LEARNED:.0%}: a choice, the thesis prints no rate; "
        f"partly where the evaluation goal rate rose by {LEARNING_RISE * 100:.0f} points or more from the "
        "first evaluation to the last (a choice): learning, not yet navigation, within the budget"
    )


def learned_verdict(m: tuple[float, float, float]) -> Verdict:
    """C2 / C3 from (E0 success, first and last evaluation goal rate): E0 success >= :data:`LEARNED`:
    confirmed; a rise of :data:`LEARNING_RISE` or more: partly; otherwise refuted within the budget."""
    success, first, last = m
    if _at_least(success, LEARNED):
        return Verdict.CONFIRMED
    return Verdict.PARTLY if _at_least(last - first, LEARNING_RISE) else Verdict.REFUTED


# C2b, C3b (ch. 1, this book's ladder) ---------------------------------------------------------------

#: C2b's target for the working agent (a choice): the 95% interval of its E0 goal rate above this rate,
#: and the interval of its gap to the reactive controller on the same episodes above 0
WORKING_LOW = 0.7
#: where C2b and C3b are measured: E0 episodes no choice of the ladder saw
HELD_OUT = f"on the held-out E0 episodes (seed {REPORT_SEED}; the ladder was climbed on seed {EVAL_SEED}'s)"
C2B_TOLERANCE = (
    f"{HELD_OUT}: the 95% interval of the E0 goal rate (two-way t over seeds x layouts) wholly above "
    f"{WORKING_LOW:.0%}, and "
    "the interval of the gap to the reactive controller on the same episodes (paired by layout) wholly above "
    f"0: a choice; refuted where either lies wholly below; inconclusive where one straddles; underpowered "
    "on fewer than 5 seeds"
)


@dataclass(frozen=True)
class AgainstController:
    """A learned agent's E0 goal rate over its seeds and the fixed E0 episodes, the reactive controller's
    on the same episodes, and the gap between them paired by episode (C2b, C3b)."""

    agent: Interval
    controller: Interval
    gap: Interval
    collision: float


def against_controller(evals: list[Evaluation], controller: Evaluation) -> AgainstController:
    """:class:`AgainstController` of ``evals`` (one per seed) beside ``controller``'s evaluation."""
    return AgainstController(
        outcome_interval(evals),
        outcome_interval([controller], fixed=True),
        difference_interval(outcome_table(evals), outcome_table([controller])),
        float(outcome_table(evals, "collision").mean()),
    )


def against_text(head: str, controller: str, m: AgainstController, target: float) -> str:
    """C2b / C3b's measured text: ``head`` names the agent, ``controller`` the controller's sensor."""
    text = (
        f"{head}, on held-out E0 episodes (never used for a choice): goal {m.agent.text()}, collision "
        f"{m.collision:.0%}; the reactive controller{controller} on the same episodes {m.controller.text()}; "
        f"gap to it {m.gap.text('+.0%')}"
    )
    if m.agent.n_seeds < MIN_SEEDS:
        return (
            f"{text}; underpowered: against {target:.0%}, {power_text(m.agent, size=target)}; against the "
            f"controller, {power_text(m.gap)}"
        )
    return text


def working_e0(ladder) -> AgainstController:
    """:func:`against_controller` of the working agent (laser) on the held-out E0 episodes, which no
    choice of the ladder saw (:func:`~thesis_lib.navigation.ladder.report_jobs`)."""
    return against_controller(ladder.report[ladder.rungs[-1]], ladder.report_controllers[0])


def working_verdict(m: AgainstController) -> Verdict:
    """C2b: the goal rate's interval above :data:`WORKING_LOW` and the gap's above 0
    (:func:`~thesis_lib.core.claims.interval_verdict`, both parts)."""
    return all_of(interval_verdict(m.agent, size=WORKING_LOW), interval_verdict(m.gap))


#: C3b's target for the working recipe with the depth camera (a choice)
DEPTH_GOAL = 0.6
C3B_TOLERANCE = (
    f"{HELD_OUT}: the 95% interval of the E0 goal rate (two-way t over seeds x layouts) wholly above "
    f"{DEPTH_GOAL:.0%} "
    "(depth camera): a choice; refuted where it lies wholly below; inconclusive where it straddles; "
    "underpowered on fewer than 5 seeds"
)


def depth_e0(ladder) -> AgainstController:
    """:func:`against_controller` of the working recipe with the depth camera
    (:data:`thesis_lib.navigation.ladder.DEPTH`) on the held-out E0 episodes, beside the controller
    reading the same camera."""
    return against_controller(ladder.report[navigation_ladder.DEPTH], ladder.report_controllers[1])


def depth_verdict(m: AgainstController) -> Verdict:
    """C3b: the goal rate's interval above :data:`DEPTH_GOAL`."""
    return interval_verdict(m.agent, size=DEPTH_GOAL)


def against_intervals(m: AgainstController) -> dict[str, Interval]:
    return {
        "agent E0 goal rate": m.agent,
        "controller E0 goal rate": m.controller,
        "gap to the controller": m.gap,
    }


# comparisons of two settings (C6, C8, C13-C15) ----------------------------------------------------


@dataclass(frozen=True)
class Comparison:
    """Setting A against setting B: each one's interval over its seeds and the difference's (A - B)."""

    a: Interval
    b: Interval
    difference: Interval


def outcome_comparison(a: list[Evaluation], b: list[Evaluation], outcome: str = "goal") -> Comparison:
    """The rate of ``outcome`` of A and B (one evaluation per seed each, all on the same fixed episodes),
    their difference paired by episode (:func:`~thesis_lib.core.stats.difference_interval`)."""
    return Comparison(
        outcome_interval(a, outcome),
        outcome_interval(b, outcome),
        difference_interval(outcome_table(a, outcome), outcome_table(b, outcome)),
    )


def seed_comparison(a, b, bounds=(-np.inf, np.inf)) -> Comparison:
    """A per-seed statistic of A and B (one value per seed each): t intervals, Welch's for the difference."""
    width = bounds[1] - bounds[0]
    return Comparison(
        seed_interval(a, bounds=bounds),
        seed_interval(b, bounds=bounds),
        welch_interval(a, b, bounds=(-width, width)),
    )


def table_comparison(a: np.ndarray, b: np.ndarray, bounds=(-np.inf, np.inf)) -> Comparison:
    """A per-episode statistic of A and B as seeds x episodes tables on the same fixed episodes: two-way t
    intervals over seeds and layouts, and the difference paired by episode."""
    return Comparison(
        crossed_interval(a, bounds=bounds), crossed_interval(b, bounds=bounds), difference_interval(a, b)
    )


def path_comparison(a: list[Evaluation], b: list[Evaluation]) -> Comparison | None:
    """The per-seed path ratio (goal episodes only) of A against B (:func:`seed_comparison`), or None
    where a seed of either reached no goal, so that it has no path ratio."""
    ratios = [np.array([e.mean_path_ratio for e in evals]) for evals in (a, b)]
    return (
        seed_comparison(*ratios, bounds=(1.0, np.inf)) if all(np.isfinite(r).all() for r in ratios) else None
    )


def tell(m: Comparison) -> str:
    """How A stands to B by the interval of their difference: ``"is above"``, ``"is below"``, or
    ``"cannot be told apart from"`` (overlap is not "no effect": the runs cannot decide)."""
    d = m.difference
    if d.defined and d.low > 0:
        return "is above"
    if d.defined and d.high < 0:
        return "is below"
    return "cannot be told apart from"


def comparison_text(m: Comparison, spec: str = ".0%") -> str:
    """``"40% (...) vs 20% (...); difference +20% (...)"``, and whether the two can be told apart."""
    d = m.difference
    if not d.defined:
        tell = "one seed a side: no interval over seeds, so the runs cannot tell them apart"
    elif d.low > 0 or d.high < 0:
        tell = "the interval of the difference excludes 0"
    else:
        tell = "the interval of the difference contains 0: these runs cannot tell them apart"
    return f"{m.a.text(spec)} vs {m.b.text(spec)}; difference {d.text('+' + spec)}: {tell}{needs(m, spec)}"


def needs(m: Comparison, spec: str = ".0%") -> str:
    """Where the comparison has fewer than :data:`MIN_SEEDS` seeds, how many a verdict would need: the
    seeds a two-sided t-test (5%, power 80%) needs to tell the measured difference from 0, given the
    seeds' measured spread (Colas et al. 2018; two groups for independent seeds, else paired)."""
    d = m.difference
    if d.n_seeds >= MIN_SEEDS:
        return ""
    a, b = np.array(m.a.per_seed), np.array(m.b.per_seed)
    two_groups = d.method.startswith("Welch")
    spread = (
        (np.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2) if min(a.size, b.size) > 1 else np.nan)
        if two_groups
        else (np.std(d.per_seed, ddof=1) if len(d.per_seed) > 1 else np.nan)
    )
    if not np.isfinite(spread) or not np.isfinite(d.estimate):
        return "; underpowered: no spread between seeds to size a power analysis on"
    n = seeds_needed(d.estimate, float(spread), groups=2 if two_groups else 1)
    size = f"a difference of {d.estimate:+{spec}}"
    if n is None:
        return f"; underpowered: more than 10,000 seeds would be needed to tell {size} from 0"
    return f"; underpowered: about {n} seeds would tell {size} from 0 (t-test, 80% power at 5%)"


def comparison_verdict(m: Comparison) -> Verdict:
    """A claim that A is higher than B: :func:`~thesis_lib.core.claims.interval_verdict` of the difference."""
    return interval_verdict(m.difference)


def comparison_intervals(m: Comparison, a: str = "A", b: str = "B") -> dict[str, Interval]:
    return {a: m.a, b: m.b, f"{a} - {b}": m.difference}


# C4 (sec. 5.2.1, Table 5.1) -------------------------------------------------------------------------

C4_TOLERANCE = (
    f"{NO_MARGIN}: Table 5.1's template (mu_v = 0.5) has a smaller share of early steps below "
    f"{ab.SLOW} m/s than mu_v = 0, and no more early time-outs (means over the early-exploration seeds); one "
    "of the two: partly"
)


def c4_verdict(m: tuple[float, float, float, float, float]) -> Verdict:
    """C4 from (slow share template, mu_v = 0, time-outs template, mu_v = 0, slow share true OU)."""
    return _relative_verdict(int(m[0] < m[1]) + int(m[2] <= m[3]), 2)


# C5 (sec. 5.2.1, eq. 5.2) ---------------------------------------------------------------------------

#: epsilon at the last episode below which the noise counts as "about 0" (REC)
EPSILON_END = 0.05
C5_TOLERANCE = (
    f"epsilon at the last episode < {EPSILON_END} (mean over seeds): a choice for the thesis's 'about 0'; "
    "partly where only the mean |a - mu(s)| fell from the first episode to the last"
)


def c5_verdict(m: tuple[float, float, float]) -> Verdict:
    """C5 from (last epsilon, mean |noise| at the first episode, at the last)."""
    if m[0] < EPSILON_END:
        return Verdict.CONFIRMED
    return Verdict.PARTLY if m[2] < m[1] else Verdict.REFUTED


# C6 (sec. 5.2.1) ------------------------------------------------------------------------------------

WA, RAW = "working agent", "raw distance"  # names of the working agent's ablations (C6b, C15b)

#: the share of its own E0 success that the 1/d agent must keep in the bigger worlds E4 (REC)
C6_KEEP = 0.5
C6_TOLERANCE = (
    "1/d succeeds more often than raw d on E4 (40 and 60 m together): the 95% interval of the difference "
    f"(paired by episode, over seeds) wholly above 0; and 1/d keeps >= {C6_KEEP:.0%} of its own E0 success "
    f"there (a choice): the t interval over seeds of E4 - {C6_KEEP:.0%} x E0 wholly above 0; one of the two: "
    "partly; underpowered on fewer than 5 seeds"
)


@dataclass(frozen=True)
class C6Measure:
    """C6 / C6b: E4 success with 1/d against raw d, and what 1/d keeps of its E0 success on E4."""

    e4: Comparison
    keep: Interval


def c6_measure(evals: dict, reciprocal: str, raw: str) -> C6Measure:
    """:class:`C6Measure` from ``evals[(name, suite)]`` (one evaluation per seed) of the agents named."""

    def e4(name: str) -> np.ndarray:  # the E4-40 and E4-60 episodes side by side, one row per seed
        return np.hstack([outcome_table(evals[(name, s)]) for s in ("E4-40", "E4-60")])

    with_d, without = e4(reciprocal), e4(raw)
    kept = with_d.mean(axis=1) - C6_KEEP * outcome_table(evals[(reciprocal, "E0")]).mean(axis=1)
    comparison = Comparison(
        crossed_interval(with_d), crossed_interval(without), difference_interval(with_d, without)
    )
    return C6Measure(comparison, seed_interval(kept, bounds=(-1.0, 1.0)))


def c6_verdict(m: C6Measure) -> Verdict:
    """C6 / C6b: both parts by :func:`~thesis_lib.core.claims.interval_verdict`."""
    return all_of(comparison_verdict(m.e4), interval_verdict(m.keep))


def c6_text(m: C6Measure) -> str:
    """C6 / C6b's measured text."""
    return (
        f"E4 success (40 and 60 m) 1/d vs raw d: {comparison_text(m.e4)}; 1/d's E4 success minus "
        f"{C6_KEEP:.0%} of its E0 success {m.keep.text('+.0%')}"
    )


def c6_intervals(m: C6Measure) -> dict[str, Interval]:
    return {**comparison_intervals(m.e4, "E4 1/d", "E4 raw d"), "E4 - half E0 (1/d)": m.keep}


# C7 (sec. 5.2.2) ------------------------------------------------------------------------------------

C7_TOLERANCE = (
    "on E0, the eq. 5.3 agent's path ratio (goal episodes only) below the no-shaping agent's (Welch-Hsu t "
    "interval of the difference of the per-seed means wholly below 0) and its clearance above it (two-way t "
    "interval over seeds x layouts of the difference, paired by episode, wholly above 0); one of the two: "
    "partly; not testable where a seed reached no goal (no path ratio); underpowered on fewer than 5 seeds"
)


@dataclass(frozen=True)
class C7Measure:
    """C7: path ratio (None where a seed reached no goal) and mean clearance on E0, eq. 5.3 against
    no shaping."""

    path: Comparison | None
    clearance: Comparison


def c7_measure(shaped: list[Evaluation], plain: list[Evaluation]) -> C7Measure:
    clearance = [np.array([e.mean_clearance for e in evals]) for evals in (shaped, plain)]
    return C7Measure(path_comparison(shaped, plain), table_comparison(*clearance, bounds=(0.0, np.inf)))


def c7_verdict(m: C7Measure) -> Verdict:
    """C7: shorter paths and more clearance under eq. 5.3, each by the interval of its difference."""
    if m.path is None:
        return Verdict.NOT_TESTABLE
    return all_of(interval_verdict(m.path.difference, direction=-1), comparison_verdict(m.clearance))


def c7_text(m: C7Measure) -> str:
    path = "no path ratio (a seed reached no goal)" if m.path is None else comparison_text(m.path, ".2f")
    return (
        f"path ratio eq. 5.3 vs no shaping {path}; mean clearance (m) {comparison_text(m.clearance, '.2f')}"
    )


# C8 (sec. 5.2.2, a consequence) ---------------------------------------------------------------------

C8_TOLERANCE = (
    "under the product -d n^2 a lower mean clearance on E0 than under the ratio -d/n^2 (Welch-Hsu t interval "
    "of the difference of the per-seed means wholly below 0) and a higher collision rate (the interval of "
    "the difference, paired by episode, wholly above 0); one of the two: partly; underpowered on fewer than "
    "5 seeds"
)


@dataclass(frozen=True)
class C8Measure:
    """C8: mean clearance and collision rate on E0 under the product reading against the ratio."""

    clearance: Comparison
    collision: Comparison


def c8_verdict(m: C8Measure) -> Verdict:
    """C8: lower clearance and more collisions under the product (both by interval)."""
    return all_of(interval_verdict(m.clearance.difference, direction=-1), comparison_verdict(m.collision))


def c8_text(m: C8Measure) -> str:
    return (
        f"mean clearance (m) product vs ratio {comparison_text(m.clearance, '.2f')}; collisions "
        f"{comparison_text(m.collision)}"
    )


# C9 (sec. 5.2.3) ------------------------------------------------------------------------------------

C9_TOLERANCE = (
    "the sensor-rule agent's minimum clearance on E0 above the contact-terminated agent's and its E1 "
    "contact rate below it (two-way t intervals over seeds x layouts of each difference, paired by "
    "episode, wholly on the claimed side of 0); one of the two: partly; underpowered on fewer than 5 seeds"
)


@dataclass(frozen=True)
class C9Measure:
    """C9: minimum clearance on E0 and contact rate on E1, the sensor rule against contact termination."""

    clearance: Comparison
    contact: Comparison


def c9_measure(evals: dict, sensor_rule: str, contact_rule: str) -> C9Measure:
    """C9 from the ablation evaluations ``evals[(name, suite)]`` of the two termination rules."""

    def table(name: str, suite: str, field: str) -> np.ndarray:
        return np.array([getattr(e, field) for e in evals[(name, suite)]], dtype=float)

    return C9Measure(
        table_comparison(
            *(table(n, "E0", "min_clearance") for n in (sensor_rule, contact_rule)), (0.0, np.inf)
        ),
        table_comparison(*(table(n, "E1", "contact") for n in (sensor_rule, contact_rule)), (0.0, 1.0)),
    )


def c9_verdict(m: C9Measure) -> Verdict:
    """C9: more clearance on E0 and fewer contacts on E1 under the sensor rule."""
    return all_of(comparison_verdict(m.clearance), interval_verdict(m.contact.difference, direction=-1))


def c9_text(m: C9Measure) -> str:
    return (
        f"minimum clearance on E0 (m) sensor rule vs contact {comparison_text(m.clearance, '.2f')}; "
        f"E1 contact rate {comparison_text(m.contact)}"
    )


# C10 (sec. 5.2.3, geometry) -------------------------------------------------------------------------

C10_TOLERANCE = (
    "an unsensed contact seen on E0 or E1 (one suffices: the rule then misses contacts), and the depth "
    "camera's share of episodes with one above the laser's (the interval of the difference, paired by "
    "episode, over seeds x layouts, wholly above 0); one of the two: partly; underpowered on fewer than 5 "
    "seeds"
)


@dataclass(frozen=True)
class C10Measure:
    """C10: how many unsensed contacts each sensor's working agent met on E0 and E1, and the share of
    episodes with one, depth camera against laser."""

    seen: dict[str, int]
    share: Comparison


def c10_measure(laser: list[np.ndarray], depth: list[np.ndarray]) -> C10Measure:
    """C10 from each sensor's per-seed 0/1 arrays of unsensed contacts over its E0 and E1 episodes."""
    tables = {"laser": np.array(laser, dtype=float), "depth": np.array(depth, dtype=float)}
    return C10Measure(
        {sensor: int(t.sum()) for sensor, t in tables.items()},
        table_comparison(tables["depth"], tables["laser"], (0.0, 1.0)),
    )


def c10_verdict(m: C10Measure) -> Verdict:
    """C10: some unsensed contact (a count: one is proof), and more with the depth camera."""
    seen = Verdict.CONFIRMED if sum(m.seen.values()) else Verdict.REFUTED
    return all_of(seen, comparison_verdict(m.share))


def c10_text(m: C10Measure) -> str:
    return (
        f"working agent, unsensed contacts on E0 and E1: laser {m.seen['laser']}, depth {m.seen['depth']}; "
        f"share of episodes with one, depth vs laser {comparison_text(m.share, '.1%')}"
    )


# C11 (sec. 5.1, the 3-D stage) ----------------------------------------------------------------------

#: the share of the E0 success that E3 must keep (REC)
C11_KEEP = 0.8
C11_TOLERANCE = (
    f"E3 success >= {C11_KEEP:.0%} of the E0 success (a choice: the thesis prints no rate): the t interval "
    f"over seeds of E3 - {C11_KEEP:.0%} x E0 (per seed, the mean of the laser and depth agents) wholly above "
    "0 confirms, wholly below refutes, a straddle is inconclusive; not testable where the E0 success is 0; "
    "underpowered on fewer than 5 seeds"
)


@dataclass(frozen=True)
class C11Measure:
    """C11: the working agents' success on E0-E3 (mean of laser and depth, over seeds) and, per seed,
    what E3 keeps of E0."""

    success: dict[str, float]
    keep: Interval


def c11_measure(success: dict[str, dict[str, np.ndarray]]) -> C11Measure:
    """C11 from ``success[sensor][suite]``, the per-seed success rates of each sensor's working agent."""
    per_seed = {
        s: np.mean([success[sensor][s] for sensor in success], axis=0) for s in ("E0", "E1", "E2", "E3")
    }
    keep = seed_interval(per_seed["E3"] - C11_KEEP * per_seed["E0"], bounds=(-1.0, 1.0))
    return C11Measure({s: float(v.mean()) for s, v in per_seed.items()}, keep)


def c11_verdict(m: C11Measure) -> Verdict:
    """C11: E3 keeps :data:`C11_KEEP` of the E0 success, by the interval over seeds."""
    return Verdict.NOT_TESTABLE if m.success["E0"] == 0 else interval_verdict(m.keep)


def c11_text(m: C11Measure) -> str:
    rates = ", ".join(f"{s} {v:.0%}" for s, v in m.success.items())
    return (
        f"working agent, success (laser and depth, mean) {rates}; E3 minus {C11_KEEP:.0%} of E0 "
        f"{m.keep.text('+.0%')}"
    )


# C12 (ch. 1, TensorRT) ------------------------------------------------------------------------------

#: ONNX parity also passes within this multiple of the float32 rounding of the torch actor itself
C12_FLOOR_MULTIPLE = 2
#: the largest change of the E0 success rate under fp16 weights and activations (REC)
C12_FP16_CHANGE = 0.05
#: the p99 latency of every engine, as a share of the control period (REC, for "far below")
C12_LATENCY_SHARE = 0.1


def _sci(x: float) -> str:
    """``1e-5``-style: one significant digit, no zero-padded exponent."""
    mantissa, exponent = f"{x:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def c12_tolerance(m: dict) -> str:
    """C12's tolerance, with the parity target and control period of the measurement ``m``."""
    return (
        f"max |torch - ONNX| < {_sci(m['parity_target'])} (a choice) or <= {C12_FLOOR_MULTIPLE} x "
        "the float32 rounding of the torch actor itself (a noise floor measured in the book); fp16 changes "
        f"the E0 success by <= {C12_FP16_CHANGE * 100:.0f} points (a choice); every engine's p99 latency <= "
        f"{C12_LATENCY_SHARE:.0%} of the {m['control_period_ms']:.0f} ms control period (a choice for "
        "'far below'); some of the three: partly"
    )


def c12_verdict(m: dict) -> Verdict:
    """C12: parity, fp16 success change and p99 latency within :func:`c12_tolerance`. All three:
    confirmed; some: partly."""
    parity = m["parity_max"] < m["parity_target"] or m["parity_max"] <= C12_FLOOR_MULTIPLE * m["noise_floor"]
    fp16 = _at_least(C12_FP16_CHANGE, abs(m["success_change_fp16"]))
    latency = _at_least(C12_LATENCY_SHARE * m["control_period_ms"], m["p99_max_ms"])
    return _relative_verdict(int(parity) + int(fp16) + int(latency), 3)


def c12_text(m: dict) -> str:
    p99 = ", ".join(f"{engine} {ms:.2f} ms" for engine, ms in m["p99_ms"].items())
    return (
        f"working agent (laser, first seed): ONNX parity {m['parity_max']:.1e} (float32 rounding of torch "
        f"itself {m['noise_floor']:.1e}); fp16 "
        f"max action change {m['fp16_max_deviation']:.1e}, E0 success {m['success_torch']:.0%} (torch) / "
        f"{m['success_onnx']:.0%} (ONNX) / {m['success_fp16']:.0%} (fp16) over {m['episodes']} episodes; "
        f"p99 {p99}"
    )


# C13, C15 (sec. 5.2.3; sec. 4.1, 5.2.4) ------------------------------------------------------------


def separated_tolerance(a: str, b: str) -> str:
    """The tolerance of a claim that setting ``a`` succeeds more often than ``b``."""
    return (
        f"E0 goal rate of {a} minus {b}: the 95% interval of the difference (two-way t over seeds x "
        "layouts, paired by episode) wholly above 0 confirms, wholly below refutes, a straddle is "
        "inconclusive; underpowered on fewer than 5 seeds"
    )


def c15_text(m: Comparison) -> str:
    """C15 / C15b's measured text from the goal rates with and without batch normalisation."""
    return f"E0 success with BN vs without: {comparison_text(m)}"


def c15b_measure(wab: ab.AblationResults) -> Comparison:
    """C15b, C15 on the working agent: E0 goal rates with batch normalisation and with the working agent's
    plain networks (:func:`outcome_comparison`)."""
    return outcome_comparison(wab.evals[("batch normalisation", "E0")], wab.evals[(WA, "E0")])


# C14 (ch. 1) ----------------------------------------------------------------------------------------

C14_TOLERANCE = (
    "DDPG's E0 success above the 5 x 3 DQN's (the interval of the difference, paired by episode, wholly "
    "above 0) and its path ratio (goals only) shorter (Welch-Hsu interval of the difference of per-seed "
    "means wholly below 0); one of the two: partly; where an agent reached no goal (no path ratio), success "
    "alone; underpowered on fewer than 5 seeds"
)


@dataclass(frozen=True)
class C14Measure:
    """C14: E0 success and path ratio of DDPG against the discrete-action DQN (``path`` None where an
    agent has no path ratio: it reached no goal)."""

    success: Comparison
    path: Comparison | None


def c14_measure(ddpg: list[Evaluation], dqn: list[Evaluation]) -> C14Measure:
    return C14Measure(outcome_comparison(ddpg, dqn), path_comparison(ddpg, dqn))


def c14_verdict(m: C14Measure) -> Verdict:
    """C14: more goals than the discrete agent, and shorter paths where both reach goals."""
    success = comparison_verdict(m.success)
    return success if m.path is None else all_of(success, interval_verdict(m.path.difference, direction=-1))


def c14_text(m: C14Measure) -> str:
    path = "no path ratio (an agent reached no goal)" if m.path is None else comparison_text(m.path, ".2f")
    return f"E0 success DDPG vs DQN {comparison_text(m.success)}; path ratio (goals) {path}"


# not run under a profile ----------------------------------------------------------------------------


def not_run_record(names: tuple[str, ...], profile: str, **kwargs) -> ClaimRecord:
    """The not-testable row of a claim whose ablations ``names`` the ``profile`` does not run; its
    tolerance says why, and what would decide the claim where they run (``kwargs["tolerance"]``)."""
    ablations = ", ".join(names)
    return ClaimRecord(
        kwargs["id"],
        kwargs["statement"],
        kwargs["source"],
        kwargs.get("thesis_value"),
        f"not testable under the {profile} profile, which does not run the ablation ({ablations}): it runs "
        f"where the profile sets all_ablations (THESIS_PROFILE=thesis); there: {kwargs['tolerance']}",
        f"not run under the {profile} profile",
        Verdict.NOT_TESTABLE,
    )


def claims(profile: str | None = None) -> list[ClaimRecord]:
    """Claims C1-C15 of thesis 001 (spec sec. 9), measured under ``profile``."""
    profile = current_profile(profile)
    thesis, table = training(profile, "thesis"), evaluations(profile)
    abl, early = ab.ablations(profile), ab.early_exploration(profile)
    discrete = navigation_discrete.discrete_runs(profile)
    thesis_laser = thesis[agent_label("thesis", "laser")]
    n_seeds, n_ablation = len(thesis_laser.seeds), len(abl.evals[("baseline", "E0")])
    counts = (parameter_counts(Actor(NetConfig()))[2], parameter_counts(Critic(NetConfig()))[2])
    finite = all(np.isfinite(c.values["critic_loss"][:, -1]).all() for c in thesis.values())

    def learned(sensor: str) -> tuple[float, float, float]:
        """C2 / C3's measure, on the thesis-literal agent with ``sensor``."""
        label = agent_label("thesis", sensor)
        c = thesis[label]
        return (
            _success(table[(label, "E0")]),
            float(c.eval_success[:, 0].mean()),
            float(c.eval_success[:, -1].mean()),
        )

    def clearance(name: str) -> np.ndarray:
        """The per-seed mean clearance on E0 of the ablation ``name``."""
        return np.array([np.mean(e.mean_clearance) for e in abl.evals[(name, "E0")]])

    def slow(rule: str) -> float:
        return _mean([r.slow_fraction for r in early[rule]])

    def timeouts(rule: str) -> float:
        return _mean([r.rate("timeout") for r in early[rule]])

    template, mu0 = "template, µ_v = 0.5 (Table 5.1)", "template, µ_v = 0"
    eps_last = float(np.mean(thesis_laser.values["epsilon"][:, -1]))
    working = {sensor: agent_label("working", sensor) for sensor in SENSORS}
    unsensed = {  # per seed, its E0 episodes then its E1 episodes
        sensor: [
            np.concatenate([e0.unsensed, e1.unsensed])
            for e0, e1 in zip(table[(label, "E0")], table[(label, "E1")])
        ]
        for sensor, label in working.items()
    }
    transfer = {
        sensor: {s: np.array([e.success for e in table[(label, s)]]) for s in ("E0", "E1", "E2", "E3")}
        for sensor, label in working.items()
    }
    c12 = navigation_deploy.c12(profile)
    wab = ab.working_ablations(profile)

    def from_working(text: str, names: tuple[str, ...]) -> str:
        """``text`` with the working agent's seeds and, for the ablations ``names`` read from the stored
        run, its name."""
        n = len(wab.evals[("working agent", "E0")])
        stored = [name for name in names if name in wab.stored]
        where = f"; {', '.join(stored)}: from the stored run {ab.STORED_WORKING}" if stored else ""
        return (
            f"{text} (working agent, {n} seeds each; on the episodes of seed {EVAL_SEED}, where the working "
            f"recipe was chosen){where}"
        )

    steps_ladder = navigation_ladder.ladder(profile)

    def if_run(names: tuple[str, ...], **kwargs) -> ClaimRecord:
        """``judge(**kwargs)`` (with ``measured`` a thunk) where the ablations ``names`` were run, by
        this build or in the stored run (which the measured text then names)."""
        if all(name in abl.curves for name in names):
            stored = [name for name in names if name in abl.stored]
            fmt = kwargs["fmt"]
            if stored:
                kwargs["fmt"] = lambda m: (
                    f"{fmt(m)}; {', '.join(stored)}: from the stored run {ab.STORED_ABLATIONS}"
                )
            return judge(**{**kwargs, "measured": kwargs["measured"]()})
        return not_run_record(names, profile, **kwargs)

    seeds_note = (
        f" ({n_ablation} seed per ablation; a single seed cannot separate the settings from chance)"
        if n_ablation == 1
        else f" ({n_ablation} seeds per ablation)"
    )

    records = [
        judge(
            id="C1",
            statement="The actor and critic of Figs 5.3-5.4 (5 x 512 laser blocks, 512 + 100 branches, "
            "BN + ReLU, concatenation, sigmoid/tanh heads) form a trainable DDPG agent; Keras-style totals "
            f"{C1_TOTALS[0]:,} / {C1_TOTALS[1]:,} under the book's reading",
            source="thesis 001 sec. 5.2.4-5.2.5",
            thesis_value=MISSING,
            measured=(counts, finite),
            predicate=c1_verdict,
            tolerance=C1_TOLERANCE,
            kind="check",
            fmt=lambda m: (
                f"full-width totals {m[0][0]:,} / {m[0][1]:,}; the book-profile runs train with "
                f"finite critic losses: {m[1]}"
            ),
        ),
        judge(
            id="C2",
            statement="DDPG with the 18-D state and the eq. 5.3 reward learns map-less navigation "
            f"in the 2-D world (criterion REC: E0 success >= {LEARNED:.0%})",
            source="thesis 001 ch. 1",
            thesis_value=MISSING,
            measured=learned("laser"),
            predicate=learned_verdict,
            tolerance=learned_tolerance("thesis-literal laser agent"),
            fmt=lambda m: (
                f"thesis-literal laser agent: E0 success {m[0]:.0%} (mean of {n_seeds} seeds); evaluation "
                f"goal rate {m[1]:.0%} at the start of training, {m[2]:.0%} at the end"
            ),
        ),
        judge(
            id="C2b",
            statement="An actor-critic trained off-policy as the ladder's last rung (TD3: DDPG with twin "
            "critics, target smoothing and delayed actor updates, plain networks, a progress reward, "
            "persistent exploration, two updates per env step) learns map-less navigation from the same "
            "18-D state, above the reactive controller (criterion REC: E0 goal rate above "
            f"{WORKING_LOW:.0%} and above the controller's on the same episodes, each by its 95% interval)",
            source="thesis 001 ch. 1; not the thesis's recipe (this book's ladder)",
            thesis_value=MISSING,
            measured=working_e0(steps_ladder),
            predicate=working_verdict,
            tolerance=C2B_TOLERANCE,
            fmt=lambda m: against_text("working agent (laser)", "", m, WORKING_LOW),
            intervals=against_intervals,
        ),
        judge(
            id="C3",
            statement="A depth-camera variant (90-degree FOV, 16 beams from the front) can be trained "
            "as well",
            source="thesis 001 sec. 5.2.1, Fig 5.2b",
            thesis_value=MISSING,
            measured=learned("depth"),
            predicate=learned_verdict,
            tolerance=learned_tolerance("depth agent"),
            fmt=lambda m: (
                f"thesis-literal depth agent: E0 success {m[0]:.0%} (laser {learned('laser')[0]:.0%}); "
                f"evaluation goal rate {m[1]:.0%} -> {m[2]:.0%}"
            ),
        ),
        judge(
            id="C3b",
            statement="The working recipe (C2b) trains a depth-camera agent too (criterion REC: the 95% "
            "interval "
            f"of its E0 goal rate above {DEPTH_GOAL:.0%})",
            source="thesis 001 sec. 5.2.1, Fig 5.2b; not the thesis's recipe (this book's ladder)",
            thesis_value=MISSING,
            measured=depth_e0(steps_ladder),
            predicate=depth_verdict,
            tolerance=C3B_TOLERANCE,
            fmt=lambda m: against_text(
                "working recipe, depth camera", " with the depth camera", m, DEPTH_GOAL
            ),
            intervals=against_intervals,
        ),
        judge(
            id="C4",
            statement="The OU mean mu_v = 0.5 keeps the agent from getting stuck with near-zero "
            "velocities early in training",
            source="thesis 001 sec. 5.2.1, Table 5.1",
            thesis_value=None,
            measured=(
                slow(template),
                slow(mu0),
                timeouts(template),
                timeouts(mu0),
                slow("true OU, µ_v = 0.5"),
            ),
            predicate=c4_verdict,
            tolerance=C4_TOLERANCE,
            kind="check",
            fmt=lambda m: (
                f"steps below 0.05: {m[0]:.1%} (Table 5.1) vs {m[1]:.1%} (mu_v = 0), true OU "
                f"{m[4]:.1%}; early time-outs {m[2]:.0%} vs {m[3]:.0%}"
            ),
        ),
        judge(
            id="C5",
            statement="Decaying epsilon (0.995 per episode) moves training from exploration to "
            f"exploitation: the noise is about 0 at the end (criterion REC: epsilon < {EPSILON_END})",
            source="thesis 001 sec. 5.2.1, eq. 5.2",
            thesis_value=None,
            measured=(
                eps_last,
                float(np.mean(thesis_laser.values["mean_abs_noise"][:, 0])),
                float(np.mean(thesis_laser.values["mean_abs_noise"][:, -1])),
            ),
            predicate=c5_verdict,
            tolerance=C5_TOLERANCE,
            fmt=lambda m: (
                f"thesis-literal laser agent: epsilon at the last episodes {m[0]:.2f}; mean |a - mu(s)| "
                f"{m[1]:.2f} -> {m[2]:.2f}"
            ),
        ),
        judge(
            id="C6",
            statement="The reciprocal distance 1/d lets a policy trained in 20 x 20 m work at the "
            "larger distances of bigger worlds (40 x 40, 60 x 60 m), better than a raw distance input",
            source="thesis 001 sec. 5.2.1",
            thesis_value=None,
            measured=c6_measure(abl.evals, "baseline", "raw distance"),
            predicate=c6_verdict,
            tolerance=C6_TOLERANCE,
            fmt=lambda m: c6_text(m) + seeds_note,
            intervals=c6_intervals,
        ),
        judge(
            id="C6b",
            statement="C6 on the working agent (C2b), which reaches the goal: with 1/d it works in the "
            "bigger worlds E4 better than with a raw distance input",
            source="thesis 001 sec. 5.2.1; this book, ch. 1",
            thesis_value=None,
            measured=c6_measure(wab.evals, WA, RAW),
            predicate=c6_verdict,
            tolerance=C6_TOLERANCE,
            intervals=c6_intervals,
            fmt=lambda m: from_working(c6_text(m), (RAW,)),
        ),
        if_run(
            ("no shaping",),
            id="C7",
            statement="The eq. 5.3 reward encourages short paths and clearance from "
            "obstacles, compared with the terminal rewards alone (and a step cost)",
            source="thesis 001 sec. 5.2.2",
            thesis_value=None,
            measured=lambda: c7_measure(abl.evals[("baseline", "E0")], abl.evals[("no shaping", "E0")]),
            predicate=c7_verdict,
            tolerance=C7_TOLERANCE,
            fmt=lambda m: c7_text(m) + seeds_note,
            intervals=lambda m: {
                **(
                    comparison_intervals(m.path, "path ratio eq. 5.3", "path ratio no shaping")
                    if m.path
                    else {}
                ),
                **comparison_intervals(m.clearance, "clearance eq. 5.3", "clearance no shaping"),
            },
        ),
        judge(
            id="C8",
            statement="Under the product reading -d n^2 the agent is rewarded for hugging obstacles: "
            "lower clearance and more collisions than under the ratio -d/n^2",
            source="thesis 001 sec. 5.2.2 (consequence)",
            thesis_value=None,
            measured=C8Measure(
                seed_comparison(
                    *(clearance(n) for n in ("product reward", "baseline")), bounds=(0.0, np.inf)
                ),
                outcome_comparison(
                    abl.evals[("product reward", "E0")], abl.evals[("baseline", "E0")], "collision"
                ),
            ),
            predicate=c8_verdict,
            tolerance=C8_TOLERANCE,
            fmt=lambda m: c8_text(m) + seeds_note,
            intervals=lambda m: {
                **comparison_intervals(m.clearance, "clearance product", "clearance ratio"),
                **comparison_intervals(m.collision, "collisions product", "collisions ratio"),
            },
        ),
        if_run(
            ("contact termination",),
            id="C9",
            statement="Ending episodes by the 1 m sensor rule makes the "
            "learned behaviour safer than ending them on physical contact",
            source="thesis 001 sec. 5.2.3",
            thesis_value=None,
            measured=lambda: c9_measure(abl.evals, "baseline", "contact termination"),
            predicate=c9_verdict,
            tolerance=C9_TOLERANCE,
            fmt=lambda m: c9_text(m) + seeds_note,
            intervals=lambda m: {
                **comparison_intervals(m.clearance, "min clearance sensor rule", "min clearance contact"),
                **comparison_intervals(m.contact, "E1 contacts sensor rule", "E1 contacts contact"),
            },
        ),
        judge(
            id="C10",
            statement="The sensor rule still misses some real contacts (180-degree FOV, corners "
            "beyond 1 m); the depth camera (90 degrees) misses more",
            source="thesis 001 sec. 5.2.3 (geometry)",
            thesis_value=None,
            measured=c10_measure(unsensed["laser"], unsensed["depth"]),
            predicate=c10_verdict,
            tolerance=C10_TOLERANCE,
            fmt=c10_text,
            intervals=lambda m: comparison_intervals(m.share, "unsensed depth", "unsensed laser"),
        ),
        judge(
            id="C11",
            statement="A policy trained only in 2-D transfers without retraining to more precise "
            f"dynamics and sensing (E1-E3 against E0; criterion REC: E3 keeps >= {C11_KEEP:.0%} of the E0 "
            "success)",
            source="thesis 001 sec. 5.1 (3-D stage)",
            thesis_value=MISSING,
            measured=c11_measure(transfer),
            predicate=c11_verdict,
            tolerance=C11_TOLERANCE,
            fmt=c11_text,
            intervals=lambda m: {f"E3 - {C11_KEEP:.0%} of E0": m.keep},
        ),
        judge(
            id="C12",
            statement="The trained network can be deployed with an optimised runtime: ONNX parity "
            f"< {_sci(c12['parity_target'])} (or at float32 rounding), fp16 weights change E0 success by "
            f"<= {C12_FP16_CHANGE * 100:.0f} points, p99 latency far below the "
            f"{c12['control_period_ms']:.0f} ms control period",
            source="thesis 001 ch. 1 (TensorRT)",
            thesis_value=None,
            measured=c12,
            predicate=c12_verdict,
            tolerance=c12_tolerance(c12),
            fmt=c12_text,
        ),
        if_run(
            ("fixed layout",),
            id="C13",
            statement="Re-drawing start, target and obstacles at random gives "
            "better learning and generalisation than one fixed layout",
            source="thesis 001 sec. 5.2.3",
            thesis_value=None,
            measured=lambda: outcome_comparison(
                abl.evals[("baseline", "E0")], abl.evals[("fixed layout", "E0")]
            ),
            predicate=comparison_verdict,
            tolerance=separated_tolerance("random layouts", "one fixed layout"),
            fmt=lambda m: (
                f"success on unseen E0 layouts, random layouts vs one fixed layout: {comparison_text(m)}"
            ),
            intervals=lambda m: comparison_intervals(m, "random layouts", "fixed layout"),
        ),
        judge(
            id="C14",
            statement="Continuous control was preferred over discrete actions so as not to restrict "
            "the robot's movements: DDPG against a DQN over a 5 x 3 action grid, same world, steps and seed",
            source="thesis 001 ch. 1",
            thesis_value=None,
            measured=c14_measure(abl.evals[("baseline", "E0")], [r.e0 for r in discrete]),
            predicate=c14_verdict,
            tolerance=C14_TOLERANCE,
            fmt=lambda m: c14_text(m) + seeds_note,
            intervals=lambda m: comparison_intervals(m.success, "DDPG success", "DQN success"),
        ),
        if_run(
            ("no normalisation",),
            id="C15",
            statement="Batch normalisation helps (the thesis's design choice)",
            source="thesis 001 sec. 4.1, 5.2.4",
            thesis_value=None,
            measured=lambda: outcome_comparison(
                abl.evals[("baseline", "E0")], abl.evals[("no normalisation", "E0")]
            ),
            predicate=comparison_verdict,
            tolerance=separated_tolerance("batch normalisation", "no normalisation"),
            fmt=c15_text,
            intervals=lambda m: comparison_intervals(m, "batch normalisation", "no normalisation"),
        ),
        judge(
            id="C15b",
            statement="C15 on the working agent (C2b): its plain networks do better with batch normalisation "
            "after each hidden layer",
            source="thesis 001 sec. 4.1, 5.2.4; this book, ch. 1",
            thesis_value=None,
            measured=c15b_measure(wab),
            predicate=comparison_verdict,
            tolerance=separated_tolerance("batch normalisation", "the working agent's plain networks"),
            intervals=lambda m: comparison_intervals(m, "batch normalisation", "plain networks"),
            fmt=lambda m: from_working(c15_text(m), ("batch normalisation",)),
        ),
    ]
    return records
