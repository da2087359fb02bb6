"""Experiments of Part I: thesis 000 (Ferrante 2007) ch. 6, over several seeds.

Every experiment is one :class:`Experiment` of :data:`EXPERIMENTS`: a source task where the
proto-value functions are learned, one or more target tasks where LSPI learns with them, the graph
construction and the LSPI settings. The thesis's values are its sections' (sec. 6.1.1-6.3.2, spec
sec. 5.1); the reconstructed ones are the spec's [R] defaults (sec. 5.2), each a config field.

One job, :func:`transfer_run`, is one experiment under one seed:

1. a random walk of ``episodes x steps`` transitions in the source task (it passes through the goal,
   spec A11), and the PVFs of the experiment's graph (:func:`~thesis_lib.pvf.basis.extract_pvfs`);
2. for each target: fresh random-walk samples in the target (spec A17; the source samples themselves
   when source and target are the same task, as in RPI, sec. 6.1), LSPI with the PVF features, and
   the exact performance of the greedy policy after every iteration (mean of ``1/T`` over uniform
   starts, the reconstructed metric of spec sec. 3.5).

The figure functions below assemble these runs into the thesis's figures (``pvf/fig-6.N``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from thesis_lib.core.claims import Verdict, all_of, at_least_verdict, interval_verdict, within_verdict
from thesis_lib.core.profiles import budget
from thesis_lib.core.runner import run_jobs
from thesis_lib.core.seeding import spawn_seeds
from thesis_lib.core.stats import mean_ci, seed_interval, share_interval, welch_interval
from thesis_lib.pvf import graphs, laplacians
from thesis_lib.pvf.basis import PVFConfig, extract_pvfs, smoothest_eigenvectors
from thesis_lib.pvf.domain import RoomsConfig, chain_adjacency, random_walk, three_rooms
from thesis_lib.pvf.graphs import GraphConfig
from thesis_lib.pvf.laplacians import combinatorial_laplacian, normalized_laplacian
from thesis_lib.pvf.lspi import LSPIConfig, lspi, pad_curve, transfer_metrics
from thesis_lib.rl import tabular

BASE_SEED = 2007
NOTEBOOKS = {
    "environment": "notebooks/pvf/environment.md",
    "6.1.1": "notebooks/pvf/graphs_domain.md",
    "6.1.2": "notebooks/pvf/graphs_policy.md",
    "6.2": "notebooks/pvf/goal_transfer.md",
    "6.3": "notebooks/pvf/domain_transfer.md",
    "conclusions": "notebooks/pvf/conclusions.md",
}

Cell = tuple[int, int]
BLOCK_TARGETS: tuple[Cell, ...] = tuple((r, c) for r in (7, 8, 9) for c in (26, 27, 28))  # setting 5


@dataclass(frozen=True)
class Experiment:
    """One experiment of thesis ch. 6: where PVFs are learned, where LSPI uses them, and how.

    ``episodes`` and ``steps`` are the thesis's sample collection (sec. 6.1-6.3); the profile may
    scale the episodes down (smoke only). ``same_task`` reuses the source samples for LSPI.
    """

    id: str
    section: str
    title: str
    source: RoomsConfig
    targets: tuple[RoomsConfig, ...]
    pvf: PVFConfig
    episodes: int = 1000
    steps: int = 150
    lspi: LSPIConfig = field(default_factory=LSPIConfig)

    @property
    def same_task(self) -> bool:
        return self.targets == (self.source,)


def _rooms(goal: Cell = (11, 30), **kwargs) -> RoomsConfig:
    return RoomsConfig(goal=goal, **kwargs)


def _pvf(
    nodes: str,
    graph: str,
    *,
    steps: str = "one_step",
    epsilon: float = 1.0,
    k: int = 24,
    operator: str = "normalized",
    **graph_kwargs,
) -> PVFConfig:
    return PVFConfig(
        GraphConfig(nodes=nodes, graph=graph, steps=steps, epsilon=epsilon, **graph_kwargs),
        operator=operator,
        k=k,
    )


def _discounted(epsilon: float, k: int = 24, operator: str = "directed_normalized") -> PVFConfig:
    return _pvf("state_action", "model", steps="discounted", epsilon=epsilon, k=k, operator=operator)


BASE = _rooms()
TOWARDS, AGAINST = _rooms(tilt="towards"), _rooms(tilt="against")

#: The experiments of thesis ch. 6, in the thesis's order.
EXPERIMENTS: dict[str, Experiment] = {
    e.id: e
    for e in [
        # sec. 6.1.1: domain PVFs (eps = 1), undirected normalized Laplacian, k = 24
        Experiment(
            "distance",
            "6.1.1",
            "Euclidean-distance graph (Alg. 6), state PVFs",
            BASE,
            (BASE,),
            _pvf("state", "distance"),
        ),
        Experiment(
            "random-walk",
            "6.1.1",
            "random-walk graph (Alg. 7), state PVFs",
            BASE,
            (BASE,),
            _pvf("state", "random_walk"),
        ),
        Experiment(
            "sa-domain",
            "6.1.1",
            "state-action graph, ε = 1 (t = 10)",
            BASE,
            (BASE,),
            _pvf("state_action", "model", steps="t_step"),
        ),
        # sec. 6.1.2: policy PVFs, goal (11, 30)
        Experiment(
            "sa-0.50",
            "6.1.2",
            "policy state-action graph, ε = 0.5 (t = 10)",
            BASE,
            (BASE,),
            _pvf("state_action", "model", steps="t_step", epsilon=0.5),
        ),
        Experiment(
            "sa-0.25",
            "6.1.2",
            "policy state-action graph, ε = 0.25 (t = 10)",
            BASE,
            (BASE,),
            _pvf("state_action", "model", steps="t_step", epsilon=0.25),
        ),
        Experiment(
            "averaged-0.10",
            "6.1.2",
            "averaged state-action graph (Alg. 11), ε = 0.1",
            BASE,
            (BASE,),
            _pvf("state_action", "model", steps="averaged", epsilon=0.1),
        ),
        Experiment(
            "gamma-0.10",
            "6.1.2",
            "discounted state-action graph (Alg. 13), ε = 0.1",
            BASE,
            (BASE,),
            _discounted(0.1, operator="normalized"),
        ),
        Experiment(
            "gamma-0.10-k3",
            "6.1.2",
            "discounted state-action graph, ε = 0.1, k = 3",
            BASE,
            (BASE,),
            _discounted(0.1, k=3, operator="normalized"),
        ),
        Experiment(
            "gamma-0.10-directed",
            "6.1.2",
            "discounted state-action graph, ε = 0.1, directed Laplacian",
            BASE,
            (BASE,),
            _discounted(0.1),
        ),
        # sec. 6.2.1: goal transfer with domain PVFs (discounted SA graph, directed Laplacian)
        Experiment(
            "goal-domain",
            "6.2.1",
            "domain PVFs from goal (11, 30)",
            BASE,
            (_rooms((11, 1)), _rooms((6, 30)), _rooms((8, 27))),
            _discounted(1.0),
        ),
        Experiment(
            "goal-domain-wall",
            "6.2.1",
            "domain PVFs, goal behind a wall (11, 21) → (11, 20)",
            _rooms((11, 21)),
            (_rooms((11, 20)),),
            _discounted(1.0),
        ),
        Experiment(
            "goal-domain-1n",
            "6.2.1",
            "domain PVFs from (8, 27), nine targets",
            _rooms((8, 27)),
            tuple(_rooms(g) for g in BLOCK_TARGETS),
            _discounted(1.0),
        ),
        # sec. 6.2.2: goal transfer with policy PVFs
        *(
            Experiment(
                f"goal-policy-{eps:.2f}",
                "6.2.2",
                f"policy PVFs ε = {eps}, (11, 30) → (8, 27)",
                BASE,
                (_rooms((8, 27)),),
                _discounted(eps),
            )
            for eps in (0.5, 0.3, 0.1)
        ),
        Experiment(
            "goal-policy-1n",
            "6.2.2",
            "policy PVFs ε = 0.25 from (8, 27), nine targets",
            _rooms((8, 27)),
            tuple(_rooms(g) for g in BLOCK_TARGETS),
            _discounted(0.25),
        ),
        # sec. 6.3: domain transfer from the tilted grids to the flat one, 150,000 samples
        Experiment(
            "tilt-towards",
            "6.3.1",
            "domain PVFs (k = 3) from the grid tilted towards the goal",
            TOWARDS,
            (BASE,),
            _discounted(1.0, k=3),
            episodes=10_000,
            steps=15,
        ),
        Experiment(
            "tilt-against",
            "6.3.1",
            "domain PVFs (k = 6) from the grid tilted against the goal",
            AGAINST,
            (BASE,),
            _discounted(1.0, k=6),
            episodes=150_000,
            steps=1,
        ),
        *(
            Experiment(
                f"tilt-against-{eps:.2f}",
                "6.3.2",
                f"policy PVFs ε = {eps} (k = 6), tilted against",
                AGAINST,
                (BASE,),
                _discounted(eps, k=6),
                episodes=150_000,
                steps=1,
            )
            for eps in (0.75, 0.5, 0.1)
        ),
    ]
}


#: What the thesis reports for each experiment and target (sec. 6.1-6.3; spec sec. 4).
THESIS_OUTCOMES: dict[tuple[str, int], str] = {
    ("distance", 0): "no convergence in 16; V̂ very flat",
    ("random-walk", 0): "no convergence in 16; V̂ shows the wall near the goal",
    ("sa-domain", 0): "converged at 14; V̂ ≈ V*",
    ("sa-0.50", 0): "converged at 13; slightly poorer",
    ("sa-0.25", 0): "no convergence; even poorer",
    ("averaged-0.10", 0): "no convergence; much better than ε = 0.25",
    ("gamma-0.10", 0): "converged at 10; very good",
    ("gamma-0.10-k3", 0): "still very good",
    ("gamma-0.10-directed", 0): "very similar to the undirected Laplacian",
    ("goal-domain", 0): "converged at 7; near optimal",
    ("goal-domain", 1): "converged at 11; still good",
    ("goal-domain", 2): "no convergence, 2-cycle; very poor",
    ("goal-domain-wall", 0): "no convergence; worse",
    ("goal-policy-0.50", 0): "no convergence, 2-cycle; poor",
    ("goal-policy-0.30", 0): "better than domain PVFs and ε = 0.5",
    ("goal-policy-0.10", 0): "negative transfer: worse than ε = 0.3",
    ("tilt-towards", 0): "converged at 4; V̂ ≈ V*",
    ("tilt-against", 0): "converged at 6; very poor",
    ("tilt-against-0.75", 0): "converged at 11; poor",
    ("tilt-against-0.50", 0): "converged at 8; slightly better",
    ("tilt-against-0.10", 0): "V̂ very close to V*; very good",
}


def experiment(id: str, profile: str | None = None) -> Experiment:
    """The experiment ``id`` with the sample budget of ``profile`` (episodes scaled, steps kept)."""
    if id not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {id!r}; experiments: " + ", ".join(EXPERIMENTS))
    spec = EXPERIMENTS[id]
    scale = budget("pvf", profile)["sample_percent"]
    return dataclasses.replace(spec, episodes=max(1, spec.episodes * scale // 100))


def seeds(profile: str | None = None) -> list[int]:
    """The seeds of every experiment under ``profile``; the first is the headline seed."""
    return spawn_seeds(BASE_SEED, budget("pvf", profile)["seeds"])


#: "Optimal is X" of the thesis's learning-performance figures, by target goal.
THESIS_OPTIMA: dict[Cell, tuple[float, str]] = {
    (11, 30): (0.075, "Figs 6.4-6.17"),
    (11, 1): (0.075, "Fig. 6.22"),
    (6, 30): (0.092, "Fig. 6.24"),
    (11, 20): (0.089, "Fig. 6.26 (goal reconstructed)"),
    (8, 27): (0.105, "Fig. 6.28"),
}
THESIS_BLOCK_RANGE = (0.098, 0.111)  # Figs 6.29 and 6.34


def optimal_performance(config: RoomsConfig) -> float:
    """Performance (mean of ``1/T`` over uniform starts, exact) of the optimal policy of a task."""
    domain = three_rooms(config)
    return float(tabular.mean_inverse_hitting_time(domain.mdp, tabular.value_iteration(domain.mdp).policy))


@dataclass(frozen=True)
class OptimaTable:
    """The thesis's "Optimal is X" values against the reconstruction's exact ones (claim C1)."""

    goals: list[Cell]
    thesis: list[float]
    sources: list[str]
    ours: list[float]
    block: list[float]  # the nine goals of setting 5


def optima_table(profile: str | None = None) -> OptimaTable:
    """Exact optimal performance of every target task of the thesis (no sampling: profile-free)."""
    del profile
    return OptimaTable(
        goals=list(THESIS_OPTIMA),
        thesis=[v for v, _ in THESIS_OPTIMA.values()],
        sources=[src for _, src in THESIS_OPTIMA.values()],
        ours=[optimal_performance(_rooms(goal)) for goal in THESIS_OPTIMA],
        block=[optimal_performance(_rooms(goal)) for goal in BLOCK_TARGETS],
    )


# --- one run ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TargetRun:
    """LSPI with transferred PVFs on one target task, one seed."""

    goal: Cell
    curve: np.ndarray  # performance of the greedy policy after each LSPI iteration
    converged_at: int  # LSPI iteration of convergence, 0 if not within max_iter
    cycle: int  # period of the final policies' cycle (2 = oscillating value functions), 0 if none
    values: np.ndarray  # V̂ = max_a Q̂ of the last iterate
    previous: np.ndarray  # V̂ of the iterate before
    optimum: float  # performance of the target's optimal policy
    discounted_return: float  # mean V^pi of the final greedy policy (secondary metric)
    n_samples: int  # LSPI samples after dropping transitions that leave the goal


@dataclass(frozen=True)
class TransferRun:
    """One experiment under one seed: the source's PVFs and LSPI on every target."""

    eigenvalues: np.ndarray
    pvfs: np.ndarray  # the first (at most 24) PVFs on the graph's nodes, float32
    n_source_samples: int
    targets: tuple[TargetRun, ...]


