"""Figures of Part II (thesis 001): training curves, evaluation suites, ablations, claims inputs.

Every function takes the plain data that :mod:`thesis_lib.navigation.experiments` (or
:mod:`~thesis_lib.navigation.ablation`, :mod:`~thesis_lib.navigation.ladder`) returned and gives back a
``matplotlib.figure.Figure``. Curves over seeds are the mean with a 95% t band (one seed:
the line alone).
"""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from thesis_lib.core.registry import register_figure
from thesis_lib.core.style import band, use_style
from thesis_lib.navigation import (
    ablation,
    deployment,
    discrete,
    experiments,
    ladder,
    plots_deploy,
    plots_world,
    world,
)

OUTCOME_COLOURS = {"goal": "#009E73", "collision": "#D55E00", "timeout": "#999999"}
SENSOR_STYLE = {"laser": "-", "depth": "--"}


def _sensor_style(label: str) -> str:
    """The line style of the sensor that ``label`` names first ("depth, working agent": dashed)."""
    return next((style for sensor, style in SENSOR_STYLE.items() if label.startswith(sensor)), "-")


def plot_training(curves: dict[str, Any]) -> plt.Figure:
    """R1-R6: return, outcome rates, evaluation success, critic, episode length, noise, per run label
    (laser solid, depth dashed)."""
    use_style()
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    (ret, rates, evals), (critic, steps, noise) = axes
    for label, c in curves.items():
        x, ls = c.centres / 1000, _sensor_style(label)
        band(ret, x, c.values["return"], label=label, linestyle=ls)
        for outcome, colour in OUTCOME_COLOURS.items():
            band(rates, x, c.rates[outcome], label=f"{label}: {outcome}", color=colour, linestyle=ls)
        band(
            evals,
            c.eval_steps / 1000,
            c.eval_success,
            label=f"{label}: goal",
            color=OUTCOME_COLOURS["goal"],
            linestyle=ls,
            marker="o",
            markersize=3,
        )
        band(
            evals,
            c.eval_steps / 1000,
            c.eval_collision,
            label=f"{label}: collision",
            color=OUTCOME_COLOURS["collision"],
            linestyle=ls,
            marker="o",
            markersize=3,
        )
        band(critic, x, c.values["critic_loss"], label=f"{label}: critic loss", linestyle=ls, color="#0072B2")
        band(critic, x, c.values["mean_q"], label=f"{label}: mean Q(s, µ(s))", linestyle=ls, color="#CC79A7")
        band(steps, x, c.values["steps"], label=label, linestyle=ls)
        band(noise, x, c.values["epsilon"], label=f"{label}: ε", linestyle=ls, color="#E69F00")
        band(
            noise,
            x,
            c.values["mean_abs_noise"],
            label=f"{label}: mean |a − µ(s)|",
            linestyle=ls,
            color="#56B4E9",
        )
    ret.set(title="(R1, R2) return per episode", xlabel="env steps (thousands)", ylabel="return")
    rates.set(
        title="(R3) outcomes of training episodes",
        xlabel="env steps (thousands)",
        ylabel="fraction",
        ylim=(-0.02, 1.02),
    )
    evals.set(
        title="deterministic evaluation while training",
        xlabel="env steps (thousands)",
        ylabel="fraction",
        ylim=(-0.02, 1.02),
    )
    critic.set(title="(R4) critic loss and mean Q", xlabel="env steps (thousands)", yscale="symlog")
    steps.set(title="(R5) steps per episode", xlabel="env steps (thousands)", ylabel="steps")
    noise.set(title="(R6) exploration", xlabel="env steps (thousands)", ylabel="ε, |noise|")
    for ax in axes.flat:
        ax.legend(fontsize=7)
    return fig


def _rates_with_ci(evals: list[Any], outcome: str) -> tuple[float, float, float]:
    """The rate over seeds and episodes and its 95% interval (:func:`~.experiments.outcome_interval`:
    two-way t over seeds and layouts; Wilson over the episodes of one seed)."""
    i = experiments.outcome_interval(evals, outcome)
    return i.estimate, i.low, i.high


def _outcome_bars(ax: plt.Axes, groups: list[str], evals: dict[str, list[Any]]) -> None:
    _interval_bars(ax, groups, lambda g, outcome: _rates_with_ci(evals[g], outcome))


