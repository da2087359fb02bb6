"""The ablation of Part I over the choices thesis 000 (Ferrante 2007) leaves unstated (spec sec. 8.2).

The headline experiments (:mod:`thesis_lib.pvf.experiments`) run the literal pipeline: ``W = G G^T``
(spec A7), the goal an ordinary cell of the estimated model (A11) and a graph horizon of 150 (A8).
Here every experiment whose graph is the estimated model's state-action chain (``graph="model"``) is
rerun under each variant of

- the symmetrisation and operator (A7): **L** = ``G G^T`` with the experiment's own operator (the
  headline), **Chung** = no symmetrisation and the directed normalized Laplacian, **Sum** =
  ``(G + G^T)/2`` with the experiment's own operator;
- the goal in the graph's model (A11): ``"ordinary"`` (the headline) or ``"absorbing"``;
- the graph horizon (A8): 150 (the headline) or ``"literal"``, the experiment's episode length
  (15 or 1), which differs only in the sec. 6.3 experiments (``tilt-*``).

One job, :func:`ablation_run`, is one experiment under one goal mode and horizon and one seed: it
seeds exactly as :func:`~thesis_lib.pvf.experiments.transfer_run` does (the headline variant
reproduces the headline run bit for bit), builds the unsymmetrised graph once and derives the three
symmetrisations' PVFs from it. :func:`claim_matrix` judges claims C5 and C8-C21 under every variant
with the predicates of the Part's ledger (:func:`~thesis_lib.pvf.experiments.claim_predicates`).
:func:`seed_check` measures what running the ablation on fewer seeds than the headline runs changes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from thesis_lib.core.profiles import budget, current_profile
from thesis_lib.core.runner import run_jobs, warm_cache
from thesis_lib.core.seeding import spawn_seeds
from thesis_lib.pvf import experiments as pvf
from thesis_lib.pvf.basis import PVFConfig, pvfs_from_graph
from thesis_lib.pvf.domain import random_walk, three_rooms
from thesis_lib.pvf.experiments import EXPERIMENTS, Experiment, Outcome, TargetRun
from thesis_lib.pvf.graphs import GraphConfig, build_graph, symmetrize

NOTEBOOK = "notebooks/pvf/ablation.md"

#: Symmetrisation variant -> (``GraphConfig.symmetrize``, operator; ``None`` = the experiment's own).
SYMMETRIZATIONS: dict[str, tuple[str, str | None]] = {
    "L": ("prod", None),
    "Chung": ("none", "directed_normalized"),
    "Sum": ("sum", None),
}
GOAL_MODES: tuple[str, ...] = ("ordinary", "absorbing")
HORIZONS: tuple[str, ...] = ("150", "literal")

#: The experiments that are ablated: those on the estimated model's graphs (not "distance", "random-walk").
ABLATED: tuple[str, ...] = tuple(id for id, e in EXPERIMENTS.items() if e.pvf.graph.graph == "model")

#: The claims the ablation judges (spec sec. 7), in the ledger's order.
CLAIMS: tuple[str, ...] = ("C5", *(f"C{i}" for i in range(8, 22)))

#: Each claim's main experiment and target (``None``: the mean over a 1-n experiment's nine targets).
CLAIM_MAIN: dict[str, tuple[str, int | None]] = {
    "C5": ("sa-domain", 0),
    "C8": ("averaged-0.10", 0),
    "C9": ("gamma-0.10", 0),
    "C10": ("gamma-0.10-k3", 0),
    "C11": ("gamma-0.10-directed", 0),
    "C12": ("goal-domain", 0),
    "C13": ("goal-domain", 1),
    "C14": ("goal-domain-wall", 0),
    "C15": ("goal-domain", 2),
    "C16": ("goal-domain-1n", None),
    "C17": ("goal-policy-0.30", 0),
    "C18": ("goal-policy-1n", None),
    "C19": ("tilt-towards", 0),
    "C20": ("tilt-against", 0),
    "C21": ("tilt-against-0.10", 0),
}


def has_literal_horizon(id: str) -> bool:
    """Whether the literal graph horizon (the episode length) differs from 150: the sec. 6.3 experiments."""
    return id.startswith("tilt-")


@dataclass(frozen=True)
class Variant:
    """One column of the ablation: a symmetrisation, a goal mode and a graph horizon."""

    symmetrization: str  # a key of SYMMETRIZATIONS
    goal_in_model: str  # "ordinary" or "absorbing"
    horizon: str  # "150" or "literal"

    @property
    def label(self) -> str:
        return f"{self.symmetrization}/{self.goal_in_model}/{self.horizon}"


#: Every variant, the headline one first; the six with horizon 150, then the six with the literal one.
VARIANTS: tuple[Variant, ...] = tuple(
    Variant(s, g, h) for h in HORIZONS for s in SYMMETRIZATIONS for g in GOAL_MODES
)
HEADLINE = Variant("L", "ordinary", "150")


@dataclass(frozen=True)
class AblationJob:
    """One experiment under one goal mode and one graph horizon; the three symmetrisations share it."""

    experiment: Experiment
    goal_in_model: str = "ordinary"
    literal_horizon: bool = False

    def __post_init__(self) -> None:
        if self.experiment.pvf.graph.graph != "model":
            raise ValueError(
                f"only experiments on the model graph are ablated; {self.experiment.id!r} uses "
                f"graph={self.experiment.pvf.graph.graph!r}"
            )
        if self.goal_in_model not in GOAL_MODES:
            raise ValueError(f"goal_in_model must be one of {GOAL_MODES}; got {self.goal_in_model!r}")

    @property
    def graph(self) -> GraphConfig:
        """The unsymmetrised graph of the job (built once by :func:`ablation_run`)."""
        graph = self.experiment.pvf.graph
        horizon = self.experiment.steps if self.literal_horizon else graph.horizon
        return dataclasses.replace(
            graph, symmetrize="none", goal_in_model=self.goal_in_model, horizon=horizon
        )

    def pvf_config(self, symmetrization: str) -> PVFConfig:
        """The PVF extraction of the variant ``symmetrization`` (a key of :data:`SYMMETRIZATIONS`)."""
        mode, operator = SYMMETRIZATIONS[symmetrization]
        return dataclasses.replace(
            self.experiment.pvf,
            graph=dataclasses.replace(self.graph, symmetrize=mode),
            operator=operator or self.experiment.pvf.operator,
        )


@dataclass(frozen=True)
class AblationRun:
    """One :class:`AblationJob` under one seed: per symmetrisation, the PVFs' eigenvalues and LSPI on
    every target (as in :class:`~thesis_lib.pvf.experiments.TransferRun`)."""

    n_source_samples: int
    eigenvalues: dict[str, np.ndarray]
    targets: dict[str, tuple[TargetRun, ...]]


def ablation_run(job: AblationJob, seed: int) -> AblationRun:
    """Run ``job`` under ``seed``: the seeding of :func:`~thesis_lib.pvf.experiments.transfer_run`, one
    graph build, then each symmetrisation's PVFs and LSPI on every target."""
    exp = job.experiment
    source_seed, lspi_seed, *target_seeds = spawn_seeds(seed, 2 + len(exp.targets))
    source = three_rooms(exp.source)
    samples = random_walk(source, exp.episodes, exp.steps, source_seed)
    G = build_graph(
        job.graph,
        n_states=source.n_states,
        n_actions=source.n_actions,
        s=samples.s,
        a=samples.a,
        s_next=samples.s_next,
        r=samples.r,
        goal=source.goal_state,
        cells=source.cells,
        gamma=source.config.gamma,
    )
    target_samples = [
        samples if exp.same_task else random_walk(three_rooms(target), exp.episodes, exp.steps, s)
        for target, s in zip(exp.targets, target_seeds)
    ]
    eigenvalues, targets = {}, {}
    for name in SYMMETRIZATIONS:
        config = job.pvf_config(name)
        basis = pvfs_from_graph(symmetrize(G, config.graph.symmetrize), config, source.n_actions)
        eigenvalues[name] = np.asarray(basis.eigenvalues)
        targets[name] = tuple(
            pvf._lspi_on_target(exp, basis, target, data, lspi_seed)
            for target, data in zip(exp.targets, target_samples)
        )
    return AblationRun(n_source_samples=len(samples), eigenvalues=eigenvalues, targets=targets)


