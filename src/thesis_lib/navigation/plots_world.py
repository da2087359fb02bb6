"""The figures of Part II's world and agent pages (thesis 001 Figs 5.1-5.4, Table 5.1, eq. 5.3).

Each function takes the plain data of :mod:`thesis_lib.navigation.world` and returns a
matplotlib Figure in the book's style (:func:`thesis_lib.core.style.use_style`). Scenes are redrawn
with :func:`thesis_lib.navigation.render.draw_layout`, the same drawing as the animation frames,
on an environment placed back into the scene's obstacles, pose and target. :func:`table_html` turns
rows into an HTML table for a notebook output.
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import HTML
from matplotlib.patches import FancyBboxPatch

from thesis_lib.core.style import use_style
from thesis_lib.navigation.env import MaplessNavEnv, NavConfig
from thesis_lib.navigation.render import OBSTACLE, ROBOT, TARGET, animate, draw_layout, render_frame
from thesis_lib.navigation.world import scene_env

SENSOR_LABELS = {"laser": "simulated laser scanner", "depth": "simulated depth camera"}
SENSOR_NAMES = {"laser": "laser scanner", "depth": "depth camera"}
READING_LABELS = {"template": "template reading (default)", "ou": "true OU process"}


# --- tables -----------------------------------------------------------------------------------------


def _cell(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, (int, np.integer)):
        return f"{int(value):,}"
    if isinstance(value, (float, np.floating)):
        return f"{float(value):g}"
    return str(value)


def table_html(
    rows: Sequence[Mapping[str, Any] | Sequence[Any]], columns: Sequence[str] | Mapping[str, str]
) -> Any:
    """``rows`` as an HTML table (an IPython display object; notebook outputs do not render Markdown tables).

    ``columns`` is either a list of headers (``rows`` are then sequences, read by position, or
    mappings, read by header) or a mapping ``{key: header}`` (``rows`` are mappings, read by key).
    Integers get thousands separators; every cell is HTML-escaped.
    """

    if isinstance(columns, Mapping):
        keys, headers = list(columns), list(columns.values())
    else:
        keys, headers = list(columns), list(columns)
    body = []
    for row in rows:
        values = [row.get(k, "") for k in keys] if isinstance(row, Mapping) else list(row)
        if len(values) != len(headers):
            raise ValueError(f"a row has {len(values)} cells for {len(headers)} columns: {values!r}")
        body.append("<tr>" + "".join(f"<td>{html.escape(_cell(v))}</td>" for v in values) + "</tr>")
    head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
    return HTML(
        f'<table class="nav-table"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'
    )


def animation_html(frames: Sequence[np.ndarray], fps: int = 5) -> Any:
    """RGB ``frames`` as a self-contained HTML animation (:func:`thesis_lib.navigation.render.animate`)
    for a notebook output."""
    return HTML(animate(frames, fps=fps))


# --- scenes (Figs 5.1, 5.2) ---------------------------------------------------------------------------


def _scene_env(scene: Any) -> MaplessNavEnv:
    """An environment placed back into ``scene`` (its obstacles, robot pose and target)."""
    return scene_env(scene)


def _zoom(ax: plt.Axes, scene: Any, half: float = 6.0) -> None:
    """A square window of side ``2 half`` around the robot, shifted to stay inside the arena."""
    L, pad = scene.arena_size, 0.4
    for centre, setter in zip(scene.pose[:2], (ax.set_xlim, ax.set_ylim)):
        lo = min(max(centre - half, -pad), L + pad - 2 * half)
        setter(lo, lo + 2 * half)


def plot_sensors(data: Any) -> plt.Figure:
    """Fig 5.1: one layout seen by the laser (a) and the depth camera (b), each view centred on the
    robot, and (c) the 16 normalised ranges each sensor hands to the agent, against the beam angle."""
    use_style()
    fig = plt.figure(figsize=(10.0, 8.2))
    grid = fig.add_gridspec(2, 2, height_ratios=[2.2, 1.0])
    for k, scene in enumerate((data.laser, data.depth)):
        ax = fig.add_subplot(grid[0, k])
        draw_layout(ax, _scene_env(scene))
        ox, oy = scene.origin
        ax.plot([ox], [oy], marker="o", color="black", markersize=4, zorder=7)
        _zoom(ax, scene)
        ax.grid(False)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        hits = int(np.sum(scene.ranges < scene.max_range))
        ax.set_title(
            f"({'ab'[k]}) {SENSOR_LABELS[scene.sensor]}: {len(scene.ranges)} beams over "
            f"{scene.fov_deg:.0f}°\nfrom the {'centre' if scene.sensor == 'laser' else 'front edge'}; "
            f"{hits} return within {scene.max_range:g} m",
            fontsize=10,
        )
    ax = fig.add_subplot(grid[1, :])
    for scene, colour, marker in ((data.laser, "C0", "o"), (data.depth, "C1", "s")):
        ax.plot(
            np.degrees(scene.beam_angles),
            scene.observation[: len(scene.ranges)],
            color=colour,
            marker=marker,
            markersize=4,
            label=f"{scene.sensor}: observation[0:16] = range / {scene.max_range:g} m",
        )
    ax.axhline(
        scene.collision_range / scene.max_range,
        color=OBSTACLE,
        linestyle=":",
        linewidth=1.2,
        label="1 m collision range",
    )
    ax.set_xlim(95, -95)  # index 0 is the rightmost beam: draw right on the right, as seen from above
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("beam angle in the robot frame [deg]: left (+) to right (−), as seen from above")
    ax.set_ylabel("normalised range")
    ax.set_title("(c) the 16 range inputs of each sensor", fontsize=10)
    ax.legend(loc="lower left", fontsize=8)
    fig.suptitle(
        f"The same layout, robot pose and target (seed {data.laser.seed}); beams coloured red (near) "
        f"to green ({data.laser.max_range:g} m, no return)",
        fontsize=10,
    )
    return fig


def plot_layouts(data: Any) -> plt.Figure:
    """Fig 5.2: a sampled training layout for the laser (a) and the depth camera (b): walls, red
    obstacles, the green target (dotted: the 1 m goal radius), the robot at its start pose, beams."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 5.4))
    for k, (ax, scene) in enumerate(zip(axes, (data.laser, data.depth))):
        draw_layout(ax, _scene_env(scene))
        (x, y, _), (tx, ty) = scene.pose, scene.target
        ax.plot([x, tx], [y, ty], color="grey", linestyle="--", linewidth=0.9, zorder=3)
        label_box = dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0)
        ax.annotate(
            "start",
            (x, y),
            xytext=(0, -24),
            textcoords="offset points",
            ha="center",
            fontsize=8,
            color=ROBOT,
            fontweight="bold",
            bbox=label_box,
            zorder=8,
        )
        ax.annotate(
            "target",
            (tx, ty),
            xytext=(0, 16),
            textcoords="offset points",
            ha="center",
            fontsize=8,
            color=TARGET,
            fontweight="bold",
            bbox=label_box,
            zorder=8,
        )
        ax.grid(False)
        ax.set_xlabel("x [m]")
        if k == 0:
            ax.set_ylabel("y [m]")
        ax.set_title(
            f"({'ab'[k]}) for training with the {SENSOR_NAMES[scene.sensor]} (seed {scene.seed}):\n"
            f"{len(scene.obstacles)} obstacles, start-to-target {scene.target_distance:.1f} m",
            fontsize=10,
        )
    return fig