def _interval_bars(ax: plt.Axes, groups: list[str], rate) -> None:
    """Goal, collision and time-out bars per group, ``rate(group, outcome) -> (rate, low, high)``."""
    x, width = np.arange(len(groups)), 0.27
    for i, (outcome, colour) in enumerate(OUTCOME_COLOURS.items()):
        stats = np.array([rate(g, outcome) for g in groups])
        ax.bar(
            x + (i - 1) * width,
            stats[:, 0],
            width,
            color=colour,
            label=outcome,
            yerr=np.abs(stats[:, 1:].T - stats[:, 0]),
            capsize=2,
            error_kw={"elinewidth": 0.8},
        )
    ax.set_xticks(x, groups, rotation=20, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("fraction of episodes")


def plot_suites(table: dict[tuple[str, str], list[Any]]) -> plt.Figure:
    """R8: outcome rates per suite, one panel per agent group (the trained agents of each sensor, and
    the reactive controller of each sensor)."""
    use_style()
    groups = list(dict.fromkeys(label for label, _ in table))
    suites = list(dict.fromkeys(name for _, name in table))
    cols = 2 if len(groups) > 1 else 1
    rows = -(-len(groups) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 3.6 * rows), sharey=True, squeeze=False)
    for ax, label in zip(axes.flat, groups):
        _outcome_bars(ax, suites, {name: table[(label, name)] for name in suites})
        n = len(table[(label, suites[0])])
        ax.set_title(label if label.endswith("controller") else f"{label} ({n} seed{'s' if n != 1 else ''})")
        ax.legend(fontsize=8)
    for ax in list(axes.flat)[len(groups) :]:
        ax.set_visible(False)
    return fig


def plot_behaviour(data: Any) -> plt.Figure:
    """Per episode, mean linear command against mean absolute angular command, coloured by outcome;
    dashed lines at the thresholds (``data.still``, ``data.circling``) that name a time-out "stayed
    in place" and "circled"."""
    use_style()
    cols = min(2, len(data.groups))
    rows = -(-len(data.groups) // cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(5.2 * cols, 4 * rows), sharex=True, sharey=True, squeeze=False
    )
    for ax, (label, evals) in zip(axes.flat, data.groups.items()):
        for outcome, colour in OUTCOME_COLOURS.items():
            x = np.concatenate([e.mean_linear[e.outcome == outcome] for e in evals])
            y = np.concatenate([e.mean_turn[e.outcome == outcome] for e in evals])
            ax.scatter(x, y, s=12, alpha=0.6, color=colour, label=f"{outcome} ({x.size})")
        ax.axvline(data.still, color="0.3", ls="--", lw=0.8)
        ax.axhline(data.circling, color="0.3", ls="--", lw=0.8)
        ax.set(
            xlim=(-0.02, 1.02),
            ylim=(-0.02, 1.02),
            title=f"{label}, E0 ({len(evals)} seed{'s' if len(evals) != 1 else ''})",
        )
        ax.legend(loc="best", fontsize=8)  # the dots may fill any corner
    for ax in axes[-1]:
        ax.set_xlabel("mean linear command (of v_max)")
    for ax in axes[:, 0]:
        ax.set_ylabel("mean |angular command| (of omega_max)")
    for ax in list(axes.flat)[len(data.groups) :]:
        ax.set_visible(False)
    return fig


def plot_trajectories(paths: list[Any]) -> plt.Figure:
    """R7: the trained policy's paths, one panel per episode."""
    use_style()
    fig, axes = plt.subplots(2, 3, figsize=(10, 6.8))
    for ax, t in zip(axes.flat, paths):
        for polygon in t.obstacles:
            ax.fill(polygon[:, 0], polygon[:, 1], color="#C0392B")
        ax.add_patch(plt.Rectangle(t.target - 0.5, 1, 1, color="#27AE60"))
        ax.plot(t.path[:, 0], t.path[:, 1], color="#0072B2", lw=1.5)
        ax.plot(*t.path[0, :2], "o", color="#0072B2")
        ax.set(
            xlim=(0, t.arena_size),
            ylim=(0, t.arena_size),
            aspect="equal",
            xticks=[],
            yticks=[],
            title=f"{t.outcome}, {len(t.path) - 1} steps",
        )
        ax.grid(False)
    return fig


def plot_robustness(data: Any) -> plt.Figure:
    """R9: success (and collisions) against sensor-noise multiples and observation latency."""
    use_style()
    fig, (noise, latency) = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for ax, xs, evals, label in (
        (noise, data.noise_scales, data.noise, "multiple of the E2 sensor noise"),
        (latency, data.latencies, data.latency, "observation latency (control steps)"),
    ):
        for outcome in ("goal", "collision"):
            stats = np.array([_rates_with_ci([e], outcome) for e in evals])
            ax.errorbar(
                xs,
                stats[:, 0],
                yerr=np.abs(stats[:, 1:].T - stats[:, 0]),
                marker="o",
                capsize=3,
                color=OUTCOME_COLOURS[outcome],
                label=outcome,
            )
        ax.set(xlabel=label, ylim=(-0.02, 1.02))
        ax.legend()
    noise.set_ylabel("fraction of episodes")
    return fig