def ablation_seeds(profile: str | None = None) -> list[int]:
    """The first ``ablation_seeds`` seeds of the Part (:func:`~thesis_lib.pvf.experiments.seeds`)."""
    return pvf.seeds(profile)[: budget("pvf", profile)["ablation_seeds"]]


def job(
    id: str, goal_in_model: str = "ordinary", literal_horizon: bool = False, profile: str | None = None
) -> AblationJob:
    """The :class:`AblationJob` of experiment ``id`` under the profile's sample budget."""
    if id not in ABLATED:
        raise ValueError(f"{id!r} is not ablated; ablated experiments: " + ", ".join(ABLATED))
    if literal_horizon and not has_literal_horizon(id):
        raise ValueError(
            f"the literal graph horizon of {id!r} is 150 already; only tilt-* experiments have one"
        )
    return AblationJob(pvf.experiment(id, profile), goal_in_model, literal_horizon)


def ablation_jobs(profile: str | None = None) -> list[tuple[AblationJob, int]]:
    """Every ``(job, seed)`` of the ablation: ablated experiments x goal modes x horizons (the literal
    one for ``tilt-*`` only) x the ablation seeds."""
    return [
        (job(id, goal, literal, profile), seed)
        for id in ABLATED
        for goal in GOAL_MODES
        for literal in ((False, True) if has_literal_horizon(id) else (False,))
        for seed in ablation_seeds(profile)
    ]


