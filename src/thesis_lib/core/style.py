"""The book's one matplotlib style, and the mean-with-band curve that every Part draws.

Every Part's plots module calls :func:`use_style` before it draws and gives back a
``matplotlib.figure.Figure``; curves over seeds are drawn with :func:`band`, the mean with a 95%
t band (:func:`~thesis_lib.core.stats.mean_ci`; none for one seed).
"""

from __future__ import annotations

from typing import Any

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np

from thesis_lib.core.stats import mean_ci

STYLE: dict[str, Any] = {
    "figure.figsize": (7.0, 4.0),
    "figure.dpi": 110,
    "figure.constrained_layout.use": True,
    "savefig.bbox": "tight",
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "legend.frameon": False,
    "lines.linewidth": 1.8,
    "image.cmap": "viridis",
    "axes.prop_cycle": mpl.cycler(
        color=["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"]
    ),
}


def use_style() -> None:
    """Apply the book's style to every later figure."""
    mpl.rcParams.update(STYLE)


def band(ax: plt.Axes, x: np.ndarray, samples: np.ndarray, *, label: str, **line_kwargs: Any) -> None:
    """Plot the mean of ``samples`` (seeds x points) against ``x`` with its 95% t band (none for one seed)."""
    mean, low, high = mean_ci(samples)
    (line,) = ax.plot(x, mean, label=label, **line_kwargs)
    ax.fill_between(x, low, high, color=line.get_color(), alpha=0.2, linewidth=0)
