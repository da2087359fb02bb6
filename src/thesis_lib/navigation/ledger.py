"""Part II's claims ledger (C1-C15, spec sec. 9), judged from the runs of every experiment module of
the Part, and :func:`precompute`, which starts every run of the Part, two processes at a time.
"""

from __future__ import annotations

import numpy as np

from thesis_lib.core.claims import ClaimRecord, Verdict, judge
from thesis_lib.core.profiles import current_profile
from thesis_lib.core.runner import warm_cache
from thesis_lib.core.stats import rate_interval, wilson_interval
from thesis_lib.navigation import ablation as ab
from thesis_lib.navigation import deployment as navigation_deploy
from thesis_lib.navigation import discrete as navigation_discrete
from thesis_lib.navigation import ladder as navigation_ladder
from thesis_lib.navigation.ddpg import Actor, Critic, NetConfig, parameter_counts
from thesis_lib.navigation.experiments import (
    BASE_SEED,
    SENSORS,
    Evaluation,
    agent_calls,
    agent_label,
    evaluate_run,
    evaluation_jobs,
    evaluations,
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
    "spec's count, the thesis's table being missing), and every thesis-literal run's last critic loss must "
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


# C2b (ch. 1, this book's ladder) --------------------------------------------------------------------

#: issue 19's target for the working agent: pooled E0 goal rate, and the lower end of its 95% interval
WORKING_GOAL, WORKING_LOW = 0.8, 0.7
C2B_TOLERANCE = (
    f"pooled E0 goal rate >= {WORKING_GOAL:.0%} with the 95% Wilson lower bound >= {WORKING_LOW:.0%}: a "
    f"choice (issue 19's target); partly where the pooled rate reaches C2's {LEARNED:.0%}"
)


def pooled_e0(ladder, name: str, controller) -> tuple:
    """(goal rate, Wilson low, high, seeds, episodes, collision rate, controller goal rate) of the
    ladder's agent ``name`` on E0, pooled over its seeds, beside ``controller``'s evaluation."""
    goal, n = ladder.pooled(name, "goal")
    low, high = wilson_interval(goal, n)
    collision, _ = ladder.pooled(name, "collision")
    return goal, low, high, len(ladder.evals[name]), n, collision, controller.success


def pooled_text(head: str, controller: str, m: tuple) -> str:
    """C2b / C3b's measured text from :func:`pooled_e0`'s tuple ``m``: ``head`` names the agent and opens
    the bracket of its seeds, ``controller`` says which sensor the controller reads."""
    return (
        f"{head}{m[3]} seeds, pooled over {m[4]} episodes): E0 goal {m[0]:.0%} (95% {m[1]:.0%} to "
        f"{m[2]:.0%}), collision {m[5]:.0%}; the reactive controller{controller} on the same episodes "
        f"{m[6]:.0%}"
    )


def working_e0(ladder) -> tuple:
    """:func:`pooled_e0` of the ladder's last rung (the working agent, laser)."""
    return pooled_e0(ladder, ladder.rungs[-1], ladder.controller)


def working_verdict(m: tuple) -> Verdict:
    """C2b: confirmed at issue 19's target (rate and lower bound); partly where the pooled rate reaches
    the ledger's "learned" criterion; else refuted within the budget."""
    if _at_least(m[0], WORKING_GOAL) and _at_least(m[1], WORKING_LOW):
        return Verdict.CONFIRMED
    return Verdict.PARTLY if _at_least(m[0], LEARNED) else Verdict.REFUTED


#: C3b: issue 19's target for the working recipe with the depth camera (a choice)
DEPTH_GOAL = 0.6
C3B_TOLERANCE = (
    f"pooled E0 goal rate >= {DEPTH_GOAL:.0%} (depth camera): a choice (issue 19's target); partly where "
    f"the pooled rate reaches C2's {LEARNED:.0%}"
)


def depth_e0(ladder) -> tuple:
    """:func:`pooled_e0` of the working recipe with the depth camera
    (:data:`thesis_lib.navigation.ladder.DEPTH`), beside the controller reading the same camera."""
    return pooled_e0(ladder, navigation_ladder.DEPTH, ladder.depth_controller)


def depth_verdict(m: tuple) -> Verdict:
    """C3b: confirmed at issue 19's depth target; partly where the pooled rate reaches the ledger's
    "learned" criterion; else refuted within the budget."""
    if _at_least(m[0], DEPTH_GOAL):
        return Verdict.CONFIRMED
    return Verdict.PARTLY if _at_least(m[0], LEARNED) else Verdict.REFUTED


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
    f"{NO_MARGIN}: 1/d succeeds more often than raw d on E4 (mean of 40 and 60 m); and 1/d keeps >= "
    f"{C6_KEEP:.0%} of its own E0 success there (a choice; an E0 success of 0 fails it); one of the two: "
    "partly"
)


