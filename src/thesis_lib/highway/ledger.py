"""Part III's claims ledger (C1-C16, spec sec. 7), judged from the runs of every experiment module
of the Part, and :func:`precompute`, which starts every experiment of the Part, two processes at a time.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy import stats as scipy_stats

from thesis_lib.background import ledger as background_ledger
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
from thesis_lib.core.stats import Interval, power_text, seed_interval, welch_interval
from thesis_lib.highway import clones as highway_clones
from thesis_lib.highway import cross_check as highway_env_check
from thesis_lib.highway import scale as highway_scale
from thesis_lib.highway.experiments import (
    BASE_SEED,
    TREE_FAMILIES,
    baselines,
    baselines_run,
    batch_r_seed_jobs,
    data_efficiency,
    dqn_experiment,
    dqn_jobs,
    dqn_run,
    encoding_jobs,
    fqi_experiment,
    fqi_experiment_run,
    fqi_final_run,
    fqi_seed_run,
    fvi_check,
    protocol,
    reward_identity,
    reward_identity_run,
    sb3_config,
    sb3_run,
    size_jobs,
    small_protocol,
    tree_families,
    tree_family_run,
    tree_jobs,
)
from thesis_lib.highway.fqi import BOUND_TOLERANCE
from thesis_lib.highway.trees import CONVERGENT


def precompute(profile: str | None = None) -> int:
    """Run this Part's independent experiments side by side (one process per core) and cache them.

    The pages of the Part then only read results. Longest first: the FQI experiment (two batches, every
    iterate evaluated), then DQN, the highway-env cross-check, stable-baselines3, and the smaller runs.
    Returns how many were computed (0 when all were cached).
    """
    calls = [
        (fqi_experiment_run, protocol(profile), BASE_SEED),
        *((dqn_run, config, seed) for config, seed in dqn_jobs(profile)),
        *((fqi_seed_run, config, seed) for config, seed in batch_r_seed_jobs(profile)),
        *((highway_env_check.cross_check_run, job, seed) for job, seed in highway_env_check.jobs(profile)),
        (sb3_run, sb3_config(profile), BASE_SEED),
        *((fqi_final_run, config, seed) for config, seed in size_jobs(profile)),
        *((tree_family_run, config, seed) for config, seed in [*tree_jobs(profile), *encoding_jobs(profile)]),
        (reward_identity_run, small_protocol(profile), BASE_SEED + 3),
        (baselines_run, protocol(profile), BASE_SEED),
        (highway_clones.clones_run, highway_clones.clones_config(profile), BASE_SEED),
    ]
    return warm_cache(calls, desc="Part III experiments")


# --- the predicates, each with its thresholds and where they come from ------------------------------

#: C1 (REC, a choice): "a good policy" beats do-nothing by this many mph
C1_MARGIN_MPH = 5.0
#: C3 (REC, a choice): "nearly random" is within this many mph of the random policy
C3_WITHIN_MPH = 3.0
#: C5: the conventional significance level of the KS test (a choice)
C5_ALPHA = 0.01
#: C7: a sup-norm change may exceed gamma times the previous one by this float64 slack (a choice)
C7_NOISE = 1e-9
#: C8: a ratio above gamma by more than float64 noise (measured: iterates agree to 1e-12) fails; the
#: counterexample "diverges" past |w| = 100 from w = 1 and the averager "converges" below 1e-3 (choices)
C8_NOISE, C8_DIVERGED, C8_CONVERGED = 1e-9, 100.0, 1e-3
#: C12: float64 noise floors of a row sum (1e-9) and of a prediction in mph (1e-6), both measured
C12_SUM, C12_PREDICTION = 1e-9, 1e-6
#: C14: DeepTraffic's published medians (EXT) and the spec's tolerance (sec. 3.4, "51.6 ± 1.5 mph")
C14_NOOP, C14_DECELERATE, C14_WITHIN = 51.57, 44.46, 1.5
#: C15: the README's "about 66-67 mph" read as 63-70 (a choice) and its ceiling (EXT)
C15_BAND, C15_CEILING = (63.0, 70.0), 76.5
#: C16: rewards equal to float64 noise
C16_GAP = 1e-9


def seed_gap(learned, reference) -> Interval:
    """``learned`` (one value per training seed) minus ``reference`` (one value, or one per seed: paired),
    with the t interval over seeds of the mean gap."""
    return seed_interval(np.asarray(learned, dtype=float) - np.asarray(reference, dtype=float))


def c1_verdict(m: tuple[Interval, Interval]) -> Verdict:
    """(FQI minus do-nothing, FQI minus random), per seed: above do-nothing by ``C1_MARGIN_MPH`` and above
    random, each by the interval over seeds."""
    return all_of(interval_verdict(m[0], size=C1_MARGIN_MPH), interval_verdict(m[1]))


def c2_verdict(m: list[tuple[int, int, Interval]]) -> Verdict:
    """[(FQI transitions, DQN steps, interval of FQI minus DQN over seeds)]: every size by the interval."""
    return all_of(*(interval_verdict(d) for _, _, d in m))


def c3_verdict(m: tuple[float, float, float]) -> bool | Verdict:
    """(DQN's early behaviour, random, untrained greedy) mph: within ``C3_WITHIN_MPH`` of random; not
    testable when DQN finished no episode (NaN: a budget too small for one, as under ``smoke``)."""
    if np.isnan(m[0]):
        return Verdict.NOT_TESTABLE
    return abs(m[0] - m[1]) <= C3_WITHIN_MPH


def c4_verdict(m: tuple[Interval, Interval]) -> Verdict:
    """(E minus R at the best iterate, at the last), paired by seed: E above R at both by the interval
    over seeds; partly at one."""
    return all_of(interval_verdict(m[0]), interval_verdict(m[1]))


def c5_verdict(m: tuple[float, float, float]) -> bool:
    """(mean reward E, mean reward R, KS p-value): E higher and p below ``C5_ALPHA``."""
    return m[0] > m[1] and m[2] < C5_ALPHA


def c6_verdict(m: tuple[bool, float, float, bool]) -> bool:
    """(extra-trees iterates within the bound, largest Q, the bound, every family within)."""
    return bool(m[0] and m[3])


def c7_verdict(m: tuple[dict[str, bool], Interval]) -> Verdict:
    """({tree family: geometric}, extra-trees minus totally randomized mph over seeds): every fixed-kernel
    family (``CONVERGENT``) converges geometrically, and extra-trees do at least as well: refuted where
    the interval of the difference lies wholly below 0, else decided by it."""
    if not all(ok for family, ok in m[0].items() if CONVERGENT[family]):
        return Verdict.REFUTED
    gap = interval_verdict(m[1])
    return Verdict.PARTLY if gap is Verdict.REFUTED else all_of(Verdict.CONFIRMED, gap)


def c7_geometric(sup_diff: np.ndarray, gamma: float) -> bool:
    """Whether FQI's sup-norm changes ``||Q_t - Q_{t-1}||`` shrink at rate ``gamma`` (up to ``C7_NOISE``)."""
    sup_diff = np.asarray(sup_diff, dtype=float)
    return bool(np.all(sup_diff[1:] <= gamma * sup_diff[:-1] + C7_NOISE))


def c8_verdict(m: tuple[float, float, float, float]) -> bool:
    """(worst averager gap ratio, least-squares |w|, averager |V|, gamma)."""
    return m[0] <= m[3] + C8_NOISE and m[1] > C8_DIVERGED and m[2] < C8_CONVERGED


def c12_verdict(m: tuple[float, float]) -> bool:
    """(max |row sum - 1|, max |K y - prediction|) within float64 noise."""
    return m[0] <= C12_SUM and m[1] <= C12_PREDICTION


def c14_verdict(m: tuple[float, float, bool]) -> bool:
    """(do-nothing median, always-decelerate median, accelerate identical to do-nothing)."""
    return abs(m[0] - C14_NOOP) <= C14_WITHIN and abs(m[1] - C14_DECELERATE) <= C14_WITHIN and bool(m[2])


def c15_verdict(m: tuple[float, float]) -> Verdict:
    """(DT-DQN mph, fastest policy mph): DQN in ``C15_BAND`` and nothing above the ceiling; partly
    with the ceiling alone."""
    if m[1] > C15_CEILING:
        return Verdict.REFUTED
    return Verdict.CONFIRMED if C15_BAND[0] <= m[0] <= C15_BAND[1] else Verdict.PARTLY


def c16_verdict(m) -> Verdict:
    """A reward identity: rewards equal (to ``C16_GAP``) and the greedy actions agree where untied, for
    every family (confirmed) or for the kd-tree alone (partly)."""
    if m.max_gap > C16_GAP:
        return Verdict.REFUTED
    if min(m.agreement_untied.values()) == 1.0:
        return Verdict.CONFIRMED
    return Verdict.PARTLY if m.agreement_untied["kd-tree"] == 1.0 else Verdict.REFUTED


_FIXED_KERNELS = " and ".join(f for f, fixed in CONVERGENT.items() if fixed)

#: What counts as agreement for each judged claim, and where it comes from; written from the thresholds
#: above, so that the ledger's words and its predicates cannot disagree. (C9-C11 are Part I's rows.)
TOLERANCES: dict[str, str] = {
    "C1": f"FQI (batch R, best iterate, held-out runs) more than {C1_MARGIN_MPH:g} mph above do-nothing (the "
    "reconstruction's pass criterion, REC: a choice) and above the random policy: each by the t interval "
    "over training seeds of the per-seed gap (the fixed policies' own run-to-run noise left out); "
    f"underpowered on fewer than {MIN_SEEDS} seeds",
    "C2": "FQI's mean above DQN's at each batch size, by the Welch-Hsu interval of the difference over "
    "training seeds: wholly above 0 confirms, wholly below refutes, a straddle is inconclusive; every size "
    f"must confirm; underpowered on fewer than {MIN_SEEDS} seeds a side",
    "C3": f"DQN's mean speed over its first fifth of episodes within {C3_WITHIN_MPH:g} mph of the random "
    'policy\'s, either side: a choice for "nearly random" (REC)',
    "C4": "E's mean above R's at the best iterate (held-out runs) and at the last, by the t interval over "
    "training seeds of the per-seed difference (E and R share their seeds): at both confirmed, at one "
    f"partly; underpowered on fewer than {MIN_SEEDS} seeds",
    "C5": f"E's mean reward above R's and two-sample KS p < {C5_ALPHA:g}: the reconstruction's test, "
    "at a conventional significance level (a choice)",
    "C6": "every iterate within B_r/(1-gamma) and the (1-gamma^n) bounds, up to a relative slack of "
    f"{BOUND_TOLERANCE:g} for float64 rounding (a choice); extra-trees and every tree family",
    "C7": f"{_FIXED_KERNELS}: each sup-norm change at most gamma times the previous, plus {C7_NOISE:g} "
    "of float64 slack (a choice); extra-trees' mean speed at least totally randomized trees', by the "
    f"interval of the difference over training seeds (else partly); underpowered on fewer than {MIN_SEEDS} "
    "seeds",
    "C8": f"averager: every gap ratio at most gamma + {C8_NOISE:g} (float64 noise; its iterates agree to "
    f"1e-12, measured); two-state example from w = 1: least squares |w| > {C8_DIVERGED:g} "
    f'("diverges") and averager |V| < {C8_CONVERGED:g} ("converges"), both a choice',
    "C12": f"max |row sum - 1| <= {C12_SUM:g} and max |K y - prediction| <= {C12_PREDICTION:g} mph: "
    "float64 noise floors (measured)",
    "C13": "none: the thesis's X and Y are missing from the source and the direction "
    "of the comparison is unknown, so there is nothing to compare with",
    "C14": f"within {C14_WITHIN:g} mph of each published median ({C14_NOOP:g} / {C14_DECELERATE:g} mph, "
    "EXT): a choice; accelerate identical to do-nothing, run by run (exact)",
    "C15": f"DT-DQN within {C15_BAND[0]:g}-{C15_BAND[1]:g} mph, a choice reading the README's \"about "
    f'66-67 mph", else partly; no policy above the {C15_CEILING:g} mph ceiling (EXT), no margin',
    "C16": f"rewards equal up to {C16_GAP:g} (float64 noise, a choice) and greedy actions identical "
    "wherever the best action is untied: for every family confirmed, for the kd-tree alone partly",
}


def underpowered(interval: Interval, size: float) -> str:
    """The power note of a row judged on ``interval`` against ``size`` where it has too few seeds."""
    if interval.n_seeds >= MIN_SEEDS:
        return ""
    return f"; underpowered: {power_text(interval, size=size, spec='.1f')}"


def claims(profile: str | None = None) -> list[ClaimRecord]:
    """Claims C1-C16 of thesis 002 (spec sec. 7), measured under ``profile``."""
    profile = current_profile(profile)
    base = baselines(profile)
    fqi = fqi_experiment(profile)
    dqn = dqn_experiment(profile)
    eff = data_efficiency(profile)
    trees = tree_families(profile)
    fvi = fvi_check(profile)
    noop, random_ = base["noop"], base["random"]
    # best iterates are scored on held-out runs (they were selected on the evaluation runs)
    r_best = fqi.random.best_heldout_runs_mph
    e_best, e_final, r_final = (
        fqi.egreedy.best_heldout_runs_mph,
        fqi.egreedy.final_runs_mph,
        fqi.random.final_runs_mph,
    )

    def dqn_seeds_at_least(n: int) -> tuple[int, np.ndarray]:  # each DQN seed at >= FQI's experience
        i = min(int(np.searchsorted(eff.dqn.steps, n)), len(eff.dqn.steps) - 1)
        return int(eff.dqn.steps[i]), eff.dqn.curves[:, i]

    paired = []
    for n, f in zip(eff.fqi_transitions, eff.fqi_means):
        steps, dqn_seeds = dqn_seeds_at_least(int(n))
        paired.append((int(n), steps, welch_interval(f, dqn_seeds)))
    spread = highway_scale.seed_spread(profile)
    r_seeds = np.array([c.heldout_mean for c in spread.batch_r])
    c1_gaps = (seed_gap(r_seeds, noop.mean()), seed_gap(r_seeds, random_.mean()))
    c4_gaps = (
        seed_gap([c.heldout_mean for c in spread.batch_e], r_seeds),
        seed_gap([c.mean[-1] for c in spread.batch_e], [c.mean[-1] for c in spread.batch_r]),
    )
    above = sum(e.heldout_mean > r.heldout_mean for e, r in zip(spread.batch_e, spread.batch_r))
    c4_seeds = (
        ""
        if len(spread.seeds) == 1
        else (
            f"; E above R (best iterates, held-out runs) under {above} of {len(spread.seeds)} seeds of the "
            f"whole experiment ({sum(spread.stored)} from a stored run)"
        )
    )
    early = np.concatenate([run.behaviour_mph[: max(1, len(run.behaviour_mph) // 5)] for run in dqn.runs])
    ks = scipy_stats.ks_2samp(fqi.rewards_egreedy, fqi.rewards_random)
    identity = reward_identity(profile)
    background_records = {r.id.split("/")[-1]: r for r in background_ledger.claims(profile)}
    geometric = {f: c7_geometric(trees[f].sup_diff, fqi.config.gamma) for f in TREE_FAMILIES}
    records = [
        judge(
            id="C1",
            tolerance=TOLERANCES["C1"],
            statement="FQI with extra-trees learns a good policy from a fixed batch of random "
            f"samples: its greedy policy beats do-nothing by {C1_MARGIN_MPH:g} mph or more (criterion REC)",
            source="thesis 002 abstract, ch. 1",
            thesis_value=None,
            measured=c1_gaps,
            predicate=c1_verdict,
            fmt=lambda m: (
                f"FQI (batch R, best iterate, held-out runs) {r_seeds.mean():.1f} mph over {r_seeds.size} "
                f"seed(s); do-nothing {noop.mean():.1f}, random (the behaviour policy) "
                f"{random_.mean():.1f}; gap "
                f"to do-nothing {m[0].text('.1f')}, to random {m[1].text('.1f')}"
                + underpowered(m[0], C1_MARGIN_MPH)
            ),
            intervals=lambda m: {
                "FQI - do-nothing (mph)": m[0],
                "FQI - random (mph)": m[1],
            },
        ),
        judge(
            id="C2",
            tolerance=TOLERANCES["C2"],
            statement="Batch RL needs less experience than online RL: at equal numbers of transitions "
            "FQI drives at least as fast as DQN",
            source="thesis 002 ch. 1",
            measured=paired,
            predicate=c2_verdict,
            fmt=lambda m: "; ".join(
                f"FQI minus DQN from {n:,} transitions (DQN after {k:,}): {d.text('+.1f')}" for n, k, d in m
            ),
            intervals=lambda m: {f"FQI - DQN at {n:,} transitions (mph)": d for n, _, d in m},
        ),
        judge(
            id="C3",
            tolerance=TOLERANCES["C3"],
            statement="Early online learning is nearly random: during the first fifth of its training, "
            f"DQN drives within {C3_WITHIN_MPH:g} mph of the random policy",
            source="thesis 002 ch. 1",
            measured=(
                float(early.mean()) if early.size else float("nan"),
                float(random_.mean()),
                float(dqn.curves[:, 0].mean()),
            ),
            predicate=c3_verdict,
            fmt=lambda m: (
                (
                    f"DQN's behaviour over its first fifth of episodes {m[0]:.1f} mph"
                    if not np.isnan(m[0])
                    else "DQN finished no episode within the profile's budget"
                )
                + f"; random policy {m[1]:.1f} mph (untrained greedy network: {m[2]:.1f})"
            ),
        ),
        judge(
            id="C4",
            tolerance=TOLERANCES["C4"],
            statement="FQI on batch E (epsilon-greedy around the recovered policy) reaches a higher "
            "mean speed than FQI on batch R (inferred from Fig 5.5)",
            source="thesis 002 Fig 5.5",
            measured=c4_gaps,
            predicate=c4_verdict,
            fmt=lambda m: (
                f"this build's seed, best iterate (held-out runs): E {e_best.mean():.1f} vs R "
                f"{r_best.mean():.1f} mph, last: E {e_final.mean():.1f} vs R {r_final.mean():.1f}; E minus R "
                "over the seeds, best "
                f"{m[0].text('+.1f')}, last {m[1].text('+.1f')}" + c4_seeds + underpowered(m[0], 0.0)
            ),
            intervals=lambda m: {
                "E - R, best iterate (mph)": m[0],
                "E - R, last iterate (mph)": m[1],
            },
        ),
        judge(
            id="C5",
            tolerance=TOLERANCES["C5"],
            statement="Batch E's reward distribution lies to the right of batch R's "
            f"(KS p < {C5_ALPHA:g}, higher mean)",
            source="thesis 002 Fig 5.6",
            measured=(float(fqi.rewards_egreedy.mean()), float(fqi.rewards_random.mean()), float(ks.pvalue)),
            predicate=c5_verdict,
            fmt=lambda m: f"mean reward E {m[0]:.1f} vs R {m[1]:.1f} mph; KS p = {m[2]:.1e}",
        ),
        judge(
            id="C6",
            tolerance=TOLERANCES["C6"],
            kind="check",  # a theorem or an identity, measured: only a bug can fail it
            statement="Every FQI iterate with extra-trees stays within the bound of eq. 3.5, "
            "B_r/(1-gamma), and its sharper (1-gamma^n) form",
            source="thesis 002 eq. 3.5",
            measured=(
                bool(fqi.random.within_bounds.all() and fqi.egreedy.within_bounds.all()),
                float(max(fqi.random.q_max.max(), fqi.egreedy.q_max.max())),
                fqi.random.abs_bound,
                bool(all(t.within_bounds.all() for t in trees.values())),
            ),
            predicate=c6_verdict,
            fmt=lambda m: (
                f"all extra-trees iterates within: {m[0]}; largest Q {m[1]:.1f} against B_r/(1-gamma) = "
                f"{m[2]:.1f}; every tree family within: {m[3]}"
            ),
        ),
        judge(
            id="C7",
            tolerance=TOLERANCES["C7"],
            statement="With a fixed kernel (kd-tree, frozen totally randomized trees) the FQI iterates "
            "converge geometrically (rate gamma); extra-trees are not guaranteed to, yet reach a policy at "
            "least as good as totally randomized trees",
            source="thesis 002 sec. 3.3; Ernst et al. 2005",
            measured=(
                geometric,
                welch_interval(
                    [trees["extra-trees"].runs_mph.mean()], [trees["totally-randomized"].runs_mph.mean()]
                ),
            ),
            predicate=c7_verdict,
            fmt=lambda m: (
                "geometric: "
                + ", ".join(f"{f} {'yes' if ok else 'no'}" for f, ok in m[0].items())
                + f"; extra-trees {trees['extra-trees'].runs_mph.mean():.1f} vs totally randomized "
                f"{trees['totally-randomized'].runs_mph.mean():.1f} mph (one seed each: no interval over "
                "seeds)"
            ),
        ),
        judge(
            id="C8",
            tolerance=TOLERANCES["C8"],
            kind="check",  # a theorem or an identity, measured: only a bug can fail it
            statement="FVI with a max-norm nonexpansion (an averager) converges at rate gamma; "
            "least squares diverges on the two-state counterexample",
            source="thesis 002 Theorem 3; Gordon 1995",
            measured=(
                float(np.max(fvi.averager_gaps[1:] / np.maximum(fvi.averager_gaps[:-1], 1e-300))),
                float(fvi.counterexample_ls[-1]),
                float(fvi.counterexample_avg[-1]),
                float(fvi.gamma),
            ),
            predicate=c8_verdict,
            fmt=lambda m: (
                f"averager: worst gap ratio {m[0]:.3f} (gamma {m[3]}); two-state example after "
                f"{len(fvi.counterexample_ls) - 1} sweeps from w = 1: least squares |w| = {m[1]:.2e}, "
                f"averager |V| = {m[2]:.2e}"
            ),
        ),
        *[replace(background_records[c], id=c, copy_of=f"background/{c}") for c in ("C9", "C10", "C11")],
        judge(
            id="C12",
            tolerance=TOLERANCES["C12"],
            kind="check",  # a theorem or an identity, measured: only a bug can fail it
            statement="Tree and ensemble kernels (eq. 3.3-3.4) sum to 1 at every query point, and "
            "their weights reproduce the regressor's predictions (eq. 3.2)",
            source="thesis 002 eq. 3.2-3.4",
            measured=(
                max(t.kernel_row_sum_error for t in trees.values()),
                max(t.kernel_prediction_error for t in trees.values()),
            ),
            predicate=c12_verdict,
            fmt=lambda m: (
                f"max |row sum - 1| = {m[0]:.1e}, max |K y - prediction| = {m[1]:.1e} mph over the "
                "five families"
            ),
        ),
        ClaimRecord(
            "C13",
            "Headline: FQI with extra-trees on batch E reaches X mph, DQN Y mph (500-run mean); the "
            "thesis's X and Y are missing from the source",
            "thesis 002 sec. 5.2",
            "n/a (missing from source)",
            TOLERANCES["C13"],
            "not testable: the thesis's two numbers are missing from the source, so there is nothing to "
            f"compare with; ours: FQI (E) {e_best.mean():.1f} mph, DT-DQN "
            f"{dqn.final_runs_mph.mean():.1f} mph",
            Verdict.NOT_TESTABLE,
        ),
        judge(
            id="C14",
            tolerance=TOLERANCES["C14"],
            statement="The simulator reproduces the game: do-nothing median about 51.6 mph, "
            f"always-decelerate about 44.5 (both within {C14_WITHIN:g}), accelerate = do-nothing",
            source="DeepTraffic (EXT): the game's published scores",
            thesis_value=f"{C14_NOOP:g} / {C14_DECELERATE:g} mph (EXT)",
            measured=(
                float(np.median(noop)),
                float(np.median(base["decelerate"])),
                bool(np.array_equal(noop, base["accelerate"])),
            ),
            predicate=c14_verdict,
            fmt=lambda m: f"medians {m[0]:.2f} / {m[1]:.2f} mph; accelerate identical: {m[2]}",
        ),
        judge(
            id="C15",
            tolerance=TOLERANCES["C15"],
            statement="A trained small DQN reaches about 66-67 mph, and nothing exceeds about "
            f"{C15_CEILING:g} mph",
            source="DeepTraffic README (EXT)",
            thesis_value="≈ 66.8 mph; ceiling ≈ 76.5 (EXT)",
            measured=(
                float(dqn.final_runs_mph.mean()),
                float(max(dqn.final_runs_mph.mean(), e_best.mean(), base["gap-seeking"].mean())),
            ),
            predicate=c15_verdict,
            fmt=lambda m: f"DT-DQN {m[0]:.1f} mph; fastest policy here {m[1]:.1f} mph",
        ),
        judge(
            id="C16",
            tolerance=TOLERANCES["C16"],
            statement="The game's reward is 0.075 mph - 3, and FQI's greedy policies trained on it "
            "and on mph coincide (same seeds)",
            source="DeepTraffic (EXT): the game's reward",
            measured=identity,
            predicate=c16_verdict,
            fmt=lambda m: (
                f"max reward gap {m.max_gap:.1e}; greedy actions agree on "
                + ", ".join(
                    f"{100 * m.agreement[k]:.1f}% ({k}; {100 * v:.1f}% where the best action is not tied)"
                    for k, v in m.agreement_untied.items()
                )
                + " of batch states; extra-trees policies {:.1f} vs {:.1f} mph".format(*m.mph["extra-trees"])
            ),
        ),
    ]
    return records