def ablation_runs(job: AblationJob, profile: str | None = None) -> list[AblationRun]:
    """:func:`ablation_run` of ``job`` over the ablation seeds (cached)."""
    return run_jobs(ablation_run, [(job, seed) for seed in ablation_seeds(profile)], desc=job.experiment.id)


def _headline_runs(id: str, profile: str | None) -> list:
    """Headline runs of a non-ablated experiment over the ablation seeds (the Part's cache)."""
    return run_jobs(
        pvf.transfer_run, [(pvf.experiment(id, profile), seed) for seed in ablation_seeds(profile)], desc=id
    )


def precompute(profile: str | None = None) -> int:
    """Run the whole ablation side by side on every core and cache it (the longest jobs first)."""
    calls = [(ablation_run, j, seed) for j, seed in ablation_jobs(profile)]
    calls += [
        (pvf.transfer_run, pvf.experiment(id, profile), seed)
        for id in EXPERIMENTS
        if id not in ABLATED
        for seed in ablation_seeds(profile)
    ]
    calls.sort(
        key=lambda call: (
            -len(call[1].targets) if isinstance(call[1], Experiment) else -len(call[1].experiment.targets)
        )
    )
    return warm_cache(calls, desc="Part I ablation")


# --- the claim matrix -------------------------------------------------------------------------------


def _outcome(results: list[TargetRun]) -> Outcome:
    return Outcome(
        np.array([r.converged_at > 0 for r in results]),
        np.array([r.curve[-1] for r in results]),
        np.array([r.cycle for r in results]),
        results[0].optimum,
    )


def _getter(variant: Variant, profile: str, memo: dict) -> Callable[[str, int], Outcome]:
    """``get(id, target) -> Outcome`` over the ablation seeds under ``variant``."""

    def get(id: str, target: int = 0) -> Outcome:
        if id not in ABLATED:  # not ablated: the headline runs
            if (id, None) not in memo:
                memo[id, None] = _headline_runs(id, profile)
            return _outcome([run.targets[target] for run in memo[id, None]])
        literal = variant.horizon == "literal" and has_literal_horizon(id)
        key = (id, variant.goal_in_model, literal)
        if key not in memo:
            memo[key] = ablation_runs(job(id, variant.goal_in_model, literal, profile), profile)
        return _outcome([run.targets[variant.symmetrization][target] for run in memo[key]])

    return get


def _mean_ratio(get: Callable[[str, int], Outcome], id: str, target: int | None) -> tuple[float, float]:
    """Mean converged fraction and final/optimum ratio of one target, or of every target."""
    targets = range(len(EXPERIMENTS[id].targets)) if target is None else [target]
    outcomes = [get(id, t) for t in targets]
    return (
        float(np.mean([o.converged.mean() for o in outcomes])),
        float(np.mean([o.ratio.mean() for o in outcomes])),
    )


def performance_rows() -> list[tuple[str, str, int | None]]:
    """Rows of the performance table: ``(label, experiment, target)``; a 1-n experiment is one row, the
    mean of its targets (``target=None``)."""
    rows = []
    for id in ABLATED:
        targets = EXPERIMENTS[id].targets
        if len(targets) == 1:
            rows.append((id, id, 0))
        elif len(targets) == len(pvf.BLOCK_TARGETS):
            rows.append((f"{id} (mean of {len(targets)})", id, None))
        else:
            rows += [(f"{id} → {t.goal}", id, i) for i, t in enumerate(targets)]
    return rows


