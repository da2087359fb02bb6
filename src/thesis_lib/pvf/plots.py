"""Figures of Part I (thesis 000, Ferrante 2007, ch. 6): maps, value functions, PVFs, LSPI curves.

Grids are drawn with row 11 at the top and column 30 on the right, so that the goal (11, 30) sits in
the "top right corner" as the thesis describes it (a Matlab ``axis xy`` rendering; spec A1). Walls
are drawn from the domain's ``blocked`` moves, so every variant of the domain draws its own walls.
Value functions are heat maps rather than the thesis's 3-D surfaces: the walls stay visible.
"""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.ticker import MaxNLocator, NullFormatter

from thesis_lib.core.registry import register_figure
from thesis_lib.core.style import band, use_style
from thesis_lib.pvf import ablation, experiments, scaling

_NORTH, _SOUTH, _WEST, _EAST = range(4)
ACTION_NAMES = ("north", "south", "west", "east")


def _wall_lines(domain: Any) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Segments between neighbouring cells whose move is blocked, in image coordinates."""
    n_rows, n_cols = domain.config.n_rows, domain.config.n_cols
    lines = []
    for s, (row, col) in enumerate(domain.cells):
        x, y = col - 1, row - 1
        if col < n_cols and domain.blocked[s, _EAST]:
            lines.append(((x + 0.5, y - 0.5), (x + 0.5, y + 0.5)))
        if row < n_rows and domain.blocked[s, _SOUTH]:
            lines.append(((x - 0.5, y + 0.5), (x + 0.5, y + 0.5)))
    return lines


def draw_grid(
    ax: plt.Axes,
    domain: Any,
    values: np.ndarray | None = None,
    *,
    title: str = "",
    cmap: str = "viridis",
    symmetric: bool = False,
    marks: dict[str, list[tuple[int, int]]] | None = None,
) -> Any:
    """One grid panel: ``values`` (one per state) as a heat map, the walls, and lettered cells.

    ``marks`` maps a letter (``"G"``, ``"S"``, ``"T"``...) to 1-indexed ``(row, col)`` cells.
    Returns the image (for a colour bar) or ``None`` when no values are drawn.
    """
    n_rows, n_cols = domain.config.n_rows, domain.config.n_cols
    image = None
    if values is not None:
        grid = np.asarray(values, dtype=float).reshape(n_rows, n_cols)
        limit = np.nanmax(np.abs(grid)) if symmetric else None
        image = ax.imshow(
            grid,
            origin="lower",
            cmap=cmap,
            vmin=-limit if symmetric else None,
            vmax=limit,
            interpolation="nearest",
        )
    else:
        ax.imshow(np.zeros((n_rows, n_cols)), origin="lower", cmap="Greys", vmin=0, vmax=1)
    ax.add_collection(LineCollection(_wall_lines(domain), colors="black", linewidths=2.2))
    ax.add_patch(plt.Rectangle((-0.5, -0.5), n_cols, n_rows, fill=False, lw=2.2, ec="black"))
    for letter, cells in (marks or {}).items():
        for row, col in cells:
            ax.text(
                col - 1,
                row - 1,
                letter,
                ha="center",
                va="center",
                fontsize=7,
                fontweight="bold",
                color="white" if values is not None else "#D55E00",
            )
    ax.set_xlim(-0.6, n_cols - 0.4)
    ax.set_ylim(-0.6, n_rows - 0.4)
    ax.set_xticks([0, n_cols - 1], [1, n_cols])
    ax.set_yticks([0, n_rows - 1], [1, n_rows])
    ax.grid(False)
    ax.set_title(title)
    return image


def plot_task_maps(panels: list[dict[str, Any]]) -> plt.Figure:
    """Task maps (Figs 6.1, 6.18-6.20, 6.36): each panel a ``dict(title, domain, marks, note)``."""
    use_style()
    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 2.8), squeeze=False)
    for ax, panel in zip(axes[0], panels):
        draw_grid(ax, panel["domain"], title=panel["title"], marks=panel.get("marks"))
        if panel.get("note"):
            ax.set_xlabel(panel["note"], fontsize=8)
    return fig


def plot_value_maps(panels: list[dict[str, Any]]) -> plt.Figure:
    """Value functions on the grid (exact ``V*`` figures): panels ``dict(title, domain, values, marks)``."""
    use_style()
    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 2.9), squeeze=False)
    for ax, panel in zip(axes[0], panels):
        image = draw_grid(
            ax, panel["domain"], panel["values"], title=panel["title"], marks=panel.get("marks")
        )
        fig.colorbar(image, ax=ax, shrink=0.8)
    return fig


def plot_state_pvfs(data: Any) -> plt.Figure:
    """State PVFs on the grid, ``n_cols`` per row (the "24 PVFs" figures, e.g. Figs 6.3 and 6.5)."""
    use_style()
    vectors = np.asarray(data.vectors)
    k = vectors.shape[1]
    n_cols = min(6, k)
    n_rows = int(np.ceil(k / n_cols))
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(2.6 * n_cols, 1.25 * n_rows + 0.6), squeeze=False)
    for j, ax in enumerate(axes.flat):
        if j >= k:
            ax.axis("off")
            continue
        draw_grid(
            ax,
            data.domain,
            vectors[:, j],
            cmap="RdBu_r",
            symmetric=True,
            title=f"PVF {j + 1}  (λ = {data.eigenvalues[j]:.3f})",
        )
        ax.title.set_fontsize(7)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(data.title, fontsize=10)
    return fig


def plot_state_action_pvfs(data: Any) -> plt.Figure:
    """State-action PVFs: one row per PVF, one map per action, and the max over actions (spec A24)."""
    use_style()
    n_actions = len(ACTION_NAMES)
    vectors = np.asarray(data.vectors)
    k = vectors.shape[1]
    fig, axes = plt.subplots(k, n_actions + 1, figsize=(2.3 * (n_actions + 1), 1.15 * k + 0.6), squeeze=False)
    for j in range(k):
        per_action = vectors[:, j].reshape(-1, n_actions)
        limit = np.abs(per_action).max()
        for a in range(n_actions + 1):
            ax = axes[j, a]
            values = per_action[:, a] if a < n_actions else per_action.max(axis=1)
            image = draw_grid(ax, data.domain, values, cmap="RdBu_r", symmetric=True)
            image.set_clim(-limit, limit)
            ax.set_xticks([])
            ax.set_yticks([])
            if j == 0:
                ax.set_title(ACTION_NAMES[a] if a < n_actions else "max over actions", fontsize=8)
        axes[j, 0].set_ylabel(f"PVF {j + 1}\nλ = {data.eigenvalues[j]:.3f}", fontsize=7)
    fig.suptitle(data.title, fontsize=10)
    return fig


def _curves_panel(ax: plt.Axes, data: Any) -> None:
    """Performance of LSPI's greedy policy per iteration: every seed, the mean band, the optimum."""
    iterations = np.arange(1, data.curves.shape[1] + 1)
    for curve in data.curves:
        ax.plot(iterations, curve, color="0.7", lw=0.8)
    band(ax, iterations, data.curves, label=f"mean of {len(data.curves)} seeds (95% band)", color="C0")
    ax.plot(iterations, data.curves[0], color="C1", lw=1.2, marker="o", ms=3, label="headline seed")
    ax.axhline(data.optimum, color="k", ls="--", lw=1, label=f"optimal is {data.optimum:.3f}")
    converged = np.asarray(data.converged_at) > 0
    ax.set_title(
        f"converged in ≤{data.curves.shape[1]} iterations: {converged.sum()}/{len(converged)} seeds",
        fontsize=9,
    )
    ax.set_xlabel("LSPI iteration")
    ax.set_ylabel("performance  (mean of 1/T over starts)")
    ax.set_ylim(0, max(data.optimum * 1.25, np.nanmax(data.curves) * 1.05))
    ax.legend(fontsize=7, loc="lower right")