def _lspi_on_target(exp: Experiment, basis, target: RoomsConfig, samples, seed: int) -> TargetRun:
    domain = three_rooms(target)
    data = samples.for_lspi()
    result = lspi(basis.features, 4, data.s, data.a, data.r, data.s_next, data.terminal, exp.lspi, seed=seed)
    curve = tabular.inverse_hitting_times_of(domain.mdp, result.policies).mean(axis=1)
    q = [basis.features @ w for w in result.weights[-2:]]
    values = [qi.reshape(-1, 4).max(axis=1) for qi in q]
    return TargetRun(
        goal=target.goal,
        curve=pad_curve(curve, exp.lspi.max_iter),
        converged_at=int(result.converged_at or 0),
        cycle=int(result.cycle or 0),
        values=values[-1],
        previous=values[0],
        optimum=optimal_performance(target),
        discounted_return=float(tabular.mean_discounted_return(domain.mdp, result.policies[-1])),
        n_samples=len(data),
    )


def transfer_run(exp: Experiment, seed: int) -> TransferRun:
    """Learn the PVFs of ``exp`` in its source task and run LSPI with them on every target."""
    source_seed, lspi_seed, *target_seeds = spawn_seeds(seed, 2 + len(exp.targets))
    source = three_rooms(exp.source)
    samples = random_walk(source, exp.episodes, exp.steps, source_seed)
    basis = extract_pvfs(
        exp.pvf,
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
    runs = []
    for target, target_seed in zip(exp.targets, target_seeds):
        target_samples = (
            samples
            if exp.same_task
            else random_walk(three_rooms(target), exp.episodes, exp.steps, target_seed)
        )
        runs.append(_lspi_on_target(exp, basis, target, target_samples, lspi_seed))
    return TransferRun(
        eigenvalues=np.asarray(basis.eigenvalues),
        pvfs=np.asarray(basis.vectors[:, :24], dtype=np.float32),
        n_source_samples=len(samples),
        targets=tuple(runs),
    )


def runs(id: str, profile: str | None = None) -> list[TransferRun]:
    """:func:`transfer_run` of experiment ``id`` over the profile's seeds (cached)."""
    exp = experiment(id, profile)
    return run_jobs(transfer_run, [(exp, seed) for seed in seeds(profile)], desc=id)


# --- figures ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GridView:
    """What a figure needs of a domain (its geometry and walls), without the transition arrays, so
    that a figure's data stays small when written out (``python -m thesis_lib reproduce``)."""

    config: RoomsConfig
    cells: np.ndarray
    blocked: np.ndarray


def grid_view(config: RoomsConfig) -> GridView:
    """The :class:`GridView` of a task."""
    domain = three_rooms(config)
    return GridView(config, domain.cells, domain.blocked)


@dataclass(frozen=True)
class LearnedFigure:
    """Data of a "learned value function and learning performance" figure (e.g. Fig. 6.8)."""

    title: str
    domain: object
    goal: Cell
    values: np.ndarray  # headline seed, last iterate
    previous: np.ndarray | None  # headline seed, the iterate before, when the policies 2-cycle
    curves: np.ndarray  # (seeds, max_iter)
    converged_at: np.ndarray  # (seeds,), 0 = not converged
    cycle: np.ndarray  # (seeds,), 0 = no cycle
    optimum: float


@dataclass(frozen=True)
class PVFFigure:
    """Data of a PVF figure: the first PVFs of the headline seed on the graph's nodes."""

    title: str
    domain: object
    vectors: np.ndarray
    eigenvalues: np.ndarray


@dataclass(frozen=True)
class OneToNFigure:
    """Data of a 1-n transfer figure: curves of every target under every seed."""

    title: str
    goals: np.ndarray  # (9, 2)
    curves: np.ndarray  # (seeds, 9, max_iter)
    converged_at: np.ndarray  # (seeds, 9)
    optima: np.ndarray  # (9,)


def learned(id: str, target: int = 0, profile: str | None = None, *, title: str = "") -> LearnedFigure:
    """The learned ``V̂`` of the headline seed and the performance curves of every seed."""
    results = [run.targets[target] for run in runs(id, profile)]
    head = results[0]
    exp = EXPERIMENTS[id]
    return LearnedFigure(
        title=title or f"{exp.title}: target goal {head.goal}",
        domain=grid_view(exp.targets[target]),
        goal=head.goal,
        values=head.values,
        previous=head.previous if head.cycle == 2 else None,
        curves=np.array([r.curve for r in results]),
        converged_at=np.array([r.converged_at for r in results]),
        cycle=np.array([r.cycle for r in results]),
        optimum=head.optimum,
    )


def pvf_figure(id: str, n: int, profile: str | None = None) -> PVFFigure:
    """The first ``n`` PVFs of experiment ``id`` (headline seed)."""
    head = runs(id, profile)[0]
    exp = EXPERIMENTS[id]
    return PVFFigure(
        f"First {n} PVFs: {exp.title} (headline seed)",
        grid_view(exp.source),
        head.pvfs[:, :n],
        head.eigenvalues[:n],
    )


def one_to_n(id: str, profile: str | None = None) -> OneToNFigure:
    """The nine targets of a 1-n experiment under every seed."""
    all_runs = runs(id, profile)
    return OneToNFigure(
        title=EXPERIMENTS[id].title,
        goals=np.array([t.goal for t in all_runs[0].targets]),
        curves=np.array([[t.curve for t in run.targets] for run in all_runs]),
        converged_at=np.array([[t.converged_at for t in run.targets] for run in all_runs]),
        optima=np.array([t.optimum for t in all_runs[0].targets]),
    )


def exact_values(config: RoomsConfig) -> np.ndarray:
    """``V*`` of a task by value iteration (gamma = 0.9); the goal drawn at 1, the reward of arriving
    there (spec sec. 3.1: under the terminal convention the goal's own value is 0)."""
    domain = three_rooms(config)
    values = tabular.value_iteration(domain.mdp, tol=1e-10).values.copy()
    values[domain.goal_state] = 1.0
    return values


def value_panels(configs: list[tuple[str, RoomsConfig]]) -> list[dict]:
    return [
        {"title": title, "domain": grid_view(c), "values": exact_values(c), "marks": {"G": [c.goal]}}
        for title, c in configs
    ]


def _map(title: str, config: RoomsConfig, marks: dict, note: str = "") -> dict:
    return {"title": title, "domain": grid_view(config), "marks": marks, "note": note}


_TILT_NOTES = {
    "towards": "east and south succeed with p = 0.9, north and west with 0.7; a failed move goes east",
    "against": "west and north succeed with p = 0.9, east and south with 0.7; a failed move goes west",
}

MAPS = {
    "pvf/fig-6.1": (
        "environment",
        "The three-rooms domain",
        lambda: [_map("three rooms, 11 × 30, doors at row 6 (reconstructed)", BASE, {"G": [BASE.goal]})],
    ),
    "pvf/fig-6.18": (
        "6.2",
        "Goal-transfer settings 1 and 2",
        lambda: [
            _map("setting 1: (11, 30) → (11, 1)", BASE, {"S": [(11, 30)], "T": [(11, 1)]}),
            _map("setting 2: (11, 30) → (6, 30)", BASE, {"S": [(11, 30)], "T": [(6, 30)]}),
        ],
    ),
    "pvf/fig-6.19": (
        "6.2",
        "Goal-transfer settings 3 and 4",
        lambda: [
            _map("setting 3: (11, 21) → (11, 20), reconstructed", BASE, {"S": [(11, 21)], "T": [(11, 20)]}),
            _map("setting 4: (11, 30) → (8, 27)", BASE, {"S": [(11, 30)], "T": [(8, 27)]}),
        ],
    ),
    "pvf/fig-6.20": (
        "6.2",
        "The 1-n setting: source (8, 27) and its nine targets",
        lambda: [
            _map(
                "setting 5: source S, targets t (including the source's own goal)",
                BASE,
                {"t": [g for g in BLOCK_TARGETS if g != (8, 27)], "S": [(8, 27)]},
            )
        ],
    ),
    "pvf/fig-6.36": (
        "6.3",
        "Domain-transfer sources (tilted grids), target the flat grid",
        lambda: [
            _map("source A: tilted towards the goal", TOWARDS, {"G": [(11, 30)]}, _TILT_NOTES["towards"]),
            _map("source B: tilted against the goal", AGAINST, {"G": [(11, 30)]}, _TILT_NOTES["against"]),
        ],
    ),
}

VALUES = {
    "pvf/fig-6.2": ("environment", "exact V*, goal (11, 30)", BASE),
    "pvf/fig-6.21": ("6.2", "exact V*, goal (11, 21) behind a wall (setting 3's source)", _rooms((11, 21))),
    "pvf/fig-6.23": ("6.2", "exact V*, goal (6, 30)", _rooms((6, 30))),
    "pvf/fig-6.25": ("6.2", "exact V*, goal (11, 20) on the other side of the wall", _rooms((11, 20))),
    "pvf/fig-6.27": ("6.2", "exact V*, goal (8, 27)", _rooms((8, 27))),
    "pvf/fig-6.37": ("6.3", "exact V* of the grid tilted towards the goal", TOWARDS),
    "pvf/fig-6.40": ("6.3", "exact V* of the grid tilted against the goal", AGAINST),
}

PVFS = {  # figure -> (experiment, how many PVFs)
    "pvf/fig-6.3": ("distance", 24),
    "pvf/fig-6.5": ("random-walk", 24),
    "pvf/fig-6.7": ("sa-domain", 6),
    "pvf/fig-6.9": ("sa-0.50", 6),
    "pvf/fig-6.12": ("averaged-0.10", 6),
    "pvf/fig-6.14": ("gamma-0.10", 6),
    "pvf/fig-6.38": ("tilt-towards", 3),
    "pvf/fig-6.41": ("tilt-against", 6),
    "pvf/fig-6.43": ("tilt-against-0.75", 6),
    "pvf/fig-6.46": ("tilt-against-0.10", 6),
}

LEARNED = {  # figure -> (experiment, target index)
    "pvf/fig-6.4": ("distance", 0),
    "pvf/fig-6.6": ("random-walk", 0),
    "pvf/fig-6.8": ("sa-domain", 0),
    "pvf/fig-6.10": ("sa-0.50", 0),
    "pvf/fig-6.11": ("sa-0.25", 0),
    "pvf/fig-6.13": ("averaged-0.10", 0),
    "pvf/fig-6.15": ("gamma-0.10", 0),
    "pvf/fig-6.16": ("gamma-0.10-k3", 0),
    "pvf/fig-6.17": ("gamma-0.10-directed", 0),
    "pvf/fig-6.22": ("goal-domain", 0),
    "pvf/fig-6.24": ("goal-domain", 1),
    "pvf/fig-6.26": ("goal-domain-wall", 0),
    "pvf/fig-6.28": ("goal-domain", 2),
    "pvf/fig-6.31": ("goal-policy-0.50", 0),
    "pvf/fig-6.32": ("goal-policy-0.30", 0),
    "pvf/fig-6.33": ("goal-policy-0.10", 0),
    "pvf/fig-6.39": ("tilt-towards", 0),
    "pvf/fig-6.42": ("tilt-against", 0),
    "pvf/fig-6.44": ("tilt-against-0.75", 0),
    "pvf/fig-6.45": ("tilt-against-0.50", 0),
    "pvf/fig-6.47": ("tilt-against-0.10", 0),
}

ONE_TO_N = {  # figure -> (experiment, panel: the curves or their moments)
    "pvf/fig-6.29": ("goal-domain-1n", "curves"),
    "pvf/fig-6.30": ("goal-domain-1n", "moments"),
    "pvf/fig-6.34": ("goal-policy-1n", "curves"),
    "pvf/fig-6.35": ("goal-policy-1n", "moments"),
}


def _notebook(id: str) -> str:
    section = EXPERIMENTS[id].section
    return NOTEBOOKS[section if section.startswith("6.1") else section[:3]]


@dataclass(frozen=True)
class ChainFigure:
    """Fig. 3.1: the path graph's smoothest Laplacian eigenvectors and the cosines they should equal."""

    vectors: np.ndarray
    eigenvalues: np.ndarray
    cosines: np.ndarray
    max_error: float


def chain_figure(profile: str | None = None, n: int = 50, k: int = 5) -> ChainFigure:
    """The first ``k`` eigenvectors of ``L = D - W`` on an ``n``-vertex path (sparse ``eigsh``) against
    ``cos(pi j (i + 1/2) / n)``, normalised, with eigenvalues ``2 - 2 cos(pi j / n)``."""
    from scipy import sparse

    del profile
    values, vectors = smoothest_eigenvectors(combinatorial_laplacian(sparse.csr_array(chain_adjacency(n))), k)
    i, j = np.arange(n)[:, None], np.arange(k)[None, :]
    cosines = np.cos(np.pi * j * (i + 0.5) / n)
    cosines /= np.linalg.norm(cosines, axis=0)
    cosines *= np.sign((cosines * vectors).sum(axis=0))
    error = max(
        np.abs(vectors - cosines).max(), np.abs(values - (2 - 2 * np.cos(np.pi * np.arange(k) / n))).max()
    )
    return ChainFigure(vectors, values, cosines, float(error))


# --- claims -----------------------------------------------------------------------------------------

NEAR_OPTIMAL = 0.9  # a final performance of at least 90% of the optimum counts as "near optimal"
POOR = 0.5  # below half of the optimum counts as "poor"
#: "Converges": at least this share of the seeds converge within LSPI's 16 iterations (a choice: the
#: spec, sec. 7 note, asks for converged-or-not within 16, not for the thesis's iteration counts).
CONVERGED_SHARE = 0.5
#: C15's "2-cycle": at least this share of the seeds end in a cycle of period two (a choice)
CYCLE_SHARE = 0.5
#: C11's "very similar" and C17's "as poor as": mean final/optimum within 0.1 of each other (a choice)
SIMILAR_RATIO = 0.1
#: C16's "almost all": poor on at least 7 of the 9 targets of the block (a choice)
ALMOST_ALL = 7


@dataclass(frozen=True)
class Outcome:
    """Per-seed outcome of one experiment on one target: converged?, final performance, optimum."""

    converged: np.ndarray  # (seeds,) bool
    final: np.ndarray  # (seeds,) final performance
    cycle: np.ndarray  # (seeds,) period of the final policies' cycle, 0 if none
    optimum: float

    @property
    def ratio(self) -> np.ndarray:
        return self.final / self.optimum

    def describe(self) -> str:
        return (
            f"converged {self.converged.sum()}/{len(self.converged)}; final {self.final.mean():.3f} "
            f"(optimum {self.optimum:.3f}, ratio {self.ratio.mean():.2f})"
        )


@dataclass(frozen=True)
class SummaryRow:
    """One line of a section's summary: the thesis's outcome and the reproduction's over seeds."""

    experiment: str
    goal: Cell
    thesis: str
    converged: int
    seeds: int
    iterations: float  # mean LSPI iteration of convergence over the converged seeds (nan if none)
    cycles: int  # seeds whose final policies cycle
    final: float
    final_low: float
    final_high: float
    optimum: float


def summary(ids: list[str], profile: str | None = None) -> list[SummaryRow]:
    """Convergence, final performance (mean and 95% t interval over seeds) of experiments."""
    rows = []
    for id in ids:
        for target in range(len(EXPERIMENTS[id].targets)):
            o = outcome(id, target, profile)
            at = np.array([r.targets[target].converged_at for r in runs(id, profile)])
            mean, low, high = mean_ci(o.final)
            rows.append(
                SummaryRow(
                    experiment=id,
                    goal=EXPERIMENTS[id].targets[target].goal,
                    thesis=THESIS_OUTCOMES.get((id, target), ""),
                    converged=int(o.converged.sum()),
                    seeds=len(o.converged),
                    iterations=float(at[at > 0].mean()) if (at > 0).any() else float("nan"),
                    cycles=int((o.cycle > 0).sum()),
                    final=float(mean),
                    final_low=float(low),
                    final_high=float(high),
                    optimum=o.optimum,
                )
            )
    return rows


def outcome(id: str, target: int = 0, profile: str | None = None) -> Outcome:
    results = [run.targets[target] for run in runs(id, profile)]
    return Outcome(
        np.array([r.converged_at > 0 for r in results]),
        np.array([r.curve[-1] for r in results]),
        np.array([r.cycle for r in results]),
        results[0].optimum,
    )


class MeanRules:
    """The parts of a claim as truth values from means over seeds, with no margin: the reading the
    ablation of :mod:`thesis_lib.pvf.ablation` asks of every variant on its few seeds."""

    combine = staticmethod(lambda *parts: all(parts))

    @staticmethod
    def converges(o: Outcome) -> bool:
        """At least :data:`CONVERGED_SHARE` of the seeds converged within LSPI's 16 iterations."""
        return bool(o.converged.mean() >= CONVERGED_SHARE)

    @staticmethod
    def stuck(o: Outcome) -> bool:
        return not MeanRules.converges(o)

    @staticmethod
    def near(o: Outcome) -> bool:
        return bool(o.ratio.mean() >= NEAR_OPTIMAL)

    @staticmethod
    def poor(o: Outcome) -> bool:
        return bool(o.ratio.mean() < POOR)

    @staticmethod
    def cycles(o: Outcome) -> bool:
        """At least :data:`CYCLE_SHARE` of the seeds end in a cycle of period two."""
        return bool((o.cycle == 2).mean() >= CYCLE_SHARE)

    @staticmethod
    def above(a: np.ndarray, b: np.ndarray) -> bool:
        return bool(a.mean() > b.mean())

    @staticmethod
    def below(a: np.ndarray, b: np.ndarray) -> bool:
        return bool(a.mean() < b.mean())

    @staticmethod
    def not_above(a: np.ndarray, b: np.ndarray) -> bool:
        return bool(a.mean() <= b.mean())

    @staticmethod
    def at_least_as(a: np.ndarray, b: np.ndarray) -> bool:
        return bool(a.mean() >= b.mean())

    @staticmethod
    def within(a: np.ndarray, b: np.ndarray, margin: float) -> bool:
        return bool(abs(a.mean() - b.mean()) <= margin)

    @staticmethod
    def at_least(parts, k: int) -> bool:
        return bool(sum(parts) >= k)


class IntervalRules:
    """The parts of a claim as verdicts with the training seed as the unit (the ledger's reading): a
    share of seeds by its Wilson interval over seeds, a mean by its t interval, an ordering by the
    Welch-Hsu interval of the difference (:mod:`thesis_lib.core.claims`' one rule)."""

    combine = staticmethod(all_of)

    @staticmethod
    def converges(o: Outcome) -> Verdict:
        return interval_verdict(share_interval(o.converged), size=CONVERGED_SHARE)

    @staticmethod
    def stuck(o: Outcome) -> Verdict:
        return interval_verdict(share_interval(o.converged), size=CONVERGED_SHARE, direction=-1)

    @staticmethod
    def near(o: Outcome) -> Verdict:
        return interval_verdict(seed_interval(o.ratio), size=NEAR_OPTIMAL)

    @staticmethod
    def poor(o: Outcome) -> Verdict:
        return interval_verdict(seed_interval(o.ratio), size=POOR, direction=-1)

    @staticmethod
    def cycles(o: Outcome) -> Verdict:
        return interval_verdict(share_interval(o.cycle == 2), size=CYCLE_SHARE)

    @staticmethod
    def above(a: np.ndarray, b: np.ndarray) -> Verdict:
        return interval_verdict(welch_interval(a, b))

    @staticmethod
    def below(a: np.ndarray, b: np.ndarray) -> Verdict:
        return interval_verdict(welch_interval(a, b), direction=-1)

    not_above = below  # "at most": only a difference wholly below 0 confirms it
    at_least_as = above  # "at least": only a difference wholly above 0 confirms it

    @staticmethod
    def within(a: np.ndarray, b: np.ndarray, margin: float) -> Verdict:
        return within_verdict(welch_interval(a, b), margin)

    @staticmethod
    def at_least(parts, k: int) -> Verdict:
        return at_least_verdict(list(parts), k)


Getter = Callable[[str, int], Outcome]


def claim_parts(rules=MeanRules) -> dict[str, Callable[[Getter], tuple]]:
    """Claims C5-C21 as conjunctions of checks on per-experiment outcomes (one value per seed).

    Each maps ``get(experiment, target) -> Outcome`` to its parts, judged by ``rules``:
    :class:`MeanRules` (truth values from means over seeds, the ablation's) or :class:`IntervalRules`
    (verdicts by intervals over seeds, the ledger's). The same functions judge the headline runs and
    every variant of the ablation.
    """

    def fin(get: Getter, id: str, target: int = 0) -> np.ndarray:
        return get(id, target).final

    def ratio(get: Getter, id: str, target: int = 0) -> np.ndarray:
        return get(id, target).ratio

    def block_ratio(get: Getter, id: str) -> np.ndarray:  # per seed, the mean over the nine targets
        return np.mean([ratio(get, id, t) for t in range(len(BLOCK_TARGETS))], axis=0)

    r = rules
    return {
        "C5": lambda g: (
            r.converges(g("sa-domain", 0)),
            r.near(g("sa-domain", 0)),
            r.combine(
                r.above(fin(g, "sa-domain"), fin(g, "distance")),
                r.above(fin(g, "sa-domain"), fin(g, "random-walk")),
            ),
        ),
        "C6": lambda g: (r.converges(g("sa-0.50", 0)), r.not_above(fin(g, "sa-0.50"), fin(g, "sa-domain"))),
        "C7": lambda g: (r.stuck(g("sa-0.25", 0)), r.below(fin(g, "sa-0.25"), fin(g, "sa-0.50"))),
        "C8": lambda g: (r.stuck(g("averaged-0.10", 0)), r.above(fin(g, "averaged-0.10"), fin(g, "sa-0.25"))),
        "C9": lambda g: (
            r.converges(g("gamma-0.10", 0)),
            r.near(g("gamma-0.10", 0)),
            r.combine(
                *(
                    r.at_least_as(fin(g, "gamma-0.10"), fin(g, i))
                    for i in ("sa-0.50", "sa-0.25", "averaged-0.10")
                )
            ),
        ),
        "C10": lambda g: (r.near(g("gamma-0.10-k3", 0)),),
        "C11": lambda g: (r.within(ratio(g, "gamma-0.10-directed"), ratio(g, "gamma-0.10"), SIMILAR_RATIO),),
        "C12": lambda g: (r.converges(g("goal-domain", 0)), r.near(g("goal-domain", 0))),
        "C13": lambda g: (r.converges(g("goal-domain", 1)), r.near(g("goal-domain", 1))),
        "C14": lambda g: (
            r.stuck(g("goal-domain-wall", 0)),
            r.combine(
                r.below(ratio(g, "goal-domain-wall"), ratio(g, "goal-domain", 0)),
                r.below(ratio(g, "goal-domain-wall"), ratio(g, "goal-domain", 1)),
            ),
        ),
        "C15": lambda g: (
            r.stuck(g("goal-domain", 2)),
            r.cycles(g("goal-domain", 2)),
            r.poor(g("goal-domain", 2)),
            r.below(ratio(g, "goal-domain", 2), ratio(g, "goal-domain", 1)),
        ),
        "C16": lambda g: (
            r.at_least([r.poor(g("goal-domain-1n", t)) for t in range(len(BLOCK_TARGETS))], ALMOST_ALL),
        ),
        "C17": lambda g: (
            r.within(ratio(g, "goal-policy-0.50"), ratio(g, "goal-domain", 2), SIMILAR_RATIO),
            r.combine(
                r.above(ratio(g, "goal-policy-0.30"), ratio(g, "goal-policy-0.50")),
                r.above(ratio(g, "goal-policy-0.30"), ratio(g, "goal-domain", 2)),
            ),
            r.below(ratio(g, "goal-policy-0.10"), ratio(g, "goal-policy-0.30")),
        ),
        "C18": lambda g: (r.above(block_ratio(g, "goal-policy-1n"), block_ratio(g, "goal-domain-1n")),),
        "C19": lambda g: (r.converges(g("tilt-towards", 0)), r.near(g("tilt-towards", 0))),
        "C20": lambda g: (r.converges(g("tilt-against", 0)), r.poor(g("tilt-against", 0))),
        "C21": lambda g: (
            r.combine(
                r.above(ratio(g, "tilt-against-0.50"), ratio(g, "tilt-against-0.75")),
                r.above(ratio(g, "tilt-against-0.10"), ratio(g, "tilt-against-0.50")),
            ),
            r.near(g("tilt-against-0.10", 0)),
        ),
    }


def claim_predicates() -> dict[str, Callable[[Getter], bool]]:
    """Each claim of :func:`claim_parts` as one truth value under :class:`MeanRules` (every part holds)."""
    return {cid: (lambda get, parts=parts: all(parts(get))) for cid, parts in claim_parts().items()}


#: Claim statements (spec sec. 7), thesis sources and values, in the ledger's order.
CLAIM_TEXT: dict[str, tuple[str, str, str | None]] = {
    "C1": (
        "The optimal policy's performance is about 0.075 for goals (11, 30) and (11, 1), 0.092 for (6, 30), "
        "0.105 for (8, 27), 0.089 for setting 3 and 0.098-0.111 over the 3 × 3 block (±0.005)",
        "Figs 6.4, 6.22-6.29",
        "0.075 / 0.092 / 0.105 / 0.089 / 0.098-0.111",
    ),
    "C2": (
        "V* is discontinuous across the walls away from the doors; a goal beside a wall or in the room's "
        "interior gives a less smooth V*",
        "Figs 6.2, 6.21, 6.25, 6.27",
        None,
    ),
    "C3": (
        "Euclidean-distance graph: LSPI does not converge in 16 iterations and V̂ is nearly flat",
        "Fig. 6.4",
        "no convergence",
    ),
    "C4": ("Random-walk state graph: LSPI does not converge in 16 iterations", "Fig. 6.6", "no convergence"),
    "C5": (
        "Domain state-action graph: LSPI converges, near-optimal, best of the three domain graphs",
        "Fig. 6.8",
        "converged at 14",
    ),
    "C6": (
        "Policy SA graph ε = 0.5: converges, slightly below the domain SA graph",
        "Fig. 6.10",
        "converged at 13",
    ),
    "C7": ("Policy SA graph ε = 0.25: no convergence, worse than ε = 0.5", "Fig. 6.11", "no convergence"),
    "C8": (
        "Averaged SA graph ε = 0.1: no convergence, but much better than ε = 0.25",
        "Fig. 6.13",
        "no convergence",
    ),
    "C9": (
        "Discounted SA graph ε = 0.1, k = 24: converges, near-optimal, the best policy graph",
        "Fig. 6.15",
        "converged at 10",
    ),
    "C10": ("Discounted SA graph ε = 0.1 with only k = 3 PVFs: still near-optimal", "Fig. 6.16", None),
    "C11": (
        "Directed and undirected Laplacians give very similar results (discounted SA graph, ε = 0.1)",
        "Fig. 6.17",
        None,
    ),
    "C12": ("Domain PVFs, goal (11, 30) → (11, 1): converges, near-optimal", "Fig. 6.22", "converged at 7"),
    "C13": ("Domain PVFs, goal (11, 30) → (6, 30): converges, near-optimal", "Fig. 6.24", "converged at 11"),
    "C14": (
        "Domain PVFs, goal across a wall (setting 3): no convergence, worse than settings 1 and 2",
        "Fig. 6.26",
        "no convergence",
    ),
    "C15": (
        "Domain PVFs, goal (11, 30) → (8, 27): no convergence, a 2-cycle, very poor, worse than setting 2",
        "Fig. 6.28",
        "no convergence, oscillating",
    ),
    "C16": (
        "Domain PVFs from (8, 27) on the nine neighbouring goals: poor on almost all",
        "Figs 6.29-6.30",
        None,
    ),
    "C17": (
        "Policy PVFs (11, 30) → (8, 27): ε = 0.5 as poor as domain PVFs, ε = 0.3 better than both, "
        "ε = 0.1 worse than 0.3",
        "Figs 6.31-6.33",
        None,
    ),
    "C18": (
        "Policy PVFs (ε = 0.25) on the nine targets: mean performance above the domain PVFs'",
        "Figs 6.35 vs 6.30",
        None,
    ),
    "C19": (
        "Domain PVFs (k = 3) from the grid tilted towards the goal: converge, near-optimal on the flat grid",
        "Fig. 6.39",
        "converged at 4",
    ),
    "C20": (
        "Domain PVFs (k = 6) from the grid tilted against the goal: converge to a poor solution",
        "Fig. 6.42",
        "converged at 6",
    ),
    "C21": (
        "Policy PVFs from the grid tilted against the goal improve as ε falls: 0.75 < 0.5 < 0.1, "
        "and ε = 0.1 is near-optimal",
        "Figs 6.44-6.47",
        "converged at 11 / 8 / –",
    ),
    "C22": (
        "P and I − P have the same eigenvectors, so the random walk's largest and the Laplacian's "
        "smallest coincide",
        "sec. 5.2.2",
        None,
    ),
    "C23": (
        "With t = 1 and W = GGᵀ the policy SA graph's normalized Laplacian does not depend on ε "
        "(implied, spec A6)",
        "spec A6",
        None,
    ),
    "C24": (
        "Directed and undirected Laplacians give similar PVFs on the flat domain with ε = 1",
        "sec. 6.1.3",
        None,
    ),
    "C25": (
        "Petrik's decomposition V = Σ c_j/(1 − γη_j) x_j holds exactly for a diagonalizable P",
        "sec. 5.2.2",
        None,
    ),
}


@dataclass(frozen=True)
class StructuralChecks:
    """Numerical checks of C22-C25 on small random problems and on the domain's own graph."""

    p_vs_laplacian: float  # C22: max |eigvec(P) - eigvec(I - P)| up to sign
    epsilon_independence: float  # C23: max |L(eps=0.1) - L(eps=0.9)|, t = 1, GGᵀ
    directed_subspace: float  # C24: sine of the largest principal angle between the two k-PVF subspaces
    petrik: float  # C25: max |V - Σ c_j/(1 - γ η_j) x_j|


def structural_checks(profile: str | None = None) -> StructuralChecks:
    """C22-C25. C24 uses the headline seed's random walk in the flat domain and k = 24."""
    from scipy.linalg import subspace_angles

    rng = np.random.default_rng(BASE_SEED)
    W = rng.random((12, 12))
    P = (W + W.T) / (W + W.T).sum(axis=1, keepdims=True)  # a reversible walk: real, distinct eigenvalues
    values, vectors = np.linalg.eig(P)
    values_l, vectors_l = np.linalg.eig(np.eye(12) - P)
    order, order_l = np.argsort(-values.real), np.argsort(values_l.real)
    v, vl = vectors[:, order], vectors_l[:, order_l]
    p_gap = float(np.max(np.minimum(np.abs(v - vl), np.abs(v + vl)).max(axis=0)))
    p_gap = max(p_gap, float(np.max(np.abs((1 - values[order]) - values_l[order_l]))))

    T = rng.random((6, 3, 6)) ** 4
    T /= T.sum(axis=2, keepdims=True)
    policy = rng.integers(0, 3, size=6)
    lap = [
        laplacians.normalized_laplacian(
            graphs.symmetrize(graphs.state_action_chain(T, graphs.epsilon_greedy(policy, eps, 3)), "prod")
        )
        for eps in (0.1, 0.9)
    ]

    gamma = 0.9
    values, x = np.linalg.eig(P)
    r = rng.random(12)
    c = np.linalg.solve(x, r)
    V = np.linalg.solve(np.eye(12) - gamma * P, r)
    petrik = float(np.max(np.abs(V - (x * (c / (1 - gamma * values))).sum(axis=1).real)))

    exp = experiment("goal-domain", profile)
    domain = three_rooms(exp.source)
    samples = random_walk(domain, exp.episodes, exp.steps, spawn_seeds(seeds(profile)[0], 1)[0])
    bases = [
        extract_pvfs(
            dataclasses.replace(exp.pvf, operator=operator),
            n_states=domain.n_states,
            n_actions=domain.n_actions,
            s=samples.s,
            a=samples.a,
            s_next=samples.s_next,
            r=samples.r,
            goal=domain.goal_state,
            cells=domain.cells,
        )
        for operator in ("normalized", "directed_normalized")
    ]
    angle = float(np.sin(subspace_angles(bases[0].vectors, bases[1].vectors).max()))
    return StructuralChecks(p_gap, float(np.max(np.abs(lap[0] - lap[1]))), angle, petrik)


def _wall_jumps(values: np.ndarray, domain) -> tuple[float, float]:
    """Mean |ΔV| across blocked interior east-west neighbours and across open neighbours."""
    n_cols = domain.config.n_cols
    blocked, opened = [], []
    for s, (row, col) in enumerate(domain.cells):
        if col < n_cols:
            (blocked if domain.blocked[s, 3] else opened).append(abs(values[s] - values[s + 1]))
    return float(np.mean(blocked)), float(np.mean(opened))


def topology_pvfs(domain, k: int = 24) -> np.ndarray:
    """The ``k`` smoothest eigenvectors of the normalized Laplacian of the grid's own adjacency
    (open moves, walls cut), the ideal domain PVFs without sampling."""
    W = (domain.dynamics > 0).any(axis=1).astype(float)
    np.fill_diagonal(W, 0.0)
    return smoothest_eigenvectors(normalized_laplacian(np.maximum(W, W.T)), k)[1]


def projection_residual(values: np.ndarray, domain, k: int = 24) -> float:
    """``||V - Pi V|| / ||V||`` for the projection on the grid's first ``k`` topology PVFs (claim C2):
    how much of a value function is too rough for them."""
    basis = topology_pvfs(domain, k)
    fitted = basis @ np.linalg.lstsq(basis, values, rcond=None)[0]
    return float(np.linalg.norm(values - fitted) / np.linalg.norm(values))


# --- Table 6.1 and the transfer objectives ---------------------------------------------------------------

#: Table 6.1 of the thesis in this book's words, each row with the experiment that stands for it.
TABLE_6_1: list[tuple[str, str, str, str, list[str]]] = [
    (
        "distance",
        "domain-specific closeness of states",
        "good if a distance for the domain is given",
        "a distance must be hand-made for every domain",
        ["distance"],
    ),
    (
        "random walk",
        "the transition dynamics",
        "follows discontinuities such as walls; small",
        "the learned value function is not optimal; goal transfer only",
        ["random-walk"],
    ),
    (
        "state-action",
        "the graph closest to the transition model",
        "good approximations with domain PVFs",
        "very large",
        ["sa-domain"],
    ),
    (
        "policy state-action",
        "a trade-off between the model and the captured policy",
        "good when the policy's influence is low",
        "bad when the policy's influence is high; too large",
        ["sa-0.50", "sa-0.25"],
    ),
    (
        "averaged and discounted state-action",
        "long-run, task-specific closeness of states",
        "good results with drastically fewer PVFs",
        "no immediate meaning; too large",
        ["averaged-0.10", "gamma-0.10", "gamma-0.10-k3"],
    ),
]


@dataclass(frozen=True)
class Table61Row:
    graph: str
    meaning: str
    advantages: str
    disadvantages: str
    measured: str


def table_6_1(profile: str | None = None) -> list[Table61Row]:
    """Table 6.1 with a measured column: convergence and final performance / optimum over seeds."""
    rows = []
    for graph, meaning, advantages, disadvantages, ids in TABLE_6_1:
        measured = "; ".join(
            f"{id}: {o.converged.sum()}/{len(o.converged)} converged, {o.ratio.mean():.2f} of optimal"
            for id, o in ((id, outcome(id, 0, profile)) for id in ids)
        )
        rows.append(Table61Row(graph, meaning, advantages, disadvantages, measured))
    return rows


@dataclass(frozen=True)
class ObjectivesFigure:
    """Figs 4.4-4.7 measured: transfer curves against baselines, with the three objectives' metrics."""

    panels: list[dict]


def _mean_curve(id: str, profile: str | None, targets: range | None = None) -> tuple[np.ndarray, float]:
    all_runs = runs(id, profile)
    targets = targets or range(len(all_runs[0].targets))
    curves = np.array([[run.targets[t].curve for t in targets] for run in all_runs])
    return curves.mean(axis=(0, 1)), float(np.mean([all_runs[0].targets[t].optimum for t in targets]))


def objectives(profile: str | None = None) -> ObjectivesFigure:
    """The thesis's three transfer objectives (ch. 4) measured on its own experiments (spec sec. 2.11):
    each panel a transfer curve (policy PVFs) against its baseline (domain PVFs), means over seeds."""
    pairs = [
        (
            "goal transfer (11, 30) → (8, 27)",
            "goal-policy-0.30",
            "policy PVFs ε = 0.3",
            ("goal-domain", range(2, 3)),
            "domain PVFs",
        ),
        (
            "1-n goal transfer from (8, 27)",
            "goal-policy-1n",
            "policy PVFs ε = 0.25",
            ("goal-domain-1n", None),
            "domain PVFs",
        ),
        (
            "domain transfer from the grid tilted against the goal",
            "tilt-against-0.10",
            "policy PVFs ε = 0.1",
            ("tilt-against", None),
            "domain PVFs",
        ),
    ]
    panels = []
    for title, transfer_id, transfer_label, (baseline_id, targets), baseline_label in pairs:
        transfer, optimum = _mean_curve(transfer_id, profile)
        baseline, _ = _mean_curve(baseline_id, profile, targets)
        panels.append(
            {
                "title": title,
                "transfer": transfer,
                "baseline": baseline,
                "optimum": optimum,
                "transfer_label": transfer_label,
                "baseline_label": baseline_label,
                "metrics": transfer_metrics(transfer, baseline, optimum),
            }
        )
    return ObjectivesFigure(panels)