# --- the reward ----------------------------------------------------------------------------------------


def plot_reward(data: Any) -> plt.Figure:
    """Eq. 5.3's non-terminal reward against the clearance ``n``, one line per normalised target
    distance, under the ratio reading (a) and the product reading (b); a marker at the clearance each
    reading prefers. Below the 1 m collision range the episode ends with -100 instead."""
    use_style()
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0))
    readings = (
        ("ratio", data.ratio, r"ratio $-\hat d/n^2$ (the book's reading)"),
        ("product", data.product, r"product $-\hat d\,n^2$ (the literal extraction)"),
    )
    for ax, (name, values, title) in zip(axes, readings):
        ax.axvspan(0.0, data.collision_range, color=OBSTACLE, alpha=0.12, linewidth=0)
        ax.text(
            data.collision_range / 2,
            0.5,
            f"collision\n{data.collision_reward:+g}, terminal",
            transform=ax.get_xaxis_transform(),
            ha="center",
            va="center",
            fontsize=8,
            color="#7f1010",
        )
        for i, d_hat in enumerate(data.d_hat):
            (line,) = ax.plot(
                data.clearance, values[i], label=rf"$\hat d$ = {d_hat:g} ({data.distance[i]:.1f} m)"
            )
            best = data.best_clearance[name][i]
            ax.plot(
                [best],
                [values[i][np.argmin(np.abs(data.clearance - best))]],
                marker="*",
                markersize=11,
                color=line.get_color(),
                linestyle="none",
            )
        ax.set_xlim(0.0, data.clearance[-1] + 0.1)
        ax.set_xlabel("clearance n: smallest range reading [m]")
        ax.set_title(
            f"({'ab'[readings.index((name, values, title))]}) {title}\n"
            f"best clearance (★): {data.best_clearance[name][0]:g} m",
            fontsize=10,
        )
    axes[0].set_ylabel("step reward (non-terminal)")
    axes[1].legend(loc="lower left", fontsize=8)
    fig.suptitle(
        r"Eq. 5.3 between the terminal rewards: $\hat d = d / D$, $D = 20\sqrt{2}$ m; "
        "the thesis asks that the agent “maximize the distance to the nearest obstacle”",
        fontsize=10,
    )
    return fig