def plot_learned(data: Any) -> plt.Figure:
    """A thesis "value function and learning performance" figure (e.g. Fig. 6.8): the learned
    ``V̂ = max_a Q̂`` of the headline seed (two panels when its last iterates form a 2-cycle) and
    the per-iteration performance over seeds."""
    use_style()
    panels = [("learned V̂ (headline seed, last iterate)", data.values)]
    if data.previous is not None:
        panels.insert(0, ("learned V̂ (the iterate before: a 2-cycle)", data.previous))
    fig = plt.figure(figsize=(6.0 * len(panels) + 4.6, 3.2))
    grid = fig.add_gridspec(1, len(panels) + 1, width_ratios=[1.6] * len(panels) + [1])
    for i, (title, values) in enumerate(panels):
        ax = fig.add_subplot(grid[0, i])
        image = draw_grid(ax, data.domain, values, title=title, marks={"G": [data.goal]})
        fig.colorbar(image, ax=ax, shrink=0.8)
    _curves_panel(fig.add_subplot(grid[0, -1]), data)
    fig.suptitle(data.title, fontsize=10)
    return fig


def plot_one_to_n_curves(data: Any) -> plt.Figure:
    """1-n transfer (Figs 6.29, 6.34): the nine targets' curves for the headline seed (left), and
    the worst target of that seed with its optimum (right)."""
    use_style()
    fig, (ax_all, ax_worst) = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    iterations = np.arange(1, data.curves.shape[2] + 1)
    headline = data.curves[0]
    for goal, curve in zip(data.goals, headline):
        ax_all.plot(iterations, curve, lw=1, label=f"{tuple(goal)}")
    ax_all.axhspan(
        min(data.optima),
        max(data.optima),
        color="k",
        alpha=0.1,
        label=f"optima {min(data.optima):.3f}–{max(data.optima):.3f}",
    )
    ax_all.set_title("the 9 targets (headline seed)", fontsize=9)
    ax_all.legend(fontsize=6, ncol=2)
    worst = int(np.argmin(headline[:, -1]))
    ax_worst.plot(iterations, headline[worst], color="C1", marker="o", ms=3)
    ax_worst.axhline(
        data.optima[worst], color="k", ls="--", lw=1, label=f"optimal is {data.optima[worst]:.3f}"
    )
    ax_worst.set_title(f"worst target {tuple(data.goals[worst])} (headline seed)", fontsize=9)
    ax_worst.legend(fontsize=7)
    for ax in (ax_all, ax_worst):
        ax.set_xlabel("LSPI iteration")
    ax_all.set_ylabel("performance")
    fig.suptitle(data.title, fontsize=10)
    return fig


