"""The figures of Part I: id, title and the notebook that shows each.

Declared here, apart from the code that computes and draws them, so that ``python -m thesis_lib list``
reads them without importing the Part; :mod:`thesis_lib.pvf.plots` registers the same ids with
their compute and plot functions (a test keeps the two equal).
"""

from thesis_lib.core.registry import Declared

FIGURES: tuple[Declared, ...] = (
    Declared("pvf/fig-3.1", "Eigenvectors of the chain graph's Laplacian", "notebooks/pvf/environment.md"),
    Declared("pvf/fig-6.1", "The three-rooms domain", "notebooks/pvf/environment.md"),
    Declared("pvf/fig-6.18", "Goal-transfer settings 1 and 2", "notebooks/pvf/goal_transfer.md"),
    Declared("pvf/fig-6.19", "Goal-transfer settings 3 and 4", "notebooks/pvf/goal_transfer.md"),
    Declared(
        "pvf/fig-6.20",
        "The 1-n setting: source (8, 27) and its nine targets",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.36",
        "Domain-transfer sources (tilted grids), target the flat grid",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared("pvf/fig-6.2", "exact V*, goal (11, 30)", "notebooks/pvf/environment.md"),
    Declared(
        "pvf/fig-6.21",
        "exact V*, goal (11, 21) behind a wall (setting 3's source)",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared("pvf/fig-6.23", "exact V*, goal (6, 30)", "notebooks/pvf/goal_transfer.md"),
    Declared(
        "pvf/fig-6.25",
        "exact V*, goal (11, 20) on the other side of the wall",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared("pvf/fig-6.27", "exact V*, goal (8, 27)", "notebooks/pvf/goal_transfer.md"),
    Declared(
        "pvf/fig-6.37", "exact V* of the grid tilted towards the goal", "notebooks/pvf/domain_transfer.md"
    ),
    Declared(
        "pvf/fig-6.40", "exact V* of the grid tilted against the goal", "notebooks/pvf/domain_transfer.md"
    ),
    Declared(
        "pvf/fig-6.3", "PVFs: Euclidean-distance graph (Alg. 6), state PVFs", "notebooks/pvf/graphs_domain.md"
    ),
    Declared("pvf/fig-6.5", "PVFs: random-walk graph (Alg. 7), state PVFs", "notebooks/pvf/graphs_domain.md"),
    Declared("pvf/fig-6.7", "PVFs: state-action graph, ε = 1 (t = 10)", "notebooks/pvf/graphs_domain.md"),
    Declared(
        "pvf/fig-6.9", "PVFs: policy state-action graph, ε = 0.5 (t = 10)", "notebooks/pvf/graphs_policy.md"
    ),
    Declared(
        "pvf/fig-6.12",
        "PVFs: averaged state-action graph (Alg. 11), ε = 0.1",
        "notebooks/pvf/graphs_policy.md",
    ),
    Declared(
        "pvf/fig-6.14",
        "PVFs: discounted state-action graph (Alg. 13), ε = 0.1",
        "notebooks/pvf/graphs_policy.md",
    ),
    Declared(
        "pvf/fig-6.38",
        "PVFs: domain PVFs (k = 3) from the grid tilted towards the goal",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.41",
        "PVFs: domain PVFs (k = 6) from the grid tilted against the goal",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.43",
        "PVFs: policy PVFs ε = 0.75 (k = 6), tilted against",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.46",
        "PVFs: policy PVFs ε = 0.1 (k = 6), tilted against",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.4",
        "Learned V̂ and LSPI performance: Euclidean-distance graph (Alg. 6), state PVFs",
        "notebooks/pvf/graphs_domain.md",
    ),
    Declared(
        "pvf/fig-6.6",
        "Learned V̂ and LSPI performance: random-walk graph (Alg. 7), state PVFs",
        "notebooks/pvf/graphs_domain.md",
    ),
    Declared(
        "pvf/fig-6.8",
        "Learned V̂ and LSPI performance: state-action graph, ε = 1 (t = 10)",
        "notebooks/pvf/graphs_domain.md",
    ),
    Declared(
        "pvf/fig-6.10",
        "Learned V̂ and LSPI performance: policy state-action graph, ε = 0.5 (t = 10)",
        "notebooks/pvf/graphs_policy.md",
    ),
    Declared(
        "pvf/fig-6.11",
        "Learned V̂ and LSPI performance: policy state-action graph, ε = 0.25 (t = 10)",
        "notebooks/pvf/graphs_policy.md",
    ),
    Declared(
        "pvf/fig-6.13",
        "Learned V̂ and LSPI performance: averaged state-action graph (Alg. 11), ε = 0.1",
        "notebooks/pvf/graphs_policy.md",
    ),
    Declared(
        "pvf/fig-6.15",
        "Learned V̂ and LSPI performance: discounted state-action graph (Alg. 13), ε = 0.1",
        "notebooks/pvf/graphs_policy.md",
    ),
    Declared(
        "pvf/fig-6.16",
        "Learned V̂ and LSPI performance: discounted state-action graph, ε = 0.1, k = 3",
        "notebooks/pvf/graphs_policy.md",
    ),
    Declared(
        "pvf/fig-6.17",
        "Learned V̂ and LSPI performance: discounted state-action graph, ε = 0.1, directed Laplacian",
        "notebooks/pvf/graphs_policy.md",
    ),
    Declared(
        "pvf/fig-6.22",
        "Learned V̂ and LSPI performance: domain PVFs from goal (11, 30)",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.24",
        "Learned V̂ and LSPI performance: domain PVFs from goal (11, 30)",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.26",
        "Learned V̂ and LSPI performance: domain PVFs, goal behind a wall (11, 21) → (11, 20)",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.28",
        "Learned V̂ and LSPI performance: domain PVFs from goal (11, 30)",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.31",
        "Learned V̂ and LSPI performance: policy PVFs ε = 0.5, (11, 30) → (8, 27)",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.32",
        "Learned V̂ and LSPI performance: policy PVFs ε = 0.3, (11, 30) → (8, 27)",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.33",
        "Learned V̂ and LSPI performance: policy PVFs ε = 0.1, (11, 30) → (8, 27)",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.39",
        "Learned V̂ and LSPI performance: domain PVFs (k = 3) from the grid tilted towards the goal",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.42",
        "Learned V̂ and LSPI performance: domain PVFs (k = 6) from the grid tilted against the goal",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.44",
        "Learned V̂ and LSPI performance: policy PVFs ε = 0.75 (k = 6), tilted against",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.45",
        "Learned V̂ and LSPI performance: policy PVFs ε = 0.5 (k = 6), tilted against",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.47",
        "Learned V̂ and LSPI performance: policy PVFs ε = 0.1 (k = 6), tilted against",
        "notebooks/pvf/domain_transfer.md",
    ),
    Declared(
        "pvf/fig-6.29",
        "1-n transfer: domain PVFs from (8, 27), nine targets",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.30",
        "1-n transfer: domain PVFs from (8, 27), nine targets",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.34",
        "1-n transfer: policy PVFs ε = 0.25 from (8, 27), nine targets",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared(
        "pvf/fig-6.35",
        "1-n transfer: policy PVFs ε = 0.25 from (8, 27), nine targets",
        "notebooks/pvf/goal_transfer.md",
    ),
    Declared("pvf/objectives", "The three transfer objectives, measured", "notebooks/pvf/conclusions.md"),
    Declared(
        "pvf/ablation",
        "Claims C5, C8-C21 under the unstated choices (the ablation)",
        "notebooks/pvf/ablation.md",
    ),
    Declared(
        "pvf/ablation-performance",
        "Final performance / optimum of every ablated experiment",
        "notebooks/pvf/ablation.md",
    ),
    Declared(
        "pvf/ablation-seeds",
        "What the ablation's fewer seeds change in its verdicts",
        "notebooks/pvf/ablation.md",
    ),
    Declared(
        "pvf/scaling",
        "PVF extraction cost against grid size: sparse eigsh vs dense eigh",
        "notebooks/pvf/beyond.md",
    ),
    Declared(
        "pvf/larger-domain", "Transfer in a larger domain (5 rooms, 11 × 50)", "notebooks/pvf/beyond.md"
    ),
)

#: The Part's title in the book, and the claims the results overview (book/overview.md) lists
#: for it: the ones a reader of the thesis would ask about first.
TITLE = "Part I: proto-value functions (thesis 000)"
HEADLINE_CLAIMS: tuple[str, ...] = ("C1", "C5", "C9", "C12", "C15", "C18")

#: The notebook that shows this Part's claims ledger (:mod:`thesis_lib.pvf.ledger`).
LEDGER_NOTEBOOK = "notebooks/pvf/conclusions.md"

#: Stored reference runs of this Part: name -> the module that registers it.
STORED: dict[str, str] = {}