def c6_verdict(m: tuple[float, float, float]) -> Verdict:
    """C6 from (E4 success with 1/d, with raw d, E0 success with 1/d)."""
    kept = m[2] > 0 and _at_least(m[0], C6_KEEP * m[2])
    return _relative_verdict(int(m[0] > m[1]) + int(kept), 2)


def c6_text(m: tuple[float, float, float]) -> str:
    """C6 / C6b's measured text from (E4 success with 1/d, with raw d, E0 success with 1/d)."""
    return f"E4 success (mean of 40 and 60 m) 1/d {m[0]:.0%} vs raw d {m[1]:.0%}; 1/d on E0 {m[2]:.0%}"


def c6b_measure(wab: ab.AblationResults) -> tuple[float, float, float]:
    """C6b, C6 on the working agent, from its ablations (:func:`~.ablation.working_ablations`): E4
    success with 1/d (mean of 40 and 60 m), with raw d, and E0 success with 1/d; means over seeds."""
    e4 = [_mean([_success(wab.evals[(name, s)]) for s in ("E4-40", "E4-60")]) for name in (WA, RAW)]
    return e4[0], e4[1], _success(wab.evals[(WA, "E0")])


# C7 (sec. 5.2.2) ------------------------------------------------------------------------------------

C7_TOLERANCE = (
    f"{NO_MARGIN}: the eq. 5.3 agent's path ratio (goals only) no longer and its mean clearance no smaller "
    "than the no-shaping agent's; one of the two: partly; not testable where either agent reached no goal "
    "(no path ratio)"
)


def c7_verdict(m: tuple[float, float, float, float]) -> Verdict:
    """C7 from (path ratio, clearance) of the eq. 5.3 agent, then of the no-shaping agent."""
    if not (np.isfinite(m[0]) and np.isfinite(m[2])):
        return Verdict.NOT_TESTABLE
    return _relative_verdict(int(m[0] <= m[2]) + int(m[1] >= m[3]), 2)


# C8 (sec. 5.2.2, a consequence) ---------------------------------------------------------------------

C8_TOLERANCE = (
    f"{NO_MARGIN}: under the product -d n^2 a lower mean clearance and a higher collision rate on E0 than "
    "under the ratio -d/n^2; one of the two: partly"
)


def c8_verdict(m: tuple[float, float, float, float]) -> Verdict:
    """C8 from (clearance product, ratio, collisions product, ratio)."""
    return _relative_verdict(int(m[0] < m[1]) + int(m[2] > m[3]), 2)


# C9 (sec. 5.2.3) ------------------------------------------------------------------------------------

C9_TOLERANCE = (
    f"{NO_MARGIN}: the sensor-rule agent has a higher median minimum clearance on E0 and a lower E1 "
    "contact rate than the contact-terminated agent; one of the two: partly"
)


def c9_verdict(m: tuple[float, float, float, float]) -> Verdict:
    """C9 from (median minimum clearance sensor rule, contact rule, E1 contacts sensor rule, contact)."""
    return _relative_verdict(int(m[0] > m[1]) + int(m[2] < m[3]), 2)


# C10 (sec. 5.2.3, geometry) -------------------------------------------------------------------------

C10_TOLERANCE = (
    f"{NO_MARGIN}: an unsensed-contact rate above 0 on E0 and E1 with either sensor, and a higher one for "
    "the depth camera than the laser; one of the two: partly"
)


def c10_verdict(m: tuple[float, float]) -> Verdict:
    """C10 from the (laser, depth) shares of episodes with an unsensed contact."""
    return _relative_verdict(int(max(m) > 0) + int(m[1] > m[0]), 2)


# C11 (sec. 5.1, the 3-D stage) ----------------------------------------------------------------------

#: the share of the E0 success that E3 must keep: confirmed, partly (REC)
C11_KEEP, C11_PARTLY = 0.8, 0.5
C11_TOLERANCE = (
    f"E3 success >= {C11_KEEP:.0%} of the E0 success (laser and depth, mean): a choice, the thesis prints "
    f"no rate; partly at >= {C11_PARTLY:.0%}; not testable where the E0 success is 0"
)