# --- the networks --------------------------------------------------------------------------------------

_BOX_W, _BOX_H, _COL_W, _ROW_H = 2.55, 0.66, 2.85, 1.0
_FACES = {
    "input": "#e8e8e8",
    "wide": "#d6e6f5",
    "linear": "#d9f0e3",
    "merge": "#f3e2ef",
    "head": "#fbe5d0",
    "output": "#e8e8e8",
}


def _box(ax: plt.Axes, x: float, y: float, text: str, face: str, *, dashed: bool = False) -> None:
    ax.add_patch(
        FancyBboxPatch(
            (x - _BOX_W / 2, y - _BOX_H / 2),
            _BOX_W,
            _BOX_H,
            boxstyle="round,pad=0.02,rounding_size=0.08",
            facecolor=face,
            edgecolor="#404040",
            linewidth=0.8,
            linestyle="--" if dashed else "-",
            zorder=2,
        )
    )
    ax.text(x, y, text, ha="center", va="center", fontsize=7.5, zorder=3)


def _arrow(ax: plt.Axes, start: tuple[float, float], end: tuple[float, float]) -> None:
    ax.annotate(
        "",
        xy=end,
        xytext=start,
        zorder=1,
        arrowprops=dict(arrowstyle="-|>", color="#505050", linewidth=0.8, shrinkA=0, shrinkB=0),
    )


def _land(x: float) -> float:
    """Where an arrow from column ``x`` lands on the top of a centred box: spread, but on the box."""
    return float(np.clip(0.35 * x, -0.4 * _BOX_W, 0.4 * _BOX_W))


def _block_text(block: Any) -> str:
    return f"{block.label}\n{block.total:,} params"


