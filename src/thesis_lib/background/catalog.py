"""The figures of the Background chapter: id, title and the notebook that shows each.

Declared here, apart from the code that computes and draws them, so that ``python -m thesis_lib list``
reads them without importing the Part; :mod:`thesis_lib.background.plots` registers the same ids with
their compute and plot functions (a test keeps the two equal).
"""

from thesis_lib.core.registry import Declared

FIGURES: tuple[Declared, ...] = (
    Declared(
        "background/vi-vs-pi",
        "Value error of value iteration and policy iteration on random MDPs",
        "notebooks/background/mdp_experiments.md",
    ),
    Declared(
        "background/td-learning-curves",
        "SARSA and Q-learning on a slippery grid world: error against the exact solution",
        "notebooks/background/mdp_experiments.md",
    ),
    Declared(
        "background/greedy-policy",
        "The optimal values and policy of the grid world, and the policies SARSA and Q-learning learned",
        "notebooks/background/mdp_experiments.md",
    ),
)

#: The Part's title in the book, and the claims the results overview (book/overview.md) lists
#: for it: the ones a reader of the thesis would ask about first.
TITLE = "Background"
HEADLINE_CLAIMS: tuple[str, ...] = ("background/C9", "background/C11")

#: The notebook that shows this Part's claims ledger (:mod:`thesis_lib.background.ledger`).
LEDGER_NOTEBOOK = "notebooks/background/mdp_experiments.md"

#: Stored reference runs of this Part: name -> the module that registers it.
STORED: dict[str, str] = {}