@dataclass(frozen=True)
class ClaimMatrix:
    """Claims C5, C8-C21 under every variant, and every ablated experiment's outcome under every variant.

    Cells of a variant that does not apply are ``nan``: the literal horizon for claims and rows that use
    no ``tilt-*`` experiment (it is the 150 one there).
    """

    profile: str
    seeds: int
    variants: list[str]  # column labels, "L/ordinary/150" (the headline) first
    headline: str
    claims: list[str]
    claim_text: list[str]
    main: list[str]  # label of each claim's main experiment
    holds: np.ndarray  # (claims, variants): 1 holds, 0 fails, nan not applicable
    parts: list[list[str]]  # (claims, variants): "held/parts" of the claim's conjunction, "" if n/a
    main_converged: np.ndarray  # (claims, variants): converged fraction of the main experiment
    main_ratio: np.ndarray  # (claims, variants): mean final performance / optimum of the main experiment
    rows: list[str]  # performance rows: experiment (and target)
    converged: np.ndarray  # (rows, variants): fraction of seeds (and targets) converged
    ratio: np.ndarray  # (rows, variants): mean final performance / optimum

    def holds_under(self, claim: str) -> list[str]:
        """The variants under which ``claim`` holds."""
        i = self.claims.index(claim)
        return [v for v, h in zip(self.variants, self.holds[i]) if h == 1]

    def describe(self) -> str:
        """One line per claim: under how many applicable variants it holds, and which."""
        h = self.variants.index(self.headline)
        lines = [
            f"{self.profile} profile, {self.seeds} seed(s) per variant; headline variant {self.headline}"
        ]
        for i, claim in enumerate(self.claims):
            applicable = ~np.isnan(self.holds[i])
            holds = self.holds_under(claim)
            verdict = "holds" if self.holds[i, h] == 1 else "fails"
            lines.append(
                f"{claim:>4} ({verdict} in the headline): holds under {len(holds)}/{applicable.sum()} "
                f"variants" + (": " + ", ".join(holds) if holds else "")
            )
        return "\n".join(lines)


def claim_matrix(
    profile: str | None = None,
    predicates: dict[str, Callable[[Callable[[str, int], Outcome]], bool]] | None = None,
    parts: dict[str, Callable[[Callable[[str, int], Outcome]], tuple[bool, ...]]] | None = None,
) -> ClaimMatrix:
    """Every claim of :data:`CLAIMS` under every variant, judged on the ablation seeds.

    ``predicates`` (default :func:`~thesis_lib.pvf.experiments.claim_predicates`: the ledger's parts
    read by their means over seeds, :class:`~thesis_lib.pvf.experiments.MeanRules`) maps a
    claim to a function of ``get(experiment, target) -> Outcome``; ``parts`` (default
    :func:`~thesis_lib.pvf.experiments.claim_parts` when it exists) the same to the claim's parts, for
    the "held/parts" count. Claims missing from ``predicates`` are left out.
    """
    profile = current_profile(profile)
    if predicates is None:
        predicates = pvf.claim_predicates()
        if parts is None and hasattr(pvf, "claim_parts"):
            parts = pvf.claim_parts()
    claims = [c for c in CLAIMS if c in predicates]
    memo: dict = {}
    shape = (len(claims), len(VARIANTS))
    holds, main_converged, main_ratio = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    part_counts = [["" for _ in VARIANTS] for _ in claims]
    rows = performance_rows()
    converged, ratio = (
        np.full((len(rows), len(VARIANTS)), np.nan),
        np.full((len(rows), len(VARIANTS)), np.nan),
    )
    for j, variant in enumerate(VARIANTS):
        get = _getter(variant, profile, memo)
        for i, claim in enumerate(claims):
            used: list[str] = []

            def recording(id: str, target: int = 0, used=used) -> Outcome:
                used.append(id)
                return get(id, target)

            verdict = bool(predicates[claim](recording))
            if variant.horizon == "literal" and not any(map(has_literal_horizon, used)):
                continue  # the literal horizon is the 150 one for every experiment of this claim
            holds[i, j] = float(verdict)
            if parts is not None and claim in parts:
                held = parts[claim](get)
                part_counts[i][j] = f"{sum(map(bool, held))}/{len(held)}"
            id, target = CLAIM_MAIN.get(claim, (used[0], 0) if used else (None, 0))
            if id is not None:
                main_converged[i, j], main_ratio[i, j] = _mean_ratio(get, id, target)
        for r, (_, id, target) in enumerate(rows):
            if variant.horizon == "literal" and not has_literal_horizon(id):
                continue
            converged[r, j], ratio[r, j] = _mean_ratio(get, id, target)
    return ClaimMatrix(
        profile=profile,
        seeds=len(ablation_seeds(profile)),
        variants=[v.label for v in VARIANTS],
        headline=HEADLINE.label,
        claims=claims,
        claim_text=[pvf.CLAIM_TEXT[c][0] if c in getattr(pvf, "CLAIM_TEXT", {}) else "" for c in claims],
        main=[_main_label(c) for c in claims],
        holds=holds,
        parts=part_counts,
        main_converged=main_converged,
        main_ratio=main_ratio,
        rows=[label for label, _, _ in rows],
        converged=converged,
        ratio=ratio,
    )