def plot_network(data: Any) -> plt.Figure:
    """Fig 5.3 or 5.4: the network as read off the torch module, at the thesis's widths: one column
    per input branch (top to bottom), the concatenation, the layers after it and the heads. Each box is
    a Dense layer with the normalisation and activation that follow it, and its parameter count
    (Keras-style, BN moving statistics included). Dashed boxes: reconstructed where the thesis text
    stops (the critic after the merge, A9)."""
    use_style()
    layout = data.full
    reconstructed = set(data.reconstructed)
    n_cols = len(layout.branches)
    depth = max(len(b.blocks) for b in layout.branches)
    n_rows = depth + 2 + len(layout.trunk) + 2
    fig_w, fig_h = max(n_cols, 3) * _COL_W * 0.92 + 0.6, n_rows * _ROW_H * 0.78 + 1.4
    fig, ax = plt.subplots(figsize=(fig_w, fig_h))
    xs = (np.arange(n_cols) - (n_cols - 1) / 2) * _COL_W
    half = _BOX_H / 2
    merge_y = -(depth + 1) * _ROW_H
    for x, branch in zip(xs, layout.branches):
        _box(ax, x, 0.0, f"input: {branch.io}", _FACES["input"])
        y = 0.0
        for block in branch.blocks:
            _arrow(ax, (x, y - half), (x, y - _ROW_H + half))
            y -= _ROW_H
            _box(ax, x, y, _block_text(block), _FACES["wide" if block.activation != "linear" else "linear"])
        _arrow(ax, (x, y - half), (_land(x), merge_y + half))
    merge_text = (
        f"concatenate\n{' + '.join(str(b.blocks[-1].units) for b in layout.branches)} = {layout.merge_width}"
    )
    _box(ax, 0.0, merge_y, merge_text, _FACES["merge"], dashed=False)
    y = merge_y
    for block in layout.trunk:
        _arrow(ax, (0.0, y - half), (0.0, y - _ROW_H + half))
        y -= _ROW_H
        _box(
            ax,
            0.0,
            y,
            _block_text(block),
            _FACES["wide"],
            dashed=block.modules[0].split(".")[0] in reconstructed,
        )
    head_y, out_y = y - _ROW_H, y - 2 * _ROW_H
    hx = (np.arange(len(layout.heads)) - (len(layout.heads) - 1) / 2) * _COL_W
    for x, head in zip(hx, layout.heads):
        _arrow(ax, (0.0, y - half), (x, head_y + half))
        block = head.blocks[0]
        _box(
            ax,
            x,
            head_y,
            f"{block.label}\n{block.total:,} params → {head.io}",
            _FACES["head"],
            dashed=head.name in reconstructed,
        )
        _arrow(ax, (x, head_y - half), (_land(x), out_y + half))
    _box(ax, 0.0, out_y, f"output: {layout.output}", _FACES["output"])
    span = max(n_cols, 3) * _COL_W / 2
    ax.set_xlim(-span, span)
    ax.set_ylim(out_y - 0.6, 0.6)
    ax.set_aspect("auto")
    ax.axis("off")
    name = (
        r"Actor $\mu(s \mid \theta^\mu)$" if layout.network == "actor" else r"Critic $Q(s, a \mid \theta^Q)$"
    )
    trained = data.trained
    lines = [
        f"{name}, read off thesis_lib.navigation.ddpg at the thesis's widths "
        f"{layout.width}/{layout.branch_width}: "
        f"{layout.total:,} parameters ({layout.non_trainable:,} non-trainable, {layout.bn_layers} BN layers)",
        f"profile “{data.profile}” trains the same topology at widths "
        f"{trained.width}/{trained.branch_width}: "
        f""
        f"{trained.total:,} parameters",
    ]
    if reconstructed:
        lines.append("dashed: reconstructed (A9), the thesis text stops at the merge")
    ax.set_title("\n".join(lines), fontsize=9)
    return fig


# --- exploration ---------------------------------------------------------------------------------------