def plot_one_to_n_moments(data: Any) -> plt.Figure:
    """1-n transfer (Figs 6.30, 6.35): mean and variance over the nine targets per iteration, as a
    band over seeds."""
    use_style()
    fig, (ax_mean, ax_var) = plt.subplots(1, 2, figsize=(10, 3.4))
    iterations = np.arange(1, data.curves.shape[2] + 1)
    band(ax_mean, iterations, data.curves.mean(axis=1), label=f"mean over targets ({len(data.curves)} seeds)")
    ax_mean.axhline(
        np.mean(data.optima), color="k", ls="--", lw=1, label=f"mean optimum {np.mean(data.optima):.3f}"
    )
    band(ax_var, iterations, data.curves.var(axis=1), label="variance over targets", color="C1")
    ax_mean.set_ylabel("mean performance")
    ax_var.set_ylabel("variance of performance")
    for ax in (ax_mean, ax_var):
        ax.set_xlabel("LSPI iteration")
        ax.legend(fontsize=7)
    fig.suptitle(data.title, fontsize=10)
    return fig


def plot_chain_eigenvectors(data: Any) -> plt.Figure:
    """Fig. 3.1: the smoothest eigenvectors of the path graph's Laplacian against the cosines."""
    use_style()
    fig, ax = plt.subplots(figsize=(7, 3.6))
    x = np.arange(len(data.vectors))
    for j in range(data.vectors.shape[1]):
        (line,) = ax.plot(x, data.vectors[:, j], lw=1.6, label=f"φ{j + 1}, λ = {data.eigenvalues[j]:.4f}")
        ax.plot(x, data.cosines[:, j], ls="none", marker=".", ms=3, color=line.get_color())
    ax.set_xlabel("vertex of the path graph")
    ax.set_ylabel("eigenvector entry")
    ax.set_title("lines: eigsh eigenvectors of L = D − W; dots: cos(πj(i + ½)/n), normalised", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    return fig


def plot_objectives(data: Any) -> plt.Figure:
    """Figs 4.4-4.7 as measured curves: a transfer curve against its baseline with the jumpstart,
    the asymptotic gain and the learning speed marked (spec sec. 2.11)."""
    use_style()
    fig, axes = plt.subplots(1, len(data.panels), figsize=(4.2 * len(data.panels), 3.4), squeeze=False)
    for ax, panel in zip(axes[0], data.panels):
        iterations = np.arange(1, len(panel["transfer"]) + 1)
        ax.plot(iterations, panel["baseline"], color="C0", marker="o", ms=3, label=panel["baseline_label"])
        ax.plot(iterations, panel["transfer"], color="C1", marker="o", ms=3, label=panel["transfer_label"])
        ax.axhline(panel["optimum"], color="k", ls="--", lw=1, label="optimum")
        m = panel["metrics"]
        ax.annotate(
            "",
            xy=(1, panel["transfer"][0]),
            xytext=(1, panel["baseline"][0]),
            arrowprops={"arrowstyle": "<->", "color": "C2"},
        )
        ax.annotate(
            "",
            xy=(iterations[-1], panel["transfer"][-1]),
            xytext=(iterations[-1], panel["baseline"][-1]),
            arrowprops={"arrowstyle": "<->", "color": "C3"},
        )
        ax.set_title(panel["title"], fontsize=9)
        ax.set_xlabel("LSPI iteration")
        ax.text(
            0.02,
            0.98,
            f"jumpstart {m['jumpstart']:+.3f}\nasymptotic gain {m['asymptotic_gain']:+.3f}\n"
            f"area ratio {m['area_ratio']:.2f}",
            transform=ax.transAxes,
            va="top",
            fontsize=7,
        )
        ax.legend(fontsize=6, loc="lower right")
    axes[0][0].set_ylabel("performance")
    return fig


def table_html(lines: list[str]) -> Any:
    """A table written as Markdown pipe rows (header, separator, rows) as an HTML display object.

    Notebook outputs are rendered without Markdown's table extension, so tables go out as HTML."""
    import html

    from IPython.display import HTML

    def cells(line: str) -> list[str]:
        return [html.escape(cell.strip()) for cell in line.strip().strip("|").split("|")]

    head = "".join(f"<th>{c}</th>" for c in cells(lines[0]))
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in cells(line)) + "</tr>" for line in lines[2:])
    return HTML(f'<table class="pvf-table"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>')


