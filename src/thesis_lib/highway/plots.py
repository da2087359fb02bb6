"""The figures of Part III (thesis 002), each drawn from the plain data its experiment returns.

The style is the book's (:mod:`thesis_lib.core.style`); one function per figure, and :func:`provenance_html`,
the tables of settings with their provenance that the chapters print.
"""

from __future__ import annotations

import dataclasses
import html
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import MaxNLocator

from thesis_lib.core.config import provenance_table
from thesis_lib.core.registry import register_figure
from thesis_lib.core.stats import mean_ci
from thesis_lib.core.style import band, use_style
from thesis_lib.highway import clones, cross_check, experiments, scale

BASELINE_LABELS = {
    "noop": "do-nothing",
    "accelerate": "accelerate",
    "decelerate": "decelerate",
    "random": "random",
    "gap-seeking": "gap-seeking heuristic",
}
EXT_REFERENCE = {"noop": 51.57, "decelerate": 44.46}  # the game's numbers (spec sec. 3.2)


def plot_dt_baselines(runs: dict[str, np.ndarray]) -> plt.Figure:
    """Per-run mean speeds of the fixed policies, with the game's reference medians."""
    use_style()
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    names = list(runs)
    ax.boxplot([runs[n] for n in names], vert=False, showfliers=False)
    ax.set_yticks(range(1, len(names) + 1), [BASELINE_LABELS.get(n, n) for n in names])
    for i, name in enumerate(names, start=1):
        if name in EXT_REFERENCE:
            ax.plot(
                EXT_REFERENCE[name],
                i,
                marker="D",
                color="#D55E00",
                linestyle="none",
                label="the game's median (EXT)" if name == "noop" else None,
            )
    ax.set_xlabel(f"mean speed of a run (mph), {len(runs[names[0]])} runs of 2000 frames")
    ax.legend(loc="lower right")
    return fig


def plot_clones(data: Any) -> plt.Figure:
    """The game's score (the ego and its clones) and the ego's own speed against the number of clones."""
    use_style()
    fig, ax = plt.subplots(figsize=(7.0, 3.8), layout="constrained")
    counts = np.asarray(data.counts)
    for (name, score), colour in zip(data.score.items(), ("#0072B2", "#009E73")):
        label = BASELINE_LABELS.get(name, name)
        for runs, style, what in (
            (score, "-", "score (ego and clones)"),
            (data.ego[name], "--", "ego alone"),
        ):
            mean, low, high = mean_ci(runs.T)
            ax.errorbar(
                counts,
                mean,
                yerr=[mean - low, high - mean],
                color=colour,
                linestyle=style,
                marker="o",
                capsize=3,
                label=f"{label}: {what}",
            )
    ax.set_xticks(counts)
    ax.set_xlabel("clones of the ego (otherAgents)")
    ax.set_ylabel(f"mean speed of a run (mph), {data.score[name].shape[1]} runs")
    ax.legend(fontsize="small", ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.2))
    return fig


def _iteration_panels(axes: Any, titles: tuple[str, ...]) -> None:
    """Title each panel and put FQI iterations (integers) on its x-axis."""
    for ax, title in zip(axes, titles):
        ax.set_title(title)
        ax.set_xlabel("FQI iteration")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))


