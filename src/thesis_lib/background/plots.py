"""The Background chapter's figures, drawn from the data of :mod:`thesis_lib.background.experiments`.

Each function takes what an experiment returned and gives back a ``matplotlib.figure.Figure``; curves
over seeds are the mean with a 95% t band.
"""

from __future__ import annotations

from typing import Any

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np

from thesis_lib.background import experiments
from thesis_lib.core.registry import register_figure
from thesis_lib.core.style import band, use_style


def plot_dp_convergence(data: Any) -> plt.Figure:
    """Max-norm error of value iteration (left, with the ``gamma^k`` contraction envelope) and of
    policy iteration (right) against iterations, one line per random MDP. An exact zero, which
    policy iteration reaches, is drawn at the floor of the axis."""
    use_style()
    fig, (ax_vi, ax_pi) = plt.subplots(
        1, 2, figsize=(10, 4), sharey=True, gridspec_kw={"width_ratios": [2, 1]}
    )
    floor = 1e-15
    for vi, pi in zip(data.vi_error, data.pi_error):
        ax_vi.semilogy(np.maximum(vi, floor), color="C0", alpha=0.4, lw=1)
        ax_pi.semilogy(np.maximum(pi, floor), color="C1", alpha=0.6, lw=1, marker="o", ms=3)
    sweeps = np.arange(data.vi_error.shape[1])
    ax_vi.semilogy(
        sweeps,
        np.nanmax(data.vi_error[:, 0]) * data.config.gamma**sweeps,
        "k--",
        lw=1,
        label=r"$\gamma^k \max \|V_0 - V^*\|_\infty$",
    )
    ax_vi.set_ylim(floor / 3, None)
    ax_vi.set_xlabel("sweeps of $T^*$")
    ax_vi.set_ylabel(r"$\|V_k - V^*\|_\infty$")
    ax_vi.set_title("value iteration (Algorithm 1)")
    ax_vi.legend()
    ax_pi.set_xlabel("improvement steps")
    ax_pi.set_title("policy iteration (Algorithm 2)")
    ax_pi.xaxis.set_major_locator(mpl.ticker.MaxNLocator(integer=True))
    fig.suptitle(
        f"{len(data.vi_error)} random MDPs, |S| = {data.config.n_states}, "
        f"|A| = {data.config.n_actions}, γ = {data.config.gamma}; "
        f"errors below {floor:g} (exact zeros) drawn at {floor:g}"
    )
    return fig


def plot_td_curves(data: Any) -> plt.Figure:
    """Learning curves of SARSA and Q-learning: value error and policy loss against episodes."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for label in data.value_error:
        style = {"linestyle": "-" if data.epsilon_scale[label] == 1.0 else "--"}
        band(axes[0], data.episodes, data.value_error[label], label=label, **style)
        band(axes[1], data.episodes, data.policy_loss[label], label=label, **style)
    axes[0].set_yscale("log")
    axes[0].set_ylabel(r"$\|\max_a Q_k(\cdot, a) - V^*\|_\infty$")
    axes[1].set_yscale("symlog", linthresh=1e-2)
    axes[1].set_ylabel(r"$\mu^\top (V^* - V^{\pi_k})$, $\pi_k$ greedy in $Q_k$")
    for ax in axes:
        ax.set_xlabel("episode")
    axes[0].legend()
    fig.suptitle(f"Mean over {data.n_seeds} seeds with 95% t bands")
    return fig


_ARROWS = {0: (0, -0.35), 1: (0.35, 0), 2: (0, 0.35), 3: (-0.35, 0)}  # up, right, down, left (x, y)


def _draw_policy(ax: plt.Axes, data: Any, policy: np.ndarray, title: str) -> mpl.image.AxesImage:
    rows, cols = len(data.layout), len(data.layout[0])
    grid = np.full((rows, cols), np.nan)
    grid[data.cells[:, 0], data.cells[:, 1]] = data.v_star
    image = ax.imshow(grid, cmap="viridis")
    walls = np.array([[ch == "#" for ch in row] for row in data.layout], dtype=float)
    ax.imshow(np.where(walls == 1, 1.0, np.nan), cmap="Greys", vmin=0, vmax=1.2)
    for state, (r, c) in enumerate(data.cells):
        if data.layout[r][c] == "G":
            ax.text(c, r, "G", ha="center", va="center", color="white", fontweight="bold")
            continue
        dx, dy = _ARROWS[int(policy[state])]
        wrong = data.q_star[state, int(policy[state])] < data.v_star[state] - 1e-9  # not a maximiser
        ax.arrow(
            c - dx / 2,
            r - dy / 2,
            dx,
            dy,
            head_width=0.18,
            length_includes_head=True,
            color="#D55E00" if wrong else "white",
        )
    ax.set_title(title)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.grid(False)
    return image


def plot_greedy_policies(data: Any) -> plt.Figure:
    """``V*`` as a heat map with an optimal policy, and the final greedy policies of seed 0 (orange:
    an action that is not optimal, ``Q*(s, a) < V*(s)``)."""
    use_style()
    panels = [("optimal (policy iteration)", data.optimal_policy)] + [
        (label, policy) for label, policy in data.final_policy.items()
    ]
    fig, axes = plt.subplots(1, len(panels), figsize=(3.0 * len(panels), 3.4))
    for ax, (title, policy) in zip(axes, panels):
        image = _draw_policy(ax, data, policy, title)
    fig.colorbar(image, ax=axes, shrink=0.8, label="$V^*(s)$")
    return fig


# --- the Part's figures, registered: id -> (compute, plot) ---------------------------------------------

register_figure("background/vi-vs-pi", compute=experiments.dp_convergence, plot=plot_dp_convergence)
register_figure("background/td-learning-curves", compute=experiments.td_curves, plot=plot_td_curves)
register_figure("background/greedy-policy", compute=experiments.greedy_policies, plot=plot_greedy_policies)
