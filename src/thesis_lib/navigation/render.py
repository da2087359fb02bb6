"""Top-down pictures of the 2-D navigation world (thesis 001 Figs 5.1 and 5.2).

:func:`draw_layout` draws a :class:`~thesis_lib.navigation.env.MaplessNavEnv` onto a matplotlib
Axes, in metres, as the thesis describes its 2-D environment (sec. 5.2.3): the arena walls, red
2 x 1 m obstacles, the green 1 x 1 m target, the robot box with its heading, and the range beams
coloured from red (near) to green (at the 5 m maximum), so that the book can compose figures from
it. :func:`render_frame` rasterises the same picture into an RGB array (what ``env.render()``
returns); it keeps one figure per environment and redraws only the moving parts, so a frame costs a
few milliseconds. :func:`animate` turns a list of frames into a self-contained HTML5 animation.
"""

from __future__ import annotations

import math
import re
import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon, Rectangle

if TYPE_CHECKING:  # for the annotations only: the env imports this module when it draws a frame
    from thesis_lib.navigation.env import MaplessNavEnv

__all__ = ["draw_layout", "render_frame", "animate", "beam_colours"]

BACKGROUND = "#f7f7f4"
WALL = "#303030"
OBSTACLE = "#d62728"
TARGET = "#2ca02c"
ROBOT = "#1f5fbf"
PATH = "#7f3fbf"
_BEAM_CMAP = colormaps["RdYlGn"]


def beam_colours(ranges: np.ndarray, max_range: float) -> np.ndarray:
    """RGBA colours of beams by range: red at 0, yellow half-way, green at ``max_range``."""
    return _BEAM_CMAP(np.clip(np.asarray(ranges, dtype=float) / max_range, 0.0, 1.0))


def _static_artists(ax: Axes, env: MaplessNavEnv) -> None:
    cfg = env.config
    L = cfg.arena_size
    ax.set_facecolor(BACKGROUND)
    ax.add_patch(Rectangle((0.0, 0.0), L, L, fill=False, edgecolor=WALL, linewidth=2.5, zorder=1))
    patches = []
    for obstacle in env._obstacles:
        if obstacle.circle is not None:
            cx, cy, r = obstacle.circle
            patches.append(Circle((cx, cy), r))
        patches.extend(Polygon(poly, closed=True) for poly in obstacle.polygons)
    if patches:
        ax.add_collection(
            PatchCollection(patches, facecolor=OBSTACLE, edgecolor="#7f1010", linewidth=0.6, zorder=2)
        )
    tx, ty = env.target
    half = cfg.target_size / 2.0
    ax.add_patch(
        Rectangle((tx - half, ty - half), 2 * half, 2 * half, facecolor=TARGET, edgecolor="#145214", zorder=2)
    )
    ax.add_patch(
        Circle(
            (tx, ty), cfg.goal_radius, fill=False, linestyle=":", edgecolor=TARGET, linewidth=0.8, zorder=2
        )
    )
    pad = 0.02 * L
    ax.set_xlim(-pad, L + pad)
    ax.set_ylim(-pad, L + pad)
    ax.set_aspect("equal")


def _beam_segments(env: MaplessNavEnv) -> np.ndarray:
    ox, oy = env.sensor_origin()
    yaw = env.pose[2]
    angles = yaw + env.beam_angles
    ranges = env.last_ranges
    ends = np.column_stack([ox + ranges * np.cos(angles), oy + ranges * np.sin(angles)])
    starts = np.broadcast_to([ox, oy], ends.shape)
    return np.stack([starts, ends], axis=1)


def _heading_segment(env: MaplessNavEnv) -> np.ndarray:
    x, y, yaw = env.pose
    reach = 0.5 * env.config.robot_size[0] + 0.4
    return np.array([[x, y], [x + reach * math.cos(yaw), y + reach * math.sin(yaw)]])


def draw_layout(
    ax: Axes, env: MaplessNavEnv, path: np.ndarray | Sequence | None = None, beams: bool = True
) -> Axes:
    """Draw ``env``'s current state onto ``ax`` in world metres and return ``ax``.

    Walls, red obstacles, the green target (with the dotted goal radius), the blue robot box with a
    heading line, the sensor beams (``beams=True``) at their last measured ranges coloured by
    range, and ``path`` (an ``(k, 2)`` array of positions, e.g. ``env.trajectory``) as a polyline.
    """
    _static_artists(ax, env)
    if path is not None:
        p = np.asarray(path, dtype=float).reshape(-1, 2)
        ax.plot(p[:, 0], p[:, 1], color=PATH, linewidth=1.2, zorder=3)
    if beams:
        ax.add_collection(
            LineCollection(
                _beam_segments(env),
                colors=beam_colours(env.last_ranges, env.config.max_range),
                linewidths=0.9,
                zorder=4,
            )
        )
    ax.add_patch(
        Polygon(
            env.robot_polygon(),
            closed=True,
            facecolor=ROBOT,
            edgecolor="black",
            linewidth=0.8,
            alpha=0.9,
            zorder=5,
        )
    )
    seg = _heading_segment(env)
    ax.plot(seg[:, 0], seg[:, 1], color="white", linewidth=1.5, zorder=6)
    return ax