def plot_fqi_iterations(data: Any) -> plt.Figure:
    """Fig 5.5 (a, b): FQI's mean speed over iterations, band of one standard deviation over runs."""
    use_style()
    exp = data.experiment
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.6), sharey=True, layout="constrained")
    for ax, curve in ((axes[0], exp.random), (axes[1], exp.egreedy)):
        it = curve.iterations
        ax.plot(it, curve.mean, label="FQI, mean over runs", color="#0072B2")
        ax.fill_between(
            it,
            curve.mean - curve.sd,
            curve.mean + curve.sd,
            color="#0072B2",
            alpha=0.18,
            linewidth=0,
            label="± 1 standard deviation over runs",
        )
        ax.plot(
            it,
            curve.median,
            linestyle="--",
            color="#0072B2",
            linewidth=1.2,
            label="median (the game's score)",
        )
        for name, colour in (("noop", "#000000"), ("random", "#CC79A7")):
            ax.axhline(
                float(np.mean(data.baselines[name])),
                color=colour,
                linestyle=":",
                linewidth=1.2,
                label=BASELINE_LABELS[name],
            )
        ax.axhline(data.dqn_mean, color="#D55E00", linestyle="-.", linewidth=1.2, label="DT-DQN (final)")
    _iteration_panels(
        axes, ("(a) batch R: pure-random policy", "(b) batch E: ε-greedy around the recovered policy")
    )
    seeds = data.batch_r_seeds
    if len(seeds.means) > 1:  # the profile runs batch R under more seeds than the main one
        mean, low, high = mean_ci(seeds.means)
        axes[0].errorbar(
            seeds.iterations,
            mean,
            yerr=[mean - low, high - mean],
            fmt="s",
            markersize=5,
            capsize=3,
            color="#E69F00",
            label=f"batch R over {len(seeds.means)} seeds: mean, 95% CI",
        )
    axes[0].set_ylabel(f"mean speed (mph), {len(exp.random.final_runs_mph)} runs")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8)
    return fig


def plot_scale_comparison(data: Any) -> plt.Figure:
    """Fig 5.5 at this build's scale and at the thesis scale (the stored run): mean speed over
    iterations, band of one standard deviation over runs; batch R's seeds as a 95% interval."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.6), sharey=True, layout="constrained")
    for run, colour, shift in ((data.build, "#0072B2", -0.15), (data.thesis, "#D55E00", 0.15)):
        for ax, curve in ((axes[0], run.batch_r), (axes[1], run.batch_e)):
            it = curve.iterations
            ax.plot(it, curve.mean, color=colour, label=f"{run.label}: mean over runs")
            ax.fill_between(
                it, curve.mean - curve.sd, curve.mean + curve.sd, color=colour, alpha=0.15, linewidth=0
            )
            ax.plot(
                [curve.best_iteration],
                [curve.heldout_mean],
                marker="*",
                markersize=11,
                color=colour,
                linestyle="none",
                label=f"{run.label}: best iterate, held-out runs",
            )
        seeds = run.seeds
        if len(seeds.means) > 1:
            mean, low, high = mean_ci(seeds.means)
            axes[0].errorbar(
                seeds.iterations + shift,
                mean,
                yerr=[mean - low, high - mean],
                fmt="s",
                markersize=4,
                capsize=3,
                color=colour,
                label=f"{run.label}: {len(seeds.means)} seeds, mean, 95% CI",
            )
    _iteration_panels(axes, ("(a) batch R", "(b) batch E"))
    axes[0].set_ylabel("mean speed (mph); band: ± 1 sd over runs")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8)
    return fig


def plot_seed_spread(data: Any) -> plt.Figure:
    """Fig 5.5 under several seeds of the whole experiment: one line per seed (dashed: stored), and
    the mean over seeds with its 95% t band."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.4), sharey=True, layout="constrained")
    for ax, curves in ((axes[0], data.batch_r), (axes[1], data.batch_e)):
        for i, (seed, curve, stored) in enumerate(zip(data.seeds, curves, data.stored)):
            ax.plot(
                curve.iterations,
                curve.mean,
                color=f"C{i}",
                linestyle="--" if stored else "-",
                linewidth=1.2,
                label=f"seed {seed}" + (" (stored run)" if stored else " (this build)"),
            )
        if len(curves) > 1:
            band(
                ax,
                curves[0].iterations,
                np.array([c.mean for c in curves]),
                color="black",
                linewidth=2,
                label=f"mean over {len(curves)} seeds, 95% CI",
            )
    _iteration_panels(axes, ("(a) batch R", "(b) batch E"))
    axes[0].set_ylabel("mean speed over the evaluation runs (mph)")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=4, fontsize=8)
    return fig