def summary_markdown(rows: list[Any]) -> Any:
    """A section's summary rows (:func:`thesis_lib.pvf.experiments.summary`) as a table."""
    lines = [
        "| experiment | target goal | thesis | converged (seeds) | mean iteration | cycling | "
        "final performance (95% CI) | optimum |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        iterations = "–" if np.isnan(r.iterations) else f"{r.iterations:.1f}"
        lines.append(
            f"| {r.experiment} | {r.goal} | {r.thesis} | {r.converged}/{r.seeds} | {iterations} | "
            f"{r.cycles} | {r.final:.3f} [{r.final_low:.3f}, {r.final_high:.3f}] | {r.optimum:.3f} |"
        )
    return table_html(lines)


def _ablation_columns(ax: plt.Axes, data: Any) -> None:
    """Variant labels ("L/ordinary/150") on three lines at the top; the headline column framed."""
    ax.set_xticks(range(len(data.variants)), [v.replace("/", "\n") for v in data.variants], fontsize=7)
    ax.xaxis.tick_top()
    ax.tick_params(length=0)
    ax.grid(False)
    h = data.variants.index(data.headline)
    ax.add_patch(plt.Rectangle((h - 0.5, -0.5), 1, ax.get_ylim()[0] + 0.5, fill=False, lw=2, ec="black"))


def plot_ablation_claims(data: Any) -> plt.Figure:
    """The ablation's claim matrix (:func:`thesis_lib.pvf.ablation.claim_matrix`): rows the
    claims, columns the variants; a cell holds (blue, ✓) or fails (orange, ✗), grey where the variant
    does not apply, and shows the mean final performance / optimum of the claim's main experiment."""
    from matplotlib.colors import ListedColormap

    use_style()
    holds = np.ma.masked_invalid(np.asarray(data.holds, dtype=float))
    n_claims, n_variants = holds.shape
    fig, ax = plt.subplots(figsize=(1.0 * n_variants + 3.6, 0.42 * n_claims + 2.0))
    cmap = ListedColormap(["#E69F00", "#56B4E9"]).with_extremes(bad="#E6E6E6")
    ax.imshow(holds, cmap=cmap, vmin=0, vmax=1, aspect="auto", interpolation="nearest")
    mask = np.ma.getmaskarray(holds)
    for i in range(n_claims):
        for j in range(n_variants):
            if mask[i, j]:
                ax.text(j, i, "n/a", ha="center", va="center", fontsize=7, color="0.45")
                continue
            mark = "✓" if holds[i, j] == 1 else "✗"
            ax.text(j, i, f"{mark} {data.main_ratio[i, j]:.2f}", ha="center", va="center", fontsize=7.5)
    ax.set_yticks(range(n_claims), [f"{c}  ({m})" for c, m in zip(data.claims, data.main)], fontsize=8)
    _ablation_columns(ax, data)
    ax.set_xlabel(
        f"✓ holds, ✗ fails (the ledger's predicates on the mean over {data.seeds} seed(s), "
        f"{data.profile} profile); number: mean final performance / optimum of the main "
        "experiment in brackets; framed: the headline variant",
        fontsize=8,
    )
    return fig


def plot_ablation_performance(data: Any) -> plt.Figure:
    """Mean final performance / optimum of every ablated experiment (rows) under every variant
    (columns), with the fraction of seeds (and targets) that converged; grey where it does not apply."""
    use_style()
    ratio = np.ma.masked_invalid(np.asarray(data.ratio, dtype=float))
    n_rows, n_variants = ratio.shape
    fig, ax = plt.subplots(figsize=(1.0 * n_variants + 3.6, 0.42 * n_rows + 2.0))
    cmap = plt.get_cmap("viridis").with_extremes(bad="#E6E6E6")
    image = ax.imshow(ratio, cmap=cmap, vmin=0, vmax=1, aspect="auto", interpolation="nearest")
    mask = np.ma.getmaskarray(ratio)
    for i in range(n_rows):
        for j in range(n_variants):
            if mask[i, j]:
                ax.text(j, i, "n/a", ha="center", va="center", fontsize=7, color="0.45")
                continue
            value = ratio[i, j]
            ax.text(
                j,
                i,
                f"{value:.2f}\n{data.converged[i, j]:.0%} conv.",
                ha="center",
                va="center",
                fontsize=6.5,
                color="black" if value > 0.55 else "white",
            )
    ax.set_yticks(range(n_rows), data.rows, fontsize=8)
    _ablation_columns(ax, data)
    fig.colorbar(image, ax=ax, shrink=0.6, label="final performance / optimum")
    ax.set_xlabel(
        f"mean over {data.seeds} seed(s) ({data.profile} profile); framed: the headline variant", fontsize=8
    )
    return fig


def plot_ablation_seeds(data: Any) -> plt.Figure:
    """What the ablation's fewer seeds change (:func:`thesis_lib.pvf.ablation.seed_check`).

    Left: per claim, the headline variant's main-experiment ratio (final performance / optimum) on the
    ablation's seeds (open) and on every seed of the Part (filled), coloured by the verdict (blue holds,
    orange fails). Right: per claim and variant, how many of the leave-one-seed-out verdicts equal the
    verdict on all the ablation's seeds; grey where the variant does not apply or one seed is all there is.
    """
    use_style()
    colours = {1.0: "#56B4E9", 0.0: "#E69F00"}
    n_claims, n_variants = data.kept.shape
    fig, (left, right) = plt.subplots(
        1,
        2,
        figsize=(1.0 * n_variants + 7.0, 0.42 * n_claims + 2.4),
        gridspec_kw={"width_ratios": [1.0, n_variants / 3.5]},
    )
    rows = np.arange(n_claims)
    left.hlines(rows, data.main_ratio[:, 0], data.main_ratio[:, 1], color="0.6", lw=1)
    labels = [f"{n} seed" + ("" if n == 1 else "s") for n in (data.seeds, data.part_seeds)]
    for column, (fill, label) in enumerate(zip((False, True), labels)):
        for value in (1.0, 0.0):
            at = data.holds[:, column] == value
            verdict = "holds" if value else "fails"
            left.scatter(
                data.main_ratio[at, column],
                rows[at],
                s=42,
                zorder=3,
                lw=1.4,
                edgecolors=colours[value],
                facecolors=colours[value] if fill else "white",
                label=f"{label}: {verdict}",
            )
    left.set_yticks(rows, [f"{c}  ({m})" for c, m in zip(data.claims, data.main)], fontsize=8)
    left.set_ylim(n_claims - 0.5, -0.5)
    left.set_xlim(0, max(1.05, float(np.nanmax(data.main_ratio)) + 0.05))
    left.set_xlabel("main experiment: final performance / optimum", fontsize=8)
    left.set_title(f"headline variant, {labels[0]} vs {labels[1]}", fontsize=9)
    left.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.07), ncol=2)
    kept = np.ma.masked_invalid(np.asarray(data.kept, dtype=float))
    cmap = plt.get_cmap("Oranges").with_extremes(bad="#E6E6E6")  # white: no seed flips the verdict
    right.imshow(1 - kept, cmap=cmap, vmin=0, vmax=0.6, aspect="auto", interpolation="nearest")
    mask = np.ma.getmaskarray(kept)
    for i in range(n_claims):
        for j in range(n_variants):
            text = "n/a" if mask[i, j] else f"{round(kept[i, j] * data.seeds)}/{data.seeds}"
            right.text(
                j, i, text, ha="center", va="center", fontsize=7, color="0.45" if mask[i, j] else "black"
            )
    right.set_yticks(rows, data.claims, fontsize=8)
    _ablation_columns(right, data)
    right.set_xlabel(
        f"verdicts unchanged when one of the {labels[0]} is left out ({data.profile} profile; "
        "orange: a single seed can flip the verdict); framed: the headline variant",
        fontsize=8,
    )
    return fig