class _FrameRenderer:
    """A cached figure for one environment: the static layer is drawn once per layout, then blitted."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.figure = Figure(
            figsize=(size / 100.0, size / 100.0), dpi=100, facecolor=BACKGROUND, layout="none"
        )
        self.canvas = FigureCanvasAgg(self.figure)
        self.ax = self.figure.add_axes((0.0, 0.0, 1.0, 1.0))
        self.key: Any = None
        self.background: Any = None

    def _rebuild(self, env: MaplessNavEnv) -> None:
        ax = self.ax
        ax.clear()
        ax.set_axis_off()
        _static_artists(ax, env)
        self.path_line = ax.plot([], [], color=PATH, linewidth=1.2, zorder=3, animated=True)[0]
        self.beam_lines = LineCollection([], linewidths=0.9, zorder=4, animated=True)
        ax.add_collection(self.beam_lines)
        self.robot = Polygon(
            np.zeros((4, 2)),
            closed=True,
            facecolor=ROBOT,
            edgecolor="black",
            linewidth=0.8,
            alpha=0.9,
            zorder=5,
            animated=True,
        )
        ax.add_patch(self.robot)
        self.heading = ax.plot([], [], color="white", linewidth=1.5, zorder=6, animated=True)[0]
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(self.figure.bbox)

    def frame(self, env: MaplessNavEnv, path: np.ndarray | None, beams: bool) -> np.ndarray:
        key = (env._layout_version, id(env._space))
        if key != self.key:
            self._rebuild(env)
            self.key = key
        self.canvas.restore_region(self.background)
        if path is not None and len(path) > 1:
            self.path_line.set_data(path[:, 0], path[:, 1])
            self.ax.draw_artist(self.path_line)
        if beams:
            self.beam_lines.set_segments(_beam_segments(env))
            self.beam_lines.set_color(beam_colours(env.last_ranges, env.config.max_range))
            self.ax.draw_artist(self.beam_lines)
        self.robot.set_xy(env.robot_polygon())
        self.ax.draw_artist(self.robot)
        self.heading.set_data(*_heading_segment(env).T)
        self.ax.draw_artist(self.heading)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


_RENDERERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def render_frame(
    env: MaplessNavEnv, *, path: np.ndarray | Sequence | None = None, beams: bool = True, size: int = 480
) -> np.ndarray:
    """``env``'s current state as a top-down ``(size, size, 3)`` uint8 RGB image (see :func:`draw_layout`)."""
    if not isinstance(size, (int, np.integer)) or not 32 <= size <= 4096:
        raise ValueError(f"size={size!r} must be an integer in [32, 4096]")
    env = env.unwrapped if hasattr(env, "unwrapped") else env
    renderer = _RENDERERS.get(env)
    if renderer is None or renderer.size != size:
        renderer = _FrameRenderer(int(size))
        _RENDERERS[env] = renderer
    p = None if path is None else np.asarray(path, dtype=float).reshape(-1, 2)
    return renderer.frame(env, p, beams)


def animate(frames: Sequence[np.ndarray], *, fps: int = 5, embed_limit_mb: float = 100.0) -> str:
    """An HTML5 (JavaScript) animation of RGB ``frames``, self-contained: frames are embedded as PNG.

    ``fps`` defaults to the 5 Hz control rate. The result can be shown in a notebook with
    ``IPython.display.HTML``; it loads nothing from the network.
    """
    if len(frames) == 0:
        raise ValueError("frames must hold at least one image")
    import matplotlib as mpl
    from matplotlib.animation import FuncAnimation

    first = np.asarray(frames[0])
    h, w = first.shape[:2]
    fig = Figure(figsize=(w / 100.0, h / 100.0), dpi=100, layout="none")
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_axis_off()
    image = ax.imshow(first)

    def update(i: int):
        image.set_data(np.asarray(frames[i]))
        return (image,)

    anim = FuncAnimation(fig, update, frames=len(frames), interval=1000.0 / fps, blit=False)
    # the player's figure has a fixed layout: the book style's constrained layout is off while it is saved
    with mpl.rc_context({"animation.embed_limit": embed_limit_mb, "figure.constrained_layout.use": False}):
        html = anim.to_jshtml(fps=fps, default_mode="once")
    return _offline(html)


# matplotlib's player styles its buttons with Font Awesome from a CDN; the book is built and read
# offline, so the stylesheet link is dropped and each icon becomes a plain character.
_ICONS = {
    "fa fa-play fa-flip-horizontal": "\u25c0",
    "fa fa-fast-backward": "\u23ee",
    "fa fa-step-backward": "|\u25c0",
    "fa fa-pause": "\u275a\u275a",
    "fa fa-step-forward": "\u25b6|",
    "fa fa-fast-forward": "\u23ed",
    "fa fa-minus": "\u2212",
    "fa fa-plus": "+",
    "fa fa-play": "\u25b6",
}


def _offline(html: str) -> str:
    html = re.sub(r"<link[^>]*font-awesome[^>]*>", "", html)
    for cls, text in _ICONS.items():
        html = html.replace(f'<i class="{cls}"></i>', text)
    return html