def c11_verdict(m: tuple[float, float, float, float]) -> Verdict:
    """C11 from the (E0, E1, E2, E3) success rates; only E0 and E3 decide."""
    if m[0] == 0:
        return Verdict.NOT_TESTABLE
    if _at_least(m[3], C11_KEEP * m[0]):
        return Verdict.CONFIRMED
    return Verdict.PARTLY if _at_least(m[3], C11_PARTLY * m[0]) else Verdict.REFUTED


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
        f"max |torch - ONNX| < {_sci(m['parity_target'])} (the spec's target) or <= {C12_FLOOR_MULTIPLE} x "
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
        f"E0 goal rates of {a} and {b} decided only by disjoint 95% intervals (Wilson over the episodes of "
        "one seed, bootstrap over several: the noise floor of these runs); overlapping intervals: not "
        "testable"
    )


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
    tell = (
        "overlap, so these runs cannot tell the settings apart"
        if separated_verdict(m) is Verdict.NOT_TESTABLE
        else "are disjoint"
    )
    return f"{rates}; the 95% intervals {tell}"


def c15_text(m: tuple[tuple[float, float, float], tuple[float, float, float]]) -> str:
    """C15 / C15b's measured text from the goal rates and intervals with and without batch normalisation."""
    return f"E0 success with BN vs without: {separated_text(m)}"


def c15b_measure(wab: ab.AblationResults) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """C15b, C15 on the working agent: the E0 goal rates and 95% intervals (:func:`success_interval`)
    with batch normalisation and with the working agent's plain networks."""
    return success_interval(wab.evals[("batch normalisation", "E0")]), success_interval(wab.evals[(WA, "E0")])


# C14 (ch. 1) ----------------------------------------------------------------------------------------

C14_TOLERANCE = (
    f"{NO_MARGIN}: DDPG's E0 success >= the 5 x 3 DQN's, and its path ratio (goals only) no longer; one of "
    "the two: partly; where an agent has no path ratio (no goal), success alone: more goals confirm, "
    "fewer or as many refute, no goal for either: not testable"
)