def plot_reference(ref: Any) -> plt.Figure:
    """One of our agents against stable-baselines3's: training return and goal rate, and E0 outcomes."""
    use_style()
    fig, (ret, goal, bars) = plt.subplots(1, 3, figsize=(12, 3.8))
    x = ref.ours.centres / 1000
    band(ret, x, ref.ours.values["return"], label=ref.ours_label)
    ret.plot(x, ref.sb3_binned_return, label=ref.sb3_label)
    band(goal, x, ref.ours.rates["goal"], label=ref.ours_label)
    goal.plot(x, ref.sb3_binned_goal, label=ref.sb3_label)
    ret.set(xlabel="env steps (thousands)", ylabel="return per training episode")
    goal.set(xlabel="env steps (thousands)", ylabel="goal rate of training episodes", ylim=(-0.02, 1.02))
    _outcome_bars(bars, ["thesis_lib", "SB3"], {"thesis_lib": ref.ours_e0, "SB3": [ref.sb3.e0]})
    bars.set_title("deterministic policy on E0")
    for ax in (ret, goal, bars):
        ax.legend(fontsize=8)
    return fig


def plot_ablations(results: Any) -> plt.Figure:
    """E0 outcomes and path quality of every ablation, and their evaluation curves while training."""
    use_style()
    names = results.names
    labels = [f"{name} *" if name in results.stored else name for name in names]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    bars, quality, curves = axes
    _outcome_bars(bars, labels, {label: results.evals[(name, "E0")] for label, name in zip(labels, names)})
    bars.set_title("E0 outcomes")
    bars.legend(fontsize=8)
    x = np.arange(len(names))
    clearance = [np.mean([np.nanmean(e.mean_clearance) for e in results.evals[(n, "E0")]]) for n in names]
    ratio = [np.mean([e.mean_path_ratio for e in results.evals[(n, "E0")]]) for n in names]
    quality.bar(x - 0.2, clearance, 0.4, label="mean clearance (m)", color="#56B4E9")
    quality.bar(x + 0.2, ratio, 0.4, label="path / straight line (goals)", color="#E69F00")
    quality.set_xticks(x, labels, rotation=20, ha="right")
    quality.set_title("path quality on E0")
    quality.legend(fontsize=8)
    for name, label in zip(names, labels):
        c = results.curves[name]
        curves.plot(c.steps / 1000, c.success.mean(axis=0), marker="o", markersize=3, label=label)
    curves.set(
        xlabel="env steps (thousands)",
        ylabel="evaluation goal rate",
        ylim=(-0.02, 1.02),
        title="while training",
    )
    curves.legend(fontsize=7)
    return fig


def plot_working_ablations(results: Any) -> plt.Figure:
    """The working agent and each of its ablations, one panel per suite they are scored on (goal,
    collision and time-out rates over the seeds and episodes, with 95% two-way t intervals over seeds and
    layouts), and their evaluations while training."""
    use_style()
    suites = list(dict.fromkeys(suite for _, suite in results.evals))
    fig, axes = plt.subplots(1, len(suites) + 1, figsize=(4.2 * (len(suites) + 1), 4.2))
    labels = {name: f"{name} *" if name in results.stored else name for name in results.names}
    for ax, suite_name in zip(axes, suites):

        def pooled(name: str, outcome: str, suite_name: str = suite_name) -> tuple[float, float, float]:
            i = experiments.outcome_interval(results.evals[(name, suite_name)], outcome)
            return i.estimate, i.low, i.high

        _interval_bars(ax, results.names, pooled)
        ax.set_xticks(
            np.arange(len(results.names)), [labels[n] for n in results.names], rotation=20, ha="right"
        )
        ax.set_title(suite_name)
    axes[0].legend(fontsize=8)
    curves = axes[-1]
    for name in results.names:
        c = results.curves[name]
        curves.plot(c.steps / 1000, c.success.mean(axis=0), marker="o", markersize=3, label=labels[name])
    curves.set(xlabel="env steps (thousands)", ylabel="evaluation goal rate", ylim=(-0.02, 1.02))
    curves.set_title("E0 while training (mean over seeds)")
    curves.legend(fontsize=7)
    return fig


def plot_early_exploration(table: dict[str, list[Any]]) -> plt.Figure:
    """C4: executed linear velocities and outcomes of the first episodes under each exploration rule."""
    use_style()
    fig, (hist, bars) = plt.subplots(1, 2, figsize=(11, 3.8))
    for rule, runs in table.items():
        v = np.concatenate([r.v for r in runs])
        hist.hist(
            v,
            bins=40,
            range=(0, 1),
            histtype="step",
            density=True,
            lw=1.5,
            label=f"{rule}: {np.mean(v < 0.05):.0%} of steps below 0.05",
        )
    hist.set(
        xlabel="executed linear velocity (normalised)",
        ylabel="density",
        title="first episodes, untrained actor",
    )
    hist.legend(fontsize=7)
    rules = list(table)
    evals = {rule: runs for rule, runs in table.items()}
    _outcome_bars(bars, rules, evals)
    bars.set_title("their outcomes")
    bars.legend(fontsize=8)
    return fig


