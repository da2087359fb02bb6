"""The figures of Part III: id, title and the notebook that shows each.

Declared here, apart from the code that computes and draws them, so that ``python -m thesis_lib list``
reads them without importing the Part; :mod:`thesis_lib.highway.plots` registers the same ids with
their compute and plot functions (a test keeps the two equal).
"""

from thesis_lib.core.registry import Declared

FIGURES: tuple[Declared, ...] = (
    Declared(
        "highway/baselines",
        "DeepTraffic baselines: per-run mean speed of fixed policies",
        "notebooks/highway/deeptraffic.md",
    ),
    Declared(
        "highway/fig-5.5",
        "FQI with extra-trees: mean speed over iterations, batches R and E",
        "notebooks/highway/fqi_experiments.md",
    ),
    Declared(
        "highway/fig-5.6",
        "Reward distributions of batch R and batch E",
        "notebooks/highway/fqi_experiments.md",
    ),
    Declared(
        "highway/fqi-bound",
        "FQI iterates against the bound of eq. 3.5, and their successive gaps",
        "notebooks/highway/fqi_experiments.md",
    ),
    Declared(
        "highway/dqn-learning-curve",
        "DT-DQN on DeepTraffic: mean speed against transitions",
        "notebooks/highway/dqn.md",
    ),
    Declared("highway/fig-5.3", "The DQN network, drawn from the model", "notebooks/highway/dqn.md"),
    Declared(
        "highway/data-efficiency",
        "FQI against DQN at equal numbers of transitions",
        "notebooks/highway/conclusions.md",
    ),
    Declared(
        "highway/tree-families",
        "FQI with each tree family: convergence and performance",
        "notebooks/highway/fqi_trees.md",
    ),
    Declared(
        "highway/fvi-gordon",
        "Fitted value iteration with an averager and with least squares",
        "notebooks/highway/fqi_trees.md",
    ),
    Declared(
        "highway/fig-3.1",
        "A regression tree: the partition of the input space and the tree",
        "notebooks/highway/fqi_trees.md",
    ),
    Declared("highway/fig-5.1", "The DeepTraffic road, re-implemented", "notebooks/highway/deeptraffic.md"),
    Declared(
        "highway/fig-5.2", "The safety system and the perception grid", "notebooks/highway/deeptraffic.md"
    ),
    Declared(
        "highway/fig-5.4",
        "The relative grid of the FQI input (reconstructed)",
        "notebooks/highway/fqi_experiments.md",
    ),
    Declared(
        "highway/highway-env",
        "The cross-check: the same learners on highway-env and DeepTraffic",
        "notebooks/highway/highway_env.md",
    ),
    Declared(
        "highway/thesis-scale",
        "FQI at the book's scale against the stored thesis-scale run",
        "notebooks/highway/fqi_experiments.md",
    ),
    Declared(
        "highway/fig-5.5-seeds",
        "Fig 5.5 under three seeds of the whole experiment",
        "notebooks/highway/fqi_experiments.md",
    ),
    Declared(
        "highway/clones",
        "DeepTraffic with clones of the ego (otherAgents)",
        "notebooks/highway/deeptraffic.md",
    ),
)

#: The Part's title in the book, and the claims the results overview (book/overview.md) lists
#: for it: the ones a reader of the thesis would ask about first.
TITLE = "Part III: batch RL for highway driving (thesis 002)"
HEADLINE_CLAIMS: tuple[str, ...] = ("C1", "C2", "C4", "C14", "C15")

#: The notebook that shows this Part's claims ledger (:mod:`thesis_lib.highway.ledger`).
LEDGER_NOTEBOOK = "notebooks/highway/conclusions.md"

#: Stored reference runs of this Part: name -> the module that registers it.
STORED: dict[str, str] = {
    "highway-thesis-scale": "thesis_lib.highway.scale",
    "highway-book-seeds": "thesis_lib.highway.scale",
}