def table_6_1(rows: list[Any]) -> Any:
    """Table 6.1 (:func:`thesis_lib.pvf.experiments.table_6_1`) as a table, with its measured column."""
    lines = ["| graph | meaning | advantages | disadvantages | measured here |", "|---|---|---|---|---|"]
    lines += [
        f"| {r.graph} | {r.meaning} | {r.advantages} | {r.disadvantages} | {r.measured} |" for r in rows
    ]
    return table_html(lines)


# --- the scaling study and the larger domain (the chapter beyond the thesis) ----------------------------

_MB = 1024.0**2


def plot_scaling(data: Any) -> plt.Figure:
    """Left: wall time of the ``k`` smoothest eigenvectors against states; right: memory (matrix,
    factors and traced peak), with the storage a dense matrix would need at every size, dashed."""
    use_style()
    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(10, 3.8))
    pts = data.points
    n = np.array([p.n_states for p in pts])
    dense = [p for p in pts if p.dense_run]
    nd = np.array([p.n_states for p in dense])
    ax_t.loglog(
        n,
        [p.sparse_s for p in pts],
        "o-",
        color="C0",
        label=f"sparse eigsh (slope {data.exponent('sparse'):.2f})",
    )
    ax_t.loglog(
        n,
        [p.oversampled_s for p in pts],
        "^--",
        color="C2",
        ms=4,
        label=f"sparse eigsh, k + {data.oversample} asked",
    )
    ax_t.loglog(n, [p.build_s for p in pts], ".:", color="C0", alpha=0.7, label="sparse graph + Laplacian")
    if dense:
        ax_t.loglog(
            nd,
            [p.dense_s for p in dense],
            "s-",
            color="C1",
            label=f"dense eigh (slope {data.exponent('dense'):.2f})",
        )
    ax_t.set_xlabel("states")
    ax_t.set_ylabel("wall time (s, one thread)")
    ax_t.set_title(f"k = {data.k} smoothest eigenvectors of the normalized Laplacian", fontsize=9)
    ax_t.legend(fontsize=7)
    ax_m.loglog(
        n,
        [p.sparse_memory / _MB for p in pts],
        "o-",
        color="C0",
        label=f"sparse: CSR + LU factors + peak (slope {data.exponent('sparse', 'memory'):.2f})",
    )
    if dense:
        ax_m.loglog(
            nd,
            [p.dense_memory / _MB for p in dense],
            "s-",
            color="C1",
            label=f"dense: matrix + peak (slope {data.exponent('dense', 'memory'):.2f})",
        )
    ax_m.loglog(
        n,
        [p.dense_matrix / _MB for p in pts],
        "--",
        color="C1",
        alpha=0.6,
        label="dense matrix alone, 8 n² bytes",
    )
    ax_m.set_xlabel("states")
    ax_m.set_ylabel("memory (MiB)")
    ax_m.set_title(f"dense solver run up to {data.dense_max:,} states", fontsize=9)
    ax_m.legend(fontsize=7)
    for ax in (ax_t, ax_m):
        ax.xaxis.set_minor_formatter(NullFormatter())
    return fig