def plot_batch_rewards(exp: Any) -> plt.Figure:
    """Fig 5.6 (a, b): the distribution of the rewards (mph) in batch R and batch E, same bins."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.6), sharex=True, sharey=True)
    bins = np.linspace(0.0, 80.0, 41)
    for ax, rewards, title, colour in (
        (axes[0], exp.rewards_random, "(a) batch R", "#0072B2"),
        (axes[1], exp.rewards_egreedy, "(b) batch E", "#009E73"),
    ):
        ax.hist(rewards, bins=bins, color=colour, alpha=0.85)
        ax.axvline(
            rewards.mean(),
            color="black",
            linestyle="--",
            linewidth=1.2,
            label=f"mean {rewards.mean():.1f}, median {np.median(rewards):.1f}",
        )
        ax.set_title(f"{title}: {len(rewards):,} transitions")
        ax.set_xlabel("reward: mean speed over the decision (mph)")
        ax.legend(loc="upper left")
    axes[0].set_ylabel("transitions")
    return fig


def plot_fqi_bound(exp: Any) -> plt.Figure:
    """The iterates' range against eq. 3.5's bounds, and the successive gaps ||Q_n - Q_{n-1}||."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8))
    for curve, label, colour in ((exp.random, "batch R", "#0072B2"), (exp.egreedy, "batch E", "#009E73")):
        it = curve.iterations
        axes[0].fill_between(
            it, curve.q_min, curve.q_max, color=colour, alpha=0.25, label=f"range of Q_n, {label}"
        )
        axes[0].plot(
            it,
            curve.upper_bound,
            color=colour,
            linestyle="--",
            linewidth=1.2,
            label=f"max r (1-γ^n)/(1-γ), {label}",
        )
        axes[1].semilogy(it[1:], curve.sup_diff[1:], color=colour, marker="o", markersize=3, label=label)
    axes[0].axhline(exp.random.abs_bound, color="black", linestyle=":", label="B_r / (1-γ)")
    axes[0].set_xlabel("FQI iteration n")
    axes[0].set_ylabel("Q (mph-discounted)")
    axes[0].set_title("eq. 3.5: every iterate within its bound")
    axes[0].legend(fontsize=8, loc="lower right")
    gamma = exp.config.gamma
    it = exp.random.iterations[1:]
    axes[1].semilogy(
        it,
        exp.random.sup_diff[1] * gamma ** (it - it[0]),
        color="grey",
        linestyle=":",
        label="rate γ, for comparison",
    )
    axes[1].set_xlabel("FQI iteration n")
    axes[1].set_ylabel("||Q_n - Q_{n-1}||∞ on the batch")
    axes[1].set_title("extra-trees re-split every iteration")
    axes[1].legend(fontsize=8)
    return fig


def plot_dqn_curve(data: Any) -> plt.Figure:
    """DT-DQN's mean speed against transitions: the mean over seeds with its 95% t band."""
    use_style()
    fig, ax = plt.subplots(figsize=(7.0, 3.8))
    n_seeds = len(data.runs)
    band(
        ax,
        data.steps,
        data.curves,
        label=f"DT-DQN, mean of {n_seeds} seeds ({data.config.eval_runs} runs each)",
        marker="o",
        markersize=3,
    )
    for curve in data.curves:
        ax.plot(data.steps, curve, color="#0072B2", linewidth=0.6, alpha=0.35)
    final = data.final_runs_mph.mean(axis=1)
    ax.plot(
        np.full(n_seeds, data.steps[-1]),
        final,
        "s",
        color="#D55E00",
        label=f"final policies, {data.final_runs_mph.shape[1]} runs each",
    )
    ax.set_xlabel("transitions (decisions) of experience")
    ax.set_ylabel("mean speed (mph)")
    ax.legend(loc="lower right")
    return fig


