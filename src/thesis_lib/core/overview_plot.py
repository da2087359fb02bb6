"""The results overview's figure: each Part's claims as one bar, split by verdict (a row that repeats
another Part's counted once; checks of the code left out)."""

from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.ticker import MaxNLocator

from thesis_lib.core.claims import Summary, Verdict
from thesis_lib.core.style import use_style

#: One colour per verdict, from the book's colour-blind-safe cycle (Okabe-Ito): green holds, orange
#: partly, red fails, blue cannot decide, purple needs more seeds, grey has nothing to test.
VERDICT_COLOURS = {
    Verdict.CONFIRMED: "#009E73",
    Verdict.PARTLY: "#E69F00",
    Verdict.REFUTED: "#D55E00",
    Verdict.INCONCLUSIVE: "#56B4E9",
    Verdict.UNDERPOWERED: "#CC79A7",
    Verdict.NOT_TESTABLE: "#BBBBBB",
}


def plot_verdict_counts(summary: Summary) -> plt.Figure:
    """A horizontal bar per Part (the book's order, top to bottom), its segments the claims of each
    verdict, labelled with their counts."""
    use_style()
    titles = list(summary.parts)
    fig, ax = plt.subplots(figsize=(7.0, 0.6 + 0.55 * len(titles)))
    for row, title in enumerate(titles):
        left = 0
        for verdict, n in summary.parts[title].counts(copies=False).items():
            if n:
                ax.barh(row, n, left=left, color=VERDICT_COLOURS[verdict], edgecolor="white")
                ax.text(left + n / 2, row, str(n), ha="center", va="center", fontsize=9)
            left += n
    ax.set_axisbelow(True)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_yticks(range(len(titles)), titles)
    ax.invert_yaxis()
    ax.set_xlabel("claims")
    ax.grid(axis="y", visible=False)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in VERDICT_COLOURS.values()]
    ax.legend(
        handles, [v.value for v in VERDICT_COLOURS], ncols=3, loc="lower center", bbox_to_anchor=(0.5, 1.0)
    )
    return fig