def plot_noise(data: Any) -> plt.Figure:
    """Table 5.1 executed: the clipped actions ``v`` (top row) and ``omega`` (middle row) for a fixed
    actor output at three values of epsilon, under the template reading and a true OU process (the
    same normal draws); below, epsilon per episode (0.995 per episode, the book's schedule) and
    against environment steps for the alternative schedules."""
    use_style()
    fig = plt.figure(figsize=(10.5, 8.6))
    grid = fig.add_gridspec(3, 6, height_ratios=[1, 1, 1.15])
    steps = np.arange(data.template.shape[1])
    names, bounds = ("v", "ω"), ((0.0, 1.0), (-1.0, 1.0))
    for c, eps in enumerate(data.epsilons):
        for r in range(2):
            ax = fig.add_subplot(grid[r, 2 * c : 2 * c + 2])
            ax.plot(
                steps, data.template[c, :, r], color="C0", linewidth=0.9, label=READING_LABELS["template"]
            )
            ax.plot(
                steps, data.ou[c, :, r], color="C1", linewidth=0.9, alpha=0.85, label=READING_LABELS["ou"]
            )
            ax.axhline(
                data.action[r], color="black", linestyle="--", linewidth=1.0, label="actor output µ(s)"
            )
            ax.axhline(data.mu[r], color="grey", linestyle=":", linewidth=1.2, label="µ of Table 5.1")
            lo, hi = bounds[r]
            ax.set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
            if r == 0:
                ax.set_title(f"ε = {eps:g}", fontsize=10)
            else:
                ax.set_xlabel("step")
            if c == 0:
                ax.set_ylabel(f"executed {names[r]}")
            if r == 0 and c == 0:
                handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=8)
    ax = fig.add_subplot(grid[2, 0:3])
    ax.plot(data.episodes, data.eps_episode, color="C2")
    for level, episode in data.episodes_to.items():
        ax.plot([episode], [float(level)], marker="o", color="C2", markersize=4)
        ax.annotate(
            f"ε < {level} after {episode} episodes",
            (episode, float(level)),
            xytext=(6, 6),
            textcoords="offset points",
            fontsize=8,
        )
    ax.set_xlabel("episode")
    ax.set_ylabel("ε")
    ax.set_title(f"ε ← {data.eps_decay:g} ε once per episode (the book's schedule)", fontsize=10)
    ax = fig.add_subplot(grid[2, 3:6])
    for (label, values), colour, style in zip(
        data.eps_by_step.items(), ("C2", "C2", "C4", "C3"), ("-", "--", "-", ":")
    ):
        ax.plot(data.steps, np.maximum(values, 1e-4), color=colour, linestyle=style, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(1e-3, 1.5)
    ax.set_xlabel("environment step")
    ax.set_title("ε against environment steps", fontsize=10)
    ax.legend(fontsize=7, loc="lower left")
    fig.suptitle(
        f"Exploration noise with θ = {data.theta:g}, σ = {data.sigma:g}, µ = ({data.mu[0]:g}, "
        f"{data.mu[1]:g}) "
        f""
        f"for a fixed actor output (v, ω) = ({data.action[0]:g}, {data.action[1]:g}); actions clipped to the "
        f"box",
        fontsize=10,
    )
    return fig


# --- an episode as frames, for an animation ---------------------------------------------------------------


@dataclass(frozen=True)
class Episode:
    """A short episode: its RGB frames (start, then one per step), actions, rewards and outcome."""

    frames: list[np.ndarray]
    actions: np.ndarray
    rewards: np.ndarray
    outcome: str
    seed: int


def random_episode(
    seed: int = 3, steps: int = 40, *, sensor: str = "laser", size: int = 320, policy=None
) -> Episode:
    """Up to ``steps`` steps rendered at ``size`` pixels, of ``policy`` (observations ``(1, 18)`` ->
    actions ``(1, 2)``, e.g. a trained actor) or, by default, of a random policy that keeps its last
    action with probability 0.8 (so that it drives somewhere instead of jittering)."""
    env = MaplessNavEnv(NavConfig(sensor=sensor), render_mode="rgb_array")
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    with mpl.rc_context({"figure.constrained_layout.use": False}):  # the frame figure has its own layout
        frames = [render_frame(env, path=env.trajectory, size=size)]
    action = np.array([0.6, 0.0], dtype=np.float32)
    actions, rewards, outcome = [], [], "none"
    for _ in range(steps):
        if policy is not None:
            action = np.asarray(policy(obs[None])[0], dtype=np.float32)
        elif rng.random() > 0.8:
            action = np.array([rng.uniform(0.3, 1.0), rng.uniform(-1.0, 1.0)], dtype=np.float32)
        obs, r, terminated, truncated, info = env.step(action)
        actions.append(action.copy())
        rewards.append(r)
        with mpl.rc_context({"figure.constrained_layout.use": False}):
            frames.append(render_frame(env, path=env.trajectory, size=size))
        outcome = info["outcome"]
        if terminated or truncated:
            break
    return Episode(
        frames=frames, actions=np.array(actions), rewards=np.array(rewards), outcome=outcome, seed=seed
    )