def plot_network(layers: list[dict]) -> plt.Figure:
    """Fig 5.3: the fully connected network, one column of units per layer, drawn from its layer table."""
    use_style()
    widths = [layers[0]["in_features"]] + [layer["out_features"] for layer in layers]
    names = ["input"] + [layer["name"] for layer in layers]
    acts = [""] + [layer["activation"] for layer in layers]
    fig, ax = plt.subplots(figsize=(8.0, 4.2))
    shown = 9
    columns = []
    for col, width in enumerate(widths):
        n = min(width, shown)
        ys = np.linspace(-1, 1, n) if n > 1 else np.zeros(1)
        columns.append(ys)
        ax.scatter(np.full(n, col), ys, s=60, color="#0072B2", zorder=3)
        if width > shown:
            ax.text(
                col,
                0,
                "⋮",
                ha="center",
                va="center",
                fontsize=16,
                zorder=4,
                bbox=dict(facecolor="white", edgecolor="none", pad=0.5),
            )
        label = f"{names[col]}\n{width} units" + (f"\n{acts[col]}" if acts[col] else "")
        ax.text(col, -1.35, label, ha="center", va="top", fontsize=9)
    for col in range(len(columns) - 1):
        for y0 in columns[col]:
            for y1 in columns[col + 1]:
                ax.plot([col, col + 1], [y0, y1], color="grey", linewidth=0.3, alpha=0.5, zorder=1)
    total = sum(layer["n_params"] for layer in layers)
    ax.set_title(f"Q-network: {' → '.join(map(str, widths))}, {total:,} parameters")
    ax.set_xlim(-0.5, len(widths) - 0.5)
    ax.set_ylim(-2.0, 1.3)
    ax.axis("off")
    return fig


def plot_data_efficiency(data: Any) -> plt.Figure:
    """FQI (batch size) and DQN (transitions so far) against experience, with SB3 and the baselines."""
    use_style()
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    fqi = [mean_ci(m[:, None]) for m in data.fqi_means]
    mean = np.array([f[0][0] for f in fqi])
    ax.errorbar(
        data.fqi_transitions,
        mean,
        yerr=[mean - [f[1][0] for f in fqi], [f[2][0] for f in fqi] - mean],
        marker="o",
        capsize=3,
        label="FQI, extra-trees, random batch (95% CI over seeds)",
    )
    band(
        ax,
        data.dqn.steps[1:],
        data.dqn.curves[:, 1:],
        label=f"DT-DQN, {len(data.dqn.runs)} seeds",
        marker="s",
        markersize=4,
    )
    ax.plot(
        [data.dqn.steps[-1]],
        [data.sb3_mean],
        marker="*",
        markersize=12,
        linestyle="none",
        label="stable-baselines3 DQN, same budget",
    )
    for name, colour in (("noop", "#000000"), ("random", "#CC79A7")):
        ax.axhline(
            data.baselines[name], color=colour, linestyle=":", linewidth=1.2, label=BASELINE_LABELS[name]
        )
    ax.set_xscale("log")
    ax.set_xlabel("transitions of experience")
    ax.set_ylabel("mean speed (mph)")
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=2, fontsize=8)
    return fig


def plot_tree_families(runs: dict[str, Any]) -> plt.Figure:
    """FQI with each tree family: the successive gaps (left) and the final policy's speed (right)."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8))
    for name, run in runs.items():
        it = np.arange(2, len(run.sup_diff) + 1)
        axes[0].semilogy(it, np.maximum(run.sup_diff[1:], 1e-16), marker="o", markersize=3, label=name)
    axes[0].set_xlabel("FQI iteration n")
    axes[0].set_ylabel("||Q_n - Q_{n-1}||∞ on the batch")
    axes[0].legend(fontsize=8)
    names = list(runs)
    means = [runs[n].runs_mph.mean() for n in names]
    sds = [runs[n].runs_mph.std(ddof=1) for n in names]
    axes[1].barh(names, means, xerr=sds, color="#56B4E9", capsize=3)
    axes[1].set_xlabel(f"mean speed of the last iterate (mph), {len(runs[names[0]].runs_mph)} runs")
    axes[1].set_xlim(left=min(means) - 2 * max(sds) - 5)
    return fig


def plot_fvi_check(check: Any) -> plt.Figure:
    """Theorem 3: an averager's FVI gaps fall at rate γ; least squares diverges on the two-state example."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.6))
    t = np.arange(1, len(check.averager_gaps) + 1)
    axes[0].semilogy(t, check.averager_gaps, label="3-NN averager on a random MDP")
    axes[0].semilogy(
        t, check.averager_gaps[0] * check.gamma ** (t - 1), linestyle=":", color="grey", label="γ^t"
    )
    axes[0].set_xlabel("sweep t")
    axes[0].set_ylabel("||V_{t+1} - V_t||∞")
    axes[0].legend()
    s = np.arange(len(check.counterexample_ls))
    axes[1].semilogy(s, check.counterexample_ls, label="least-squares linear fit")
    axes[1].semilogy(s, np.maximum(check.counterexample_avg, 1e-16), label="averager")
    axes[1].set_xlabel("sweep t")
    axes[1].set_ylabel("size of V_t (V* = 0)")
    axes[1].set_title(f"two-state example, γ = {check.gamma}")
    axes[1].legend()
    return fig