def plot_headline(groups: dict[str, list[Any]]) -> plt.Figure:
    """Every trained agent of the Part on the same fixed E0 episodes: goal, collision, time-out rates."""
    use_style()
    fig, ax = plt.subplots(figsize=(max(6.0, 1.1 * len(groups) + 2), 4))
    _outcome_bars(ax, list(groups), groups)
    ax.set_title("every trained agent on E0")
    ax.legend()
    return fig


def plot_ladder(data: Any) -> plt.Figure:
    """The ladder: E0 outcomes of every rung over its seeds, with 95% two-way t intervals over seeds and
    layouts, the reactive controller on the same episodes as a level line; and each rung's evaluations while
    training."""
    use_style()
    fig, (bars, curves) = plt.subplots(1, 2, figsize=(13, 4.6), gridspec_kw={"width_ratios": [1.5, 1]})

    def pooled(rung: str, outcome: str) -> tuple[float, float, float]:
        i = data.interval(rung, outcome)
        return i.estimate, i.low, i.high

    _interval_bars(bars, list(data.rungs), pooled)
    controller = data.controller.success
    bars.axhline(controller, color="k", lw=1, ls="--", label=f"reactive controller: goal {controller:.0%}")
    names = [f"{r}\n(stored)" if r in data.stored else r for r in data.rungs]
    bars.set_xticks(np.arange(len(names)), names, rotation=25, ha="right", fontsize=8)
    bars.set(ylim=(0, 1.05), ylabel="fraction of E0 episodes", title="each rung adds one change")
    bars.legend(fontsize=8, loc="upper left")
    colours = plt.cm.tab10(np.arange(len(data.rungs)) % 10)  # one colour per rung: the style cycles fewer
    for rung, colour in zip(data.rungs, colours):
        c = data.curves[rung]
        curves.plot(
            c.steps / 1000, c.success.mean(axis=0), marker="o", markersize=3, label=rung, color=colour
        )
    curves.axhline(controller, color="k", lw=1, ls="--")
    curves.set(xlabel="env steps (thousands)", ylabel="evaluation goal rate", ylim=(-0.02, 1.02))
    curves.set_title("while training (mean over seeds)")
    curves.legend(fontsize=7)
    return fig


# --- the Part's figures, registered: id -> (compute, plot) ---------------------------------------------

register_figure("navigation/fig-5.1", compute=world.fig_5_1, plot=plots_world.plot_sensors)
register_figure("navigation/fig-5.2", compute=world.fig_5_2, plot=plots_world.plot_layouts)
register_figure("navigation/reward", compute=world.reward, plot=plots_world.plot_reward)
register_figure("navigation/fig-5.3", compute=world.fig_5_3, plot=plots_world.plot_network)
register_figure("navigation/fig-5.4", compute=world.fig_5_4, plot=plots_world.plot_network)
register_figure("navigation/table-5.1", compute=world.table_5_1, plot=plots_world.plot_noise)
register_figure("navigation/training", compute=experiments.thesis_training, plot=plot_training)
register_figure("navigation/training-working", compute=experiments.training, plot=plot_training)
register_figure("navigation/suites", compute=experiments.suites, plot=plot_suites)
register_figure("navigation/behaviour", compute=experiments.behaviour, plot=plot_behaviour)
register_figure("navigation/trajectories", compute=experiments.trajectories, plot=plot_trajectories)
register_figure("navigation/robustness", compute=experiments.robustness, plot=plot_robustness)
register_figure("navigation/sb3-reference", compute=experiments.sb3_reference, plot=plot_reference)
register_figure("navigation/sb3-td3", compute=experiments.sb3_td3_reference, plot=plot_reference)
register_figure("navigation/ablations", compute=ablation.ablations, plot=plot_ablations)
register_figure(
    "navigation/working-ablations", compute=ablation.working_ablations, plot=plot_working_ablations
)
register_figure(
    "navigation/early-exploration", compute=ablation.early_exploration, plot=plot_early_exploration
)
register_figure("navigation/latency", compute=deployment.latency_figure, plot=plots_deploy.plot_latency)
register_figure(
    "navigation/node-timeline", compute=deployment.node_timeline, plot=plots_deploy.plot_node_timeline
)
register_figure("navigation/node-graph", compute=deployment.node_graph, plot=plots_deploy.plot_node_graph)
register_figure("navigation/watchdog", compute=deployment.watchdog_timeline, plot=plots_deploy.plot_watchdog)
register_figure("navigation/headline", compute=discrete.headline, plot=plot_headline)
register_figure("navigation/ladder", compute=ladder.ladder, plot=plot_ladder)