# --- what the fewer seeds cost ----------------------------------------------------------------------


def _without(get: pvf.Getter, left_out: int) -> pvf.Getter:
    """``get`` with the run of one seed (by its position among the seeds) left out of every outcome."""

    def get_without(id: str, target: int = 0) -> Outcome:
        o = get(id, target)
        keep = np.arange(len(o.final)) != left_out
        return Outcome(o.converged[keep], o.final[keep], o.cycle[keep], o.optimum)

    return get_without


@dataclass(frozen=True)
class SeedCheck:
    """How much the claim matrix depends on its seeds.

    The book profile runs the ablation on fewer seeds than the headline runs (a reduction that the
    ablation page states); this measures what the reduction changes in two ways. The headline variant
    also runs on every seed of the Part (it *is* the headline runs), so its verdicts on the ablation's
    seeds are compared with those on all of the Part's seeds. And every variant's verdict is judged again
    with each of the ablation's seeds left out in turn.
    """

    profile: str
    seeds: int  # the ablation's seeds
    part_seeds: int  # the Part's seeds (the headline runs)
    claims: list[str]
    main: list[str]
    variants: list[str]
    headline: str
    holds: np.ndarray  # (claims, 2): the headline variant's verdict on the ablation's seeds, on the Part's
    main_ratio: np.ndarray  # (claims, 2): mean final performance / optimum of the main experiment, the same
    main_converged: np.ndarray  # (claims, 2): converged fraction of the main experiment, the same
    kept: np.ndarray  # (claims, variants): share of leave-one-seed-out verdicts equal to the full one

    def changed(self) -> list[str]:
        """Claims whose headline verdict differs between the ablation's seeds and the Part's."""
        return [c for c, (few, all_) in zip(self.claims, self.holds) if few != all_]

    def fragile(self) -> list[tuple[str, str]]:
        """``(claim, variant)`` cells whose verdict leaving out a single seed can flip."""
        return [
            (c, v)
            for i, c in enumerate(self.claims)
            for j, v in enumerate(self.variants)
            if self.kept[i, j] < 1
        ]


def seed_check(
    profile: str | None = None, predicates: dict[str, Callable[[pvf.Getter], bool]] | None = None
) -> SeedCheck:
    """The two measurements of :class:`SeedCheck`, with the ledger's predicates by default.

    Leave-one-out needs two seeds at least; with one (the smoke profile) ``kept`` is all ``nan``.
    """
    profile = current_profile(profile)
    predicates = pvf.claim_predicates() if predicates is None else predicates
    matrix = claim_matrix(profile, predicates)
    kept = np.full(matrix.holds.shape, np.nan)
    if matrix.seeds >= 2:
        memo: dict = {}
        for j, variant in enumerate(VARIANTS):
            get = _getter(variant, profile, memo)
            for i, claim in enumerate(matrix.claims):
                if not np.isnan(matrix.holds[i, j]):
                    kept[i, j] = np.mean(
                        [
                            float(bool(predicates[claim](_without(get, k)))) == matrix.holds[i, j]
                            for k in range(matrix.seeds)
                        ]
                    )

    def every_seed(id: str, target: int = 0) -> Outcome:
        return pvf.outcome(id, target, profile)

    h = matrix.variants.index(matrix.headline)
    on_all = [_mean_ratio(every_seed, *CLAIM_MAIN[c]) for c in matrix.claims]
    return SeedCheck(
        profile=profile,
        seeds=matrix.seeds,
        part_seeds=len(pvf.seeds(profile)),
        claims=matrix.claims,
        main=matrix.main,
        variants=matrix.variants,
        headline=matrix.headline,
        holds=np.column_stack(
            [matrix.holds[:, h], [float(bool(predicates[c](every_seed))) for c in matrix.claims]]
        ),
        main_ratio=np.column_stack([matrix.main_ratio[:, h], [r for _, r in on_all]]),
        main_converged=np.column_stack([matrix.main_converged[:, h], [c for c, _ in on_all]]),
        kept=kept,
    )


def _main_label(claim: str) -> str:
    if claim not in CLAIM_MAIN:
        return ""
    id, target = CLAIM_MAIN[claim]
    if target is None:
        return f"{id} (mean of {len(EXPERIMENTS[id].targets)})"
    targets = EXPERIMENTS[id].targets
    return id if len(targets) == 1 else f"{id} → {targets[target].goal}"


# --- figures ----------------------------------------------------------------------------------------