def plot_tree_partition(data: Any) -> plt.Figure:
    """Fig 3.1: (a) the partition of the input space by a regression tree; (b) the tree itself."""
    from sklearn.tree import plot_tree

    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.4), gridspec_kw={"width_ratios": [1, 1.5]})
    grid = np.linspace(0, 1, 200)
    xx, yy = np.meshgrid(grid, grid)
    z = data.tree.predict(np.column_stack([xx.ravel(), yy.ravel()])).reshape(xx.shape)
    axes[0].contourf(xx, yy, z, levels=20, cmap="viridis", alpha=0.85)
    axes[0].scatter(
        data.inputs[:, 0],
        data.inputs[:, 1],
        c=data.targets,
        s=6,
        cmap="viridis",
        edgecolors="k",
        linewidths=0.2,
    )
    axes[0].set_xlabel("x₁")
    axes[0].set_ylabel("x₂")
    axes[0].set_title("(a) the regions of the leaves")
    axes[0].grid(False)
    plot_tree(
        data.tree,
        ax=axes[1],
        feature_names=["x₁", "x₂"],
        impurity=False,
        filled=True,
        fontsize=7,
        precision=2,
    )
    axes[1].set_title("(b) the tree")
    return fig


def plot_road(snapshot: Any) -> plt.Figure:
    """Fig 5.1: the road, forward up, cars coloured by speed, the ego in red."""
    use_style()
    fig, ax = plt.subplots(figsize=(2.6, 7.0))
    ax.imshow(snapshot.road)
    ax.set_title(f"ego (red) at {snapshot.ego_mph:.0f} mph", fontsize=9)
    ax.axis("off")
    return fig


def plot_safety_and_perception(snapshot: Any) -> plt.Figure:
    """Fig 5.2: (a) the cells the safety system checks (red: blocking); (b) the perception grid."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(5.2, 7.0))
    crop = slice(300, 1300)  # around the ego (the images are drawn at scale 2)
    for ax, image, title in (
        (axes[0], snapshot.safety, "(a) safety system"),
        (axes[1], snapshot.perception, "(b) perception grid"),
    ):
        ax.imshow(image[crop])
        ax.set_title(title, fontsize=9)
        ax.axis("off")
    lanes, ahead, behind = snapshot.window
    axes[1].set_xlabel(f"lanes_side {lanes}, ahead {ahead}, behind {behind}")
    return fig


def plot_relative_grid(snapshot: Any) -> plt.Figure:
    """Fig 5.4 (reconstructed): the relative grid beside the road it encodes."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(5.2, 6.0), gridspec_kw={"width_ratios": [1, 1]})
    axes[0].imshow(snapshot.perception[600:1300])
    axes[0].set_title("road and window", fontsize=9)
    axes[1].imshow(snapshot.relative)
    axes[1].set_title("relative grid:\ncar speed − ego speed", fontsize=9)
    for ax in axes:
        ax.axis("off")
    return fig