def c14_verdict(m: tuple[float, float, float, float]) -> Verdict:
    """C14 from (DDPG success, DQN success, DDPG path ratio, DQN path ratio): continuous control is
    borne out by as many goals as the discrete agent, and by paths no longer than its where both
    reach goals (a path ratio of an agent with no goal does not count)."""
    success = int(m[0] >= m[1])
    if not (np.isfinite(m[2]) and np.isfinite(m[3])):
        return (
            Verdict.NOT_TESTABLE
            if m[0] == m[1] == 0
            else Verdict.CONFIRMED
            if m[0] > m[1]
            else Verdict.REFUTED
        )
    return _relative_verdict(success + int(m[2] <= m[3]), 2)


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

    def e0(name: str, stat) -> float:
        return _mean([stat(e) for e in abl.evals[(name, "E0")]])

    def slow(rule: str) -> float:
        return _mean([r.slow_fraction for r in early[rule]])

    def timeouts(rule: str) -> float:
        return _mean([r.rate("timeout") for r in early[rule]])

    template, mu0 = "template, µ_v = 0.5 (Table 5.1)", "template, µ_v = 0"
    eps_last = float(np.mean(thesis_laser.values["epsilon"][:, -1]))
    e4 = {
        name: _mean([_success(abl.evals[(name, s)]) for s in ("E4-40", "E4-60")])
        for name in ("baseline", "raw distance")
    }
    working = {sensor: agent_label("working", sensor) for sensor in SENSORS}
    unsensed = {
        sensor: _mean([e.unsensed.mean() for s in ("E0", "E1") for e in table[(label, s)]])
        for sensor, label in working.items()
    }
    transfer = {
        s: _mean([_success(table[(label, s)]) for label in working.values()])
        for s in ("E0", "E1", "E2", "E3")
    }
    c12 = navigation_deploy.c12(profile)
    wab = ab.working_ablations(profile)

    def from_working(text: str, names: tuple[str, ...]) -> str:
        """``text`` with the working agent's seeds and, for the ablations ``names`` read from the stored
        run, its name."""
        n = len(wab.evals[("working agent", "E0")])
        stored = [name for name in names if name in wab.stored]
        where = f"; {', '.join(stored)}: from the stored run {ab.STORED_WORKING}" if stored else ""
        return f"{text} (working agent, {n} seeds each){where}"

    steps_ladder = navigation_ladder.ladder(profile)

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
            f"{C1_TOTALS[0]:,} / {C1_TOTALS[1]:,} under the spec's reading",
            source="thesis 001 sec. 5.2.4-5.2.5",
            thesis_value=MISSING,
            measured=(counts, finite),
            predicate=c1_verdict,
            tolerance=C1_TOLERANCE,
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
            statement="DDPG's actor-critic, with the ladder's changes to the thesis's recipe (plain "
            "networks, a progress reward, persistent exploration, TD3's learner settings and fixes, two "
            "updates per env step), learns "
            "map-less navigation from the same 18-D state (criterion REC, issue 19: E0 goal rate >= "
            f"{WORKING_GOAL:.0%} pooled over the seeds, 95% lower bound >= {WORKING_LOW:.0%})",
            source="thesis 001 ch. 1; not the thesis's recipe (this book's ladder)",
            thesis_value=MISSING,
            measured=working_e0(steps_ladder),
            predicate=working_verdict,
            tolerance=C2B_TOLERANCE,
            fmt=lambda m: pooled_text("working agent (laser, ", "", m),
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
            statement="The working recipe (C2b) trains a depth-camera agent too (criterion REC, issue 19: E0 "
            f"goal rate >= {DEPTH_GOAL:.0%} pooled over the seeds)",
            source="thesis 001 sec. 5.2.1, Fig 5.2b; not the thesis's recipe (this book's ladder)",
            thesis_value=MISSING,
            measured=depth_e0(steps_ladder),
            predicate=depth_verdict,
            tolerance=C3B_TOLERANCE,
            fmt=lambda m: pooled_text("working recipe, depth camera (", " with the depth camera", m),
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
            measured=(e4["baseline"], e4["raw distance"], e0("baseline", lambda e: e.success)),
            predicate=c6_verdict,
            tolerance=C6_TOLERANCE,
            fmt=lambda m: c6_text(m) + seeds_note,
        ),
        judge(
            id="C6b",
            statement="C6 on the working agent (C2b), which reaches the goal: with 1/d it works in the "
            "bigger worlds E4 better than with a raw distance input",
            source="thesis 001 sec. 5.2.1; this book, ch. 1",
            thesis_value=None,
            measured=c6b_measure(wab),
            predicate=c6_verdict,
            tolerance=C6_TOLERANCE,
            fmt=lambda m: from_working(c6_text(m), (RAW,)),
        ),
        if_run(
            ("no shaping",),
            id="C7",
            statement="The eq. 5.3 reward encourages short paths and clearance from "
            "obstacles, compared with the terminal rewards alone (and a step cost)",
            source="thesis 001 sec. 5.2.2",
            thesis_value=None,
            measured=lambda: tuple(
                e0(n, stat)
                for n in ("baseline", "no shaping")
                for stat in (lambda e: e.mean_path_ratio, lambda e: np.mean(e.mean_clearance))
            ),
            predicate=c7_verdict,
            tolerance=C7_TOLERANCE,
            fmt=lambda m: (
                f"path ratio {m[0]:.2f} vs {m[2]:.2f} (no shaping); mean clearance {m[1]:.2f} m vs "
                f"{m[3]:.2f} m" + seeds_note
            ),
        ),
        judge(
            id="C8",
            statement="Under the product reading -d n^2 the agent is rewarded for hugging obstacles: "
            "lower clearance and more collisions than under the ratio -d/n^2",
            source="thesis 001 sec. 5.2.2 (consequence)",
            thesis_value=None,
            measured=(
                e0("product reward", lambda e: np.mean(e.mean_clearance)),
                e0("baseline", lambda e: np.mean(e.mean_clearance)),
                e0("product reward", lambda e: e.rate("collision")),
                e0("baseline", lambda e: e.rate("collision")),
            ),
            predicate=c8_verdict,
            tolerance=C8_TOLERANCE,
            fmt=lambda m: (
                f"mean clearance {m[0]:.2f} m (product) vs {m[1]:.2f} m (ratio); collisions "
                f"{m[2]:.0%} vs {m[3]:.0%}" + seeds_note
            ),
        ),
        if_run(
            ("contact termination",),
            id="C9",
            statement="Ending episodes by the 1 m sensor rule makes the "
            "learned behaviour safer than ending them on physical contact",
            source="thesis 001 sec. 5.2.3",
            thesis_value=None,
            measured=lambda: (
                min_clear("baseline"),
                min_clear("contact termination"),
                contact_e1("baseline"),
                contact_e1("contact termination"),
            ),
            predicate=c9_verdict,
            tolerance=C9_TOLERANCE,
            fmt=lambda m: (
                f"median minimum clearance on E0 {m[0]:.2f} m (sensor rule) vs {m[1]:.2f} m "
                f"(contact); E1 contact rate {m[2]:.0%} vs {m[3]:.0%}" + seeds_note
            ),
        ),
        judge(
            id="C10",
            statement="The sensor rule still misses some real contacts (180-degree FOV, corners "
            "beyond 1 m); the depth camera (90 degrees) misses more",
            source="thesis 001 sec. 5.2.3 (geometry)",
            thesis_value=None,
            measured=(unsensed["laser"], unsensed["depth"]),
            predicate=c10_verdict,
            tolerance=C10_TOLERANCE,
            fmt=lambda m: (
                f"working agent, episodes with an unsensed contact on E0 and E1: laser {m[0]:.1%}, depth "
                f"{m[1]:.1%}"
            ),
        ),
        judge(
            id="C11",
            statement="A policy trained only in 2-D transfers without retraining to more precise "
            f"dynamics and sensing (E1-E3 against E0; criterion REC: E3 keeps >= {C11_KEEP:.0%} of the E0 "
            "success)",
            source="thesis 001 sec. 5.1 (3-D stage)",
            thesis_value=MISSING,
            measured=tuple(transfer[s] for s in ("E0", "E1", "E2", "E3")),
            predicate=c11_verdict,
            tolerance=C11_TOLERANCE,
            fmt=lambda m: (
                f"working agent, success (laser and depth, mean) E0 {m[0]:.0%}, E1 {m[1]:.0%}, "
                f"E2 {m[2]:.0%}, E3 {m[3]:.0%}"
            ),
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
            measured=lambda: (
                success_interval(abl.evals[("baseline", "E0")]),
                success_interval(abl.evals[("fixed layout", "E0")]),
            ),
            predicate=separated_verdict,
            tolerance=separated_tolerance("random layouts", "one fixed layout"),
            fmt=lambda m: (
                f"success on unseen E0 layouts, random layouts vs one fixed layout: {separated_text(m)}"
            ),
        ),
        judge(
            id="C14",
            statement="Continuous control was preferred over discrete actions so as not to restrict "
            "the robot's movements: DDPG against a DQN over a 5 x 3 action grid, same world, steps and seed",
            source="thesis 001 ch. 1",
            thesis_value=None,
            measured=(
                e0("baseline", lambda e: e.success),
                _mean([r.e0.success for r in discrete]),
                e0("baseline", lambda e: e.mean_path_ratio),
                _mean([r.e0.mean_path_ratio for r in discrete]),
            ),
            predicate=c14_verdict,
            tolerance=C14_TOLERANCE,
            fmt=lambda m: (
                f"E0 success DDPG {m[0]:.0%} vs DQN {m[1]:.0%}; path ratio (goals) {m[2]:.2f} vs "
                f"{m[3]:.2f}" + seeds_note
            ),
        ),
        if_run(
            ("no normalisation",),
            id="C15",
            statement="Batch normalisation helps (the thesis's design choice)",
            source="thesis 001 sec. 4.1, 5.2.4",
            thesis_value=None,
            measured=lambda: (
                success_interval(abl.evals[("baseline", "E0")]),
                success_interval(abl.evals[("no normalisation", "E0")]),
            ),
            predicate=separated_verdict,
            tolerance=separated_tolerance("batch normalisation", "no normalisation"),
            fmt=c15_text,
        ),
        judge(
            id="C15b",
            statement="C15 on the working agent (C2b): its plain networks do better with batch normalisation "
            "after each hidden layer",
            source="thesis 001 sec. 4.1, 5.2.4; this book, ch. 1",
            thesis_value=None,
            measured=c15b_measure(wab),
            predicate=separated_verdict,
            tolerance=separated_tolerance("batch normalisation", "the working agent's plain networks"),
            fmt=lambda m: from_working(c15_text(m), ("batch normalisation",)),
        ),
    ]
    return records