def plot_larger_domain(data: Any) -> plt.Figure:
    """The larger domain (walls, the corner goal S and the interior goal T) above one panel per
    experiment: LSPI's performance per iteration over seeds and the target's optimum."""
    use_style()
    n_panels = len(data.panels)
    n_cols = 3
    n_rows = -(-n_panels // n_cols)
    fig = plt.figure(figsize=(12, 2.6 + 3.0 * n_rows))
    grid = fig.add_gridspec(n_rows + 1, n_cols, height_ratios=[0.9] + [1.0] * n_rows)
    draw_grid(
        fig.add_subplot(grid[0, :]),
        data.domain,
        marks=data.marks,
        title=f"{data.domain.config.n_rows} × {data.domain.config.n_cols}, doors at row "
        f"{', '.join(map(str, data.domain.config.door_rows))}: corner goal S, interior goal T",
    )
    for i, panel in enumerate(data.panels):
        ax = fig.add_subplot(grid[1 + i // n_cols, i % n_cols])
        curves = panel["curves"]
        iterations = np.arange(1, curves.shape[1] + 1)
        for curve in curves:
            ax.plot(iterations, curve, color="0.75", lw=0.8)
        band(ax, iterations, curves, label=f"mean of {len(curves)} seeds", color="C0")
        ax.axhline(panel["optimum"], color="k", ls="--", lw=1, label=f"optimal is {panel['optimum']:.3f}")
        converged = int((np.asarray(panel["converged_at"]) > 0).sum())
        ax.set_title(f"{panel['title']}\nconverged: {converged}/{len(curves)} seeds", fontsize=8)
        ax.set_ylim(0, max(panel["optimum"] * 1.25, float(np.nanmax(curves)) * 1.05))
        ax.set_xlabel("LSPI iteration")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if i % n_cols == 0:
            ax.set_ylabel("performance")
        ax.legend(fontsize=6, loc="lower right")
    return fig


def _mb(x: float) -> str:
    return f"{x / _MB:,.1f}"


def scaling_markdown(data: Any) -> Any:
    """The scaling study's numbers, one row per grid."""

    lines = [
        f"| grid | states | graph + L (s) | eigsh (s) | eigsh k + {data.oversample} (s) | eigh (s) | "
        "sparse MiB (CSR / LU / peak) | dense MiB (matrix / peak) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for p in data.points:
        dense = (
            (f"{p.dense_s:.3f}", f"{_mb(p.dense_matrix)} / {_mb(p.dense_peak)}")
            if p.dense_run
            else ("–", f"({_mb(p.dense_matrix)} for the matrix alone)")
        )
        lines.append(
            f"| {p.n_rows} × {p.n_cols} | {p.n_states:,} | {p.build_s:.3f} | {p.sparse_s:.3f} | "
            f"{p.oversampled_s:.3f} | {dense[0]} | {_mb(p.sparse_matrix)} / {_mb(p.sparse_factor)} / "
            f"{_mb(p.sparse_peak)} | {dense[1]} |"
        )
    return table_html(lines)


def agreement_markdown(data: Any) -> Any:
    """Agreement of the solvers per grid: eigenvalues and subspaces against the dense solve, the two
    sparse solves against each other, and the repeated eigenvalues among the first ``k``."""

    def pair(diff: float, sine: float) -> str:
        return "– | –" if not np.isfinite(diff) else f"{diff:.1e} | {sine:.1e}"

    lines = [
        f"| states | repeated eigenvalues (of {data.k}) | eigsh vs eigh: max abs Δλ | sin of largest angle | "
        f"eigsh k + {data.oversample} vs eigh: max abs Δλ | sin of largest angle | "
        f"eigsh vs eigsh k + {data.oversample}: max abs Δλ | eigenvalues eigsh missed |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for p in data.points:
        lines.append(
            f"| {p.n_states:,} | {p.repeated} | {pair(p.eigenvalue_diff, p.subspace_sine)} | "
            f"{pair(p.oversampled_diff, p.oversampled_sine)} | {p.sparse_vs_oversampled:.1e} | {p.missed} |"
        )
    return table_html(lines)


def comparison_markdown(rows: list[Any]) -> Any:
    """Larger-domain rows beside their three-rooms counterparts: convergence and final / optimum."""

    def cells(r: Any) -> str:
        return (
            f"{r.goal} | {r.converged}/{r.seeds} | {r.cycles} | {r.final:.3f} [{r.final_low:.3f}, "
            f"{r.final_high:.3f}] | {r.optimum:.3f} | {r.final / r.optimum:.2f}"
        )

    lines = [
        "| experiment | 3 rooms: target | converged | cycling | final (95% CI) | optimum | ratio | "
        "larger: target | converged | cycling | final (95% CI) | optimum | ratio |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        lines.append(f"| {row.three_rooms.experiment} | {cells(row.three_rooms)} | {cells(row.larger)} |")
    return table_html(lines)


# --- the Part's figures, registered: id -> (compute, plot) ---------------------------------------------

register_figure("pvf/fig-3.1", compute=experiments.chain_figure, plot=plot_chain_eigenvectors)
register_figure("pvf/objectives", compute=experiments.objectives, plot=plot_objectives)
register_figure("pvf/ablation-seeds", compute=ablation.seed_check, plot=plot_ablation_seeds)
register_figure("pvf/scaling", compute=scaling.scaling, plot=plot_scaling)
register_figure("pvf/larger-domain", compute=scaling.larger_figure, plot=plot_larger_domain)


def _one_to_n_plot(panel: str):
    return plot_one_to_n_curves if panel == "curves" else plot_one_to_n_moments


def _pvf_plot(id: str):
    return (
        plot_state_pvfs if experiments.EXPERIMENTS[id].pvf.graph.nodes == "state" else plot_state_action_pvfs
    )


# Figures that are one entry of a table in the experiments: maps, exact values, PVFs, learned values, 1-n.
for fig_id, (_, _, panels) in experiments.MAPS.items():
    register_figure(fig_id, compute=lambda profile=None, panels=panels: panels(), plot=plot_task_maps)
for fig_id, (_, title, config) in experiments.VALUES.items():
    register_figure(
        fig_id,
        compute=lambda profile=None, title=title, config=config: experiments.value_panels([(title, config)]),
        plot=plot_value_maps,
    )
for fig_id, (id, n) in experiments.PVFS.items():
    register_figure(
        fig_id,
        compute=lambda profile=None, id=id, n=n: experiments.pvf_figure(id, n, profile),
        plot=_pvf_plot(id),
    )
for fig_id, (id, target) in experiments.LEARNED.items():
    register_figure(
        fig_id,
        compute=lambda profile=None, id=id, target=target: experiments.learned(id, target, profile),
        plot=plot_learned,
    )
for fig_id, (id, panel) in experiments.ONE_TO_N.items():
    register_figure(
        fig_id,
        compute=lambda profile=None, id=id: experiments.one_to_n(id, profile),
        plot=_one_to_n_plot(panel),
    )
register_figure("pvf/ablation", compute=ablation.claim_matrix, plot=plot_ablation_claims)
register_figure("pvf/ablation-performance", compute=ablation.claim_matrix, plot=plot_ablation_performance)