def plot_cross_check(data: Any) -> plt.Figure:
    """The same learners on both simulators (mean speed), and the crash rate on highway-env."""
    use_style()
    names = ["idle", "random", "FQI", "DQN"]
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8), gridspec_kw={"width_ratios": [2, 1]})
    x = np.arange(len(names))
    he = [data.highway_env[n].mph for n in names]
    axes[0].bar(
        x - 0.2,
        [data.deeptraffic[n] for n in names],
        width=0.4,
        label="DeepTraffic (mean over the evaluation runs)",
    )
    axes[0].bar(
        x + 0.2,
        [h.mean() for h in he],
        width=0.4,
        yerr=[h.std(ddof=1) if len(h) > 1 else 0 for h in he],
        capsize=3,
        label=f"highway-fast-v0 ({len(he[0])} episodes, crashes count 0 mph after)",
    )
    axes[0].set_xticks(x, ["do-nothing / idle", "random", "FQI (random batch)", "DQN"])
    axes[0].set_ylabel("mean speed (mph)")
    axes[0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=2)
    axes[1].bar(x, [data.highway_env[n].crashed.mean() for n in names], color="#D55E00")
    axes[1].set_xticks(x, names)
    axes[1].set_ylim(0, 1)
    axes[1].set_ylabel("share of highway-env episodes ending in a crash")
    return fig


# --- tables -------------------------------------------------------------------------------------------


def _setting_value(value: Any) -> str:
    """A setting's value for the table: a nested configuration by the fields where it leaves its defaults."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        changed = [
            f"{f.name}={getattr(value, f.name)!r}"
            for f in dataclasses.fields(value)
            if f.default is not dataclasses.MISSING and getattr(value, f.name) != f.default
        ]
        return f"{type(value).__name__}({', '.join(changed)})"
    if isinstance(value, int | np.integer) and not isinstance(value, bool):
        return f"{int(value):,}"
    return repr(value)


def provenance_html(config: Any) -> Any:
    """The settings of ``config`` as an HTML table: setting, value, provenance and meaning (built from
    :func:`thesis_lib.core.config.provenance_table`; every cell HTML-escaped)."""
    from IPython.display import HTML

    rows = "".join(
        "<tr>"
        + "".join(
            f"<td>{html.escape(cell)}</td>"
            for cell in (row["name"], _setting_value(row["value"]), row["provenance"], row["doc"])
        )
        + "</tr>"
        for row in provenance_table(config)
    )
    head = "".join(f"<th>{h}</th>" for h in ("setting", "value", "provenance", "meaning"))
    return HTML(
        f'<table class="highway-table"><caption>{html.escape(type(config).__name__)}</caption>'
        f"<thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>"
    )


# --- the Part's figures, registered: id -> (compute, plot) ---------------------------------------------

register_figure("highway/baselines", compute=experiments.baselines, plot=plot_dt_baselines)
register_figure("highway/fig-5.5", compute=experiments.fig_5_5, plot=plot_fqi_iterations)
register_figure("highway/fig-5.6", compute=experiments.fig_5_6, plot=plot_batch_rewards)
register_figure("highway/fqi-bound", compute=experiments.fqi_bound, plot=plot_fqi_bound)
register_figure("highway/dqn-learning-curve", compute=experiments.dqn_experiment, plot=plot_dqn_curve)
register_figure("highway/fig-5.3", compute=experiments.fig_5_3, plot=plot_network)
register_figure("highway/data-efficiency", compute=experiments.data_efficiency, plot=plot_data_efficiency)
register_figure("highway/tree-families", compute=experiments.tree_families, plot=plot_tree_families)
register_figure("highway/fvi-gordon", compute=experiments.fvi_check, plot=plot_fvi_check)
register_figure("highway/fig-3.1", compute=experiments.fig_3_1, plot=plot_tree_partition)
register_figure("highway/fig-5.1", compute=experiments.fig_5_1, plot=plot_road)
register_figure("highway/fig-5.2", compute=experiments.fig_5_2, plot=plot_safety_and_perception)
register_figure("highway/fig-5.4", compute=experiments.fig_5_4, plot=plot_relative_grid)
register_figure("highway/highway-env", compute=cross_check.cross_check, plot=plot_cross_check)
register_figure("highway/thesis-scale", compute=scale.scale_comparison, plot=plot_scale_comparison)
register_figure("highway/fig-5.5-seeds", compute=scale.seed_spread, plot=plot_seed_spread)
register_figure("highway/clones", compute=clones.clones, plot=plot_clones)
