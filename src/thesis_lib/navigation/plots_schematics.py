"""Schematic figures of Part II (thesis 001): the diagrams of the thesis's Figs 3.1 and 4.1-4.4, redrawn.

These figures explain notation; none of them shows a result. They are drawn in code with matplotlib
patches (rounded boxes for blocks, circles for network units, arrows for signals), in the book's style
and with the Okabe-Ito colours, so that they stay readable for colour-blind readers:

- :func:`agent_environment`: the agent-environment loop (thesis Fig. 3.1);
- :func:`network`: a fully connected network drawn from its layer sizes (Fig. 4.1);
- :func:`forward_pass`: the same network with a live numeric forward pass (Fig. 4.2), whose numbers
  are returned as a :class:`ForwardPass`;
- :func:`actor_critic`: the actor-critic set-up (Fig. 4.3);
- :func:`ddpg_dataflow`: the data flow of DDPG, Algorithm 1 (Fig. 4.4).

Every function returns a ``matplotlib.figure.Figure`` without a title: captions come from the page.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch
from matplotlib.path import Path

from thesis_lib.core.style import use_style

#: Okabe-Ito colours by role: blocks, signals and learning updates.
COLOURS = {
    "agent": "#E69F00",  # orange: the agent, the actor
    "critic": "#56B4E9",  # sky blue: value functions
    "env": "#009E73",  # bluish green: the environment
    "memory": "#F0E442",  # yellow: the replay buffer
    "loss": "#CC79A7",  # reddish purple: targets and losses
    "state": "#0072B2",  # blue: states
    "action": "#D55E00",  # vermillion: actions
    "reward": "#009E73",  # bluish green: rewards
    "learn": "#CC79A7",  # reddish purple: TD errors and gradients
    "copy": "#666666",  # grey: soft updates, data copied from the buffer
}
TEXT_SIZE = 9.5
LABEL_SIZE = 8.5


# --- drawing helpers -----------------------------------------------------------------------------


@dataclass(frozen=True)
class _Box:
    """A drawn block: centre ``(x, y)``, width ``w`` and height ``h`` in data units."""

    x: float
    y: float
    w: float
    h: float

    def left(self, dy: float = 0.0) -> tuple[float, float]:
        return self.x - self.w / 2, self.y + dy

    def right(self, dy: float = 0.0) -> tuple[float, float]:
        return self.x + self.w / 2, self.y + dy

    def top(self, dx: float = 0.0) -> tuple[float, float]:
        return self.x + dx, self.y + self.h / 2

    def bottom(self, dx: float = 0.0) -> tuple[float, float]:
        return self.x + dx, self.y - self.h / 2


def _tint(colour: str, amount: float = 0.25) -> tuple[float, float, float]:
    """``colour`` mixed with white: ``amount`` of the colour, the rest white."""
    return tuple(amount * c + (1 - amount) for c in to_rgb(colour))


def _canvas(width: float = 16.0, height: float = 8.0, inches: float = 8.0) -> tuple[plt.Figure, plt.Axes]:
    """A figure ``inches`` wide whose axes span ``[0, width] x [0, height]`` data units, equal aspect,
    no axes."""
    use_style()
    fig, ax = plt.subplots(figsize=(inches, inches * height / width))
    ax.set_xlim(0, width)
    ax.set_ylim(0, height)
    ax.set_aspect("equal")
    ax.axis("off")
    return fig, ax


def _box(
    ax: plt.Axes,
    x: float,
    y: float,
    w: float,
    h: float,
    text: str,
    colour: str,
    *,
    dashed: bool = False,
    fontsize: float = TEXT_SIZE,
) -> _Box:
    """A rounded block centred at ``(x, y)``, tinted with ``colour``, with ``text`` in its middle."""
    pad = 0.12
    ax.add_patch(
        FancyBboxPatch(
            (x - w / 2 + pad, y - h / 2 + pad),
            w - 2 * pad,
            h - 2 * pad,
            boxstyle=f"round,pad={pad},rounding_size=0.25",
            facecolor=_tint(colour),
            edgecolor=colour,
            linewidth=1.6,
            linestyle="--" if dashed else "-",
            zorder=2,
        )
    )
    ax.text(x, y, text, ha="center", va="center", fontsize=fontsize, zorder=3, linespacing=1.5)
    return _Box(x, y, w, h)


def _arrow(ax: plt.Axes, *points: tuple[float, float], colour: str = "#333333", dashed: bool = False) -> None:
    """An arrow along the polyline through ``points``, its head at the last point."""
    ax.add_patch(
        FancyArrowPatch(
            path=Path(points),
            arrowstyle="-|>",
            mutation_scale=12,
            color=colour,
            linewidth=1.4,
            linestyle="--" if dashed else "-",
            shrinkA=0,
            shrinkB=0,
            joinstyle="miter",
            capstyle="butt",
            zorder=1,
        )
    )


def _junction(ax: plt.Axes, x: float, y: float, colour: str) -> None:
    """A dot where a signal branches."""
    ax.plot([x], [y], "o", color=colour, markersize=4, zorder=1)


def _label(
    ax: plt.Axes,
    x: float,
    y: float,
    text: str,
    colour: str = "#222222",
    *,
    ha: str = "center",
    va: str = "center",
    fontsize: float = LABEL_SIZE,
) -> None:
    """A signal's label, on a white ground so that a line behind it does not cut the text."""
    ax.text(
        x,
        y,
        text,
        ha=ha,
        va=va,
        fontsize=fontsize,
        color=colour,
        zorder=4,
        bbox={"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none"},
    )


def _number(value: float) -> str:
    """``value`` with two decimals and a typographic minus sign."""
    return f"{value:.2f}".replace("-", "\u2212")


def _check_layers(layer_sizes: Sequence[int]) -> tuple[int, ...]:
    sizes = tuple(layer_sizes)
    if len(sizes) < 2:
        raise ValueError(f"a network needs at least 2 layers (input and output), got layer_sizes={sizes!r}")
    for size in sizes:
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
            raise ValueError(f"every layer size must be a positive integer, got layer_sizes={sizes!r}")
    return tuple(int(s) for s in sizes)


def _network_canvas(
    sizes: tuple[int, ...], radius: float, below: float
) -> tuple[plt.Figure, plt.Axes, float, float]:
    """A canvas for a network of ``sizes``, with ``below`` data units under the units for labels.

    Returns the figure, its axes, the unit radius and the vertical distance between units; both shrink
    for a wide layer so that the figure stays at most about 6 inches high (scale the text in the units
    with the radius).
    """
    step = 2.3 * radius + 0.25
    if max(sizes) * step > 10.0:
        scale = 10.0 / (max(sizes) * step)
        step, radius = step * scale, radius * scale
    fig, ax = _canvas(16, max(sizes) * step + below + 0.2)
    return fig, ax, radius, step


def _draw_network(
    ax: plt.Axes,
    sizes: tuple[int, ...],
    unit_text: list[list[str]],
    radius: float,
    step: float,
    weights: Sequence[np.ndarray] | None = None,
    layer_names: Sequence[str] | None = None,
    fontsize: float = LABEL_SIZE,
) -> None:
    """Units (circles, ``gid="unit"``) and connections of a fully connected network, inputs on the left
    and unit 1 of each layer at the top, filling the top of the axes.

    ``unit_text[l][j]`` is written in unit ``j`` of layer ``l``. Without ``weights`` every connection is a
    thin grey line; with them, its width grows with ``|w|`` and its colour gives the sign.
    """
    width = ax.get_xlim()[1]
    y_mid = ax.get_ylim()[1] - 0.1 - max(sizes) * step / 2
    xs = np.linspace(1.2, width - 1.2, len(sizes))
    centres = [[(x, y_mid + ((n - 1) / 2 - j) * step) for j in range(n)] for x, n in zip(xs, sizes)]
    w_max = max(float(np.abs(w).max()) for w in weights) if weights is not None else 1.0
    for layer, (left, right) in enumerate(zip(centres, centres[1:])):
        for j, (xb, yb) in enumerate(right):
            for i, (xa, ya) in enumerate(left):
                if weights is None:
                    colour, line_width = "#999999", 0.9
                else:
                    w = weights[layer][j, i]
                    colour = COLOURS["state"] if w >= 0 else COLOURS["action"]
                    line_width = 0.4 + 2.4 * abs(w) / max(w_max, 1e-12)
                ax.plot(
                    [xa, xb], [ya, yb], color=colour, linewidth=line_width, solid_capstyle="butt", zorder=1
                )
    for layer, column in enumerate(centres):
        colour = (
            COLOURS["env"]
            if layer == 0
            else COLOURS["agent"]
            if layer == len(sizes) - 1
            else COLOURS["critic"]
        )
        for j, (x, y) in enumerate(column):
            ax.add_patch(
                Circle(
                    (x, y),
                    radius,
                    facecolor=_tint(colour, 0.35),
                    edgecolor=colour,
                    linewidth=1.5,
                    zorder=2,
                    gid="unit",
                )
            )
            ax.text(
                x,
                y,
                unit_text[layer][j],
                ha="center",
                va="center",
                fontsize=fontsize,
                zorder=3,
                linespacing=1.3,
            )
    if layer_names is None:
        layer_names = [
            "input layer",
            *(f"hidden layer {k}" for k in range(1, len(sizes) - 1)),
            "output layer",
        ]
    bottom = y_mid - max(sizes) * step / 2
    for x, name in zip(xs, layer_names):
        ax.text(x, bottom - 0.2, name, ha="center", va="top", fontsize=TEXT_SIZE)


# --- the five figures ----------------------------------------------------------------------------


def agent_environment() -> plt.Figure:
    """The agent-environment interaction of a Markov decision process: thesis Fig. 3.1 ("Agent-Environment
    interaction"), after Sutton and Barto.

    The agent sends the action ``a_t`` to the environment, which answers with the reward ``r_{t+1}`` and the
    next state ``s_{t+1}``; past the dashed line (one time step later) they are the ``r_t`` and ``s_t`` on
    which the agent chooses its next action.
    """
    fig, ax = _canvas(16, 7)
    agent = _box(ax, 8, 5.6, 4.4, 1.4, "Agent", COLOURS["agent"], fontsize=TEXT_SIZE + 2)
    env = _box(ax, 8, 1.5, 5.6, 1.4, "Environment", COLOURS["env"], fontsize=TEXT_SIZE + 2)
    right = 13.2
    _arrow(ax, agent.right(), (right, agent.y), (right, env.y), env.right(), colour=COLOURS["action"])
    _label(ax, right + 0.2, (agent.y + env.y) / 2, "action\n$a_t$", COLOURS["action"], ha="left")
    # Nested loops on the left, so that the two signals do not cross: reward outside, state inside.
    for name, dy, x, colour in (
        ("reward", -0.3, 1.6, COLOURS["reward"]),
        ("state", 0.3, 3.0, COLOURS["state"]),
    ):
        _arrow(ax, env.left(dy), (x, env.y + dy), (x, agent.y - dy), agent.left(-dy), colour=colour)
        symbol = "r" if name == "reward" else "s"
        _label(ax, x, (agent.y + env.y) / 2, f"{name}\n${symbol}_t$", colour)
        _label(
            ax,
            (env.left()[0] + 4.3) / 2,
            env.y + dy + (0.3 if dy > 0 else -0.3),
            f"${symbol}_{{t+1}}$",
            colour,
        )
    ax.plot([4.3, 4.3], [env.y - 0.75, env.y + 0.75], color="#555555", linestyle=(0, (3, 2)), linewidth=1.1)
    ax.text(4.3, env.y - 0.85, "next step", ha="center", va="top", fontsize=LABEL_SIZE - 0.5, color="#555555")
    return fig


def network(layer_sizes: Sequence[int] = (3, 4, 4, 1)) -> plt.Figure:
    """A fully connected feedforward network drawn from its layer sizes: thesis Fig. 4.1 ("ANN with three
    input units, 2 hidden layers and 1 output unit").

    The default ``(3, 4, 4, 1)`` has the thesis's three inputs, two hidden layers and one output; the
    hidden sizes are not given by the thesis and are illustrative. Raises ``ValueError`` for fewer than
    two layers or a size that is not a positive integer.
    """
    sizes = _check_layers(layer_sizes)
    fig, ax, radius, step = _network_canvas(sizes, radius=0.45, below=1.0)
    text = [
        [f"$x_{{{j + 1}}}$" for j in range(sizes[0])],
        *([""] * n for n in sizes[1:-1]),
        ["$y$"] if sizes[-1] == 1 else [f"$y_{{{j + 1}}}$" for j in range(sizes[-1])],
    ]
    _draw_network(ax, sizes, text, radius, step, fontsize=TEXT_SIZE * radius / 0.45)
    return fig


@dataclass(frozen=True, eq=False)
class ForwardPass:
    """The numbers of one forward pass through a network with ReLU hidden layers and a linear output.

    ``weights[l]`` (shape ``(n_{l+1}, n_l)``) and ``biases[l]`` map layer ``l`` to layer ``l + 1``;
    ``activations[0]`` is the input ``x``, and for ``l >= 1`` ``activations[l] = f(pre_activations[l - 1])``
    with ``pre_activations[l - 1] = weights[l - 1] @ activations[l - 1] + biases[l - 1]``.
    """

    layer_sizes: tuple[int, ...]
    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]
    pre_activations: tuple[np.ndarray, ...]
    activations: tuple[np.ndarray, ...]

    @property
    def output(self) -> np.ndarray:
        return self.activations[-1]

    def table(self) -> str:
        """The numbers as plain text: one row per unit (bias, weighted sum, output), then the weights."""
        last = len(self.layer_sizes) - 1
        rows = [f"{'layer':<10}{'unit':>5}{'b_j':>8}{'in_j':>8}{'out_j':>8}"]
        rows += [
            f"{'input':<10}{f'x_{j + 1}':>5}{'':>8}{'':>8}{v:>8.2f}"
            for j, v in enumerate(self.activations[0])
        ]
        for layer, (b, z, a) in enumerate(
            zip(self.biases, self.pre_activations, self.activations[1:]), start=1
        ):
            name = "output" if layer == last else f"hidden {layer}"
            units = zip(range(1, len(b) + 1), b, z, a)
            rows += [f"{name:<10}{j:>5}{bj:>8.2f}{zj:>8.2f}{aj:>8.2f}" for j, bj, zj, aj in units]
        for layer, w in enumerate(self.weights, start=1):
            matrix = np.array2string(w, precision=2, floatmode="fixed", sign=" ", separator="  ")
            rows += ["", f"weights into layer {layer} (row j holds the w_ij into its unit j):", matrix]
        return "\n".join(rows)


def compute_forward_pass(
    layer_sizes: Sequence[int] = (3, 4, 4, 1), x: Sequence[float] | None = None, seed: int = 0
) -> ForwardPass:
    """The numbers :func:`forward_pass` draws: weights and biases drawn uniformly from ``[-1, 1]`` and
    ``[-0.5, 0.5]`` with a generator seeded by ``seed`` and rounded to two decimals (so that they can be
    checked by hand), then the input ``x`` (drawn from ``[-1, 1]`` after the weights when it is ``None``)
    pushed through ReLU hidden layers and a linear output."""
    sizes = _check_layers(layer_sizes)
    rng = np.random.default_rng(seed)
    weights = tuple(np.round(rng.uniform(-1, 1, (n_out, n_in)), 2) for n_in, n_out in zip(sizes, sizes[1:]))
    biases = tuple(np.round(rng.uniform(-0.5, 0.5, n_out), 2) for n_out in sizes[1:])
    if x is None:
        x = np.round(rng.uniform(-1, 1, sizes[0]), 2)
    x = np.asarray(x, dtype=float)
    if x.shape != (sizes[0],):
        raise ValueError(f"x must be a vector of length {sizes[0]} (the input layer), got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("x must be finite")
    pre, out = [], [x]
    for layer, (w, b) in enumerate(zip(weights, biases)):
        z = w @ out[-1] + b
        pre.append(z)
        out.append(z if layer == len(weights) - 1 else np.maximum(z, 0.0))
    return ForwardPass(sizes, weights, biases, tuple(pre), tuple(out))


def forward_pass(
    layer_sizes: Sequence[int] = (3, 4, 4, 1), x: Sequence[float] | None = None, seed: int = 0
) -> tuple[plt.Figure, ForwardPass]:
    """A live forward pass: thesis Fig. 4.2 ("Forward pass of training process. Each unit computes the
    weighted sum of the previous outputs and then applies activation function").

    The network of :func:`network`, with the weights of :func:`compute_forward_pass` (line width
    proportional to ``|w|``, blue for positive, vermillion for negative). Each input unit shows its value;
    every other unit its weighted sum ``in_j`` and its output ``out_j`` (ReLU in the hidden layers, the
    identity at the output). Returns the figure and the numbers. Raises ``ValueError`` for bad layer sizes
    or an ``x`` of the wrong length.
    """
    numbers = compute_forward_pass(layer_sizes, x, seed)
    sizes = numbers.layer_sizes
    fig, ax, radius, step = _network_canvas(sizes, radius=0.62, below=2.1)
    text = [[f"$x_{{{j + 1}}}$\n{_number(v)}" for j, v in enumerate(numbers.activations[0])]]
    for z, a in zip(numbers.pre_activations, numbers.activations[1:]):
        text.append([f"in {_number(zj)}\nout {_number(aj)}" for zj, aj in zip(z, a)])
    names = ["input $x$", *(f"hidden {k} (ReLU)" for k in range(1, len(sizes) - 1)), "output (linear)"]
    _draw_network(
        ax,
        sizes,
        text,
        radius,
        step,
        weights=numbers.weights,
        layer_names=names,
        fontsize=LABEL_SIZE * radius / 0.62,
    )
    ax.text(
        8,
        0.9,
        r"in each unit: $\mathrm{in}_j = \Sigma_i\, w_{ij}\, \mathrm{out}_i + b_j$ and "
        r"$\mathrm{out}_j = f(\mathrm{in}_j)$; line width $\propto |w_{ij}|$",
        ha="center",
        va="center",
        fontsize=LABEL_SIZE,
    )
    ax.legend(
        handles=[
            Line2D([], [], color=COLOURS["state"], lw=2, label="weight > 0"),
            Line2D([], [], color=COLOURS["action"], lw=2, label="weight < 0"),
        ],
        loc="lower center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=2,
        fontsize=LABEL_SIZE,
    )
    return fig, numbers


def actor_critic() -> plt.Figure:
    """The actor-critic set-up: thesis Fig. 4.3 ("Actor-critic set-up").

    The actor (policy) chooses the action from the state; the critic (value function) sees the state, the
    action and the reward, and sends the TD error back to the actor, which is what the actor learns from.
    """
    fig, ax = _canvas(16, 8)
    actor = _box(ax, 8, 6.7, 4.6, 1.3, "Actor (policy)\n" r"$\mu(s \mid \theta^\mu)$", COLOURS["agent"])
    critic = _box(
        ax, 8, 4.0, 4.6, 1.3, "Critic (value function)\n" r"$Q(s, a \mid \theta^Q)$", COLOURS["critic"]
    )
    env = _box(ax, 8, 1.1, 4.6, 1.3, "Environment", COLOURS["env"], fontsize=TEXT_SIZE + 1)
    x_action, x_state = 12.6, 3.4
    _arrow(ax, actor.right(), (x_action, actor.y), (x_action, env.y), env.right(), colour=COLOURS["action"])
    _junction(ax, x_action, critic.y, COLOURS["action"])
    _arrow(ax, (x_action, critic.y), critic.right(), colour=COLOURS["action"])
    _label(ax, x_action + 0.2, (critic.y + env.y) / 2, "action $a_t$", COLOURS["action"], ha="left")
    _arrow(ax, env.left(), (x_state, env.y), (x_state, actor.y), actor.left(), colour=COLOURS["state"])
    _junction(ax, x_state, critic.y, COLOURS["state"])
    _arrow(ax, (x_state, critic.y), critic.left(), colour=COLOURS["state"])
    _label(ax, x_state - 0.2, (critic.y + env.y) / 2, "state $s_t$", COLOURS["state"], ha="right")
    _arrow(ax, env.top(), critic.bottom(), colour=COLOURS["reward"])
    _label(ax, env.x + 0.2, (env.y + critic.y) / 2, "reward $r_t$", COLOURS["reward"], ha="left")
    _arrow(ax, critic.top(), actor.bottom(), colour=COLOURS["learn"])
    _label(ax, critic.x + 0.2, (critic.y + actor.y) / 2, r"TD error $\delta_t$", COLOURS["learn"], ha="left")
    return fig


def ddpg_dataflow() -> plt.Figure:
    """The data flow of DDPG (Algorithm 1): thesis Fig. 4.4 ("DDPG algorithm").

    Acting (top left): the actor's action plus exploration noise goes to the environment, whose
    transitions are stored in the replay buffer. Learning: a minibatch sampled from the buffer feeds the
    critic and, through the target actor and target critic, the target ``y_i``; the critic minimises its
    squared error to ``y_i``, the actor follows the critic's action gradient, and both target networks
    track their online networks by soft updates with rate ``tau``.
    """
    fig, ax = _canvas(16, 8.4)
    w, h = 3.0, 1.1
    env = _box(ax, 1.8, 6.9, w, h, "Environment", COLOURS["env"])
    actor = _box(ax, 8.0, 6.9, w, h, "Actor\n" r"$\mu(s \mid \theta^\mu)$", COLOURS["agent"])
    target_actor = _box(
        ax, 13.3, 6.9, w, h, "Target actor\n" r"$\mu'(s \mid \theta^{\mu'})$", COLOURS["agent"], dashed=True
    )
    buffer = _box(ax, 1.8, 3.9, w, h, "Replay buffer\n" r"$\mathcal{R}$", COLOURS["memory"])
    critic = _box(ax, 8.0, 3.9, w, h, "Critic\n" r"$Q(s, a \mid \theta^Q)$", COLOURS["critic"])
    target_critic = _box(
        ax, 13.3, 3.9, w, h, "Target critic\n" r"$Q'(s, a \mid \theta^{Q'})$", COLOURS["critic"], dashed=True
    )
    loss = _box(
        ax,
        8.0,
        1.25,
        4.4,
        1.1,
        "critic loss\n" r"$L = (1/N)\, \Sigma_i\, (y_i - Q(s_i, a_i))^2$",
        COLOURS["loss"],
        fontsize=LABEL_SIZE + 0.5,
    )
    target = _box(
        ax,
        13.3,
        1.25,
        3.6,
        1.1,
        r"target $y_i = r_i\, +$" "\n" r"$\gamma\, Q'(s_{i+1}, \mu'(s_{i+1}))$",
        COLOURS["loss"],
        fontsize=LABEL_SIZE + 0.5,
    )

    # Acting: mu(s_t) + noise -> a_t -> environment -> s_t -> actor; transitions -> buffer.
    node = (4.9, actor.y + 0.25)
    ax.add_patch(Circle(node, 0.25, facecolor="white", edgecolor=COLOURS["action"], linewidth=1.4, zorder=2))
    ax.text(*node, "+", ha="center", va="center", fontsize=TEXT_SIZE + 1, color=COLOURS["action"], zorder=3)
    _arrow(ax, actor.left(0.25), (node[0] + 0.25, node[1]), colour=COLOURS["action"])
    _label(ax, (actor.left()[0] + node[0]) / 2 + 0.1, node[1] + 0.3, r"$\mu(s_t)$", COLOURS["action"])
    _arrow(ax, (node[0] - 0.25, node[1]), env.right(0.25), colour=COLOURS["action"])
    _label(ax, (env.right()[0] + node[0]) / 2 - 0.1, node[1] + 0.3, "$a_t$", COLOURS["action"])
    _arrow(ax, (node[0], node[1] + 1.0), (node[0], node[1] + 0.25), colour=COLOURS["action"])
    _label(ax, node[0], node[1] + 1.15, r"noise $\varepsilon\,\mathcal{N}_t$", COLOURS["action"], va="bottom")
    _arrow(ax, env.right(-0.25), actor.left(-0.25), colour=COLOURS["state"])
    _label(ax, node[0], actor.y - 0.55, "$s_t$", COLOURS["state"])
    _arrow(ax, env.bottom(), buffer.top(), colour=COLOURS["copy"])
    _label(
        ax,
        env.x + 0.2,
        (env.y + buffer.y) / 2,
        "store\n" r"$(s_t, a_t, r_t, s_{t+1})$",
        COLOURS["copy"],
        ha="left",
    )

    # Learning: the sampled minibatch.
    _arrow(ax, buffer.right(), critic.left(), colour=COLOURS["copy"])
    _label(
        ax,
        (buffer.right()[0] + critic.left()[0]) / 2,
        buffer.y + 0.35,
        "minibatch\n" r"$(s_i, a_i)$",
        COLOURS["copy"],
        va="bottom",
    )
    x_bus, y_bus = 15.45, 0.25
    _arrow(
        ax,
        buffer.bottom(),
        (buffer.x, y_bus),
        (x_bus, y_bus),
        (x_bus, target_actor.y),
        target_actor.right(),
        colour=COLOURS["copy"],
    )
    _label(ax, 4.4, y_bus, r"minibatch $(r_i, s_{i+1})$", COLOURS["copy"])
    _junction(ax, x_bus, target_critic.y, COLOURS["copy"])
    _arrow(ax, (x_bus, target_critic.y), target_critic.right(), colour=COLOURS["copy"])
    _label(ax, x_bus, (target_critic.y + target_actor.y) / 2, "$s_{i+1}$", COLOURS["copy"])
    x_r = target.x + 1.2
    _junction(ax, x_r, y_bus, COLOURS["copy"])
    _arrow(ax, (x_r, y_bus), target.bottom(1.2), colour=COLOURS["copy"])
    _label(ax, x_r + 0.3, y_bus, "$r_i$", COLOURS["copy"], ha="left")

    # Targets, loss and gradients.
    _arrow(ax, target_actor.bottom(), target_critic.top(), colour=COLOURS["copy"])
    _label(ax, target_actor.x, (target_actor.y + target_critic.y) / 2, r"$\mu'(s_{i+1})$", COLOURS["copy"])
    _arrow(ax, target_critic.bottom(), target.top(), colour=COLOURS["copy"])
    _label(
        ax,
        target_critic.x,
        (target_critic.y + target.y) / 2,
        r"$Q'(s_{i+1}, \mu'(s_{i+1}))$",
        COLOURS["copy"],
    )
    _arrow(ax, target.left(), loss.right(), colour=COLOURS["loss"])
    _label(ax, (target.left()[0] + loss.right()[0]) / 2, target.y + 0.3, "$y_i$", COLOURS["loss"])
    _arrow(ax, critic.bottom(-0.7), loss.top(-0.7), colour=COLOURS["copy"])
    _label(ax, critic.x - 0.9, (critic.y + loss.y) / 2, "$Q(s_i, a_i)$", COLOURS["copy"], ha="right")
    _arrow(ax, loss.top(0.7), critic.bottom(0.7), colour=COLOURS["learn"])
    _label(ax, critic.x + 0.9, (critic.y + loss.y) / 2, r"$\nabla_{\theta^Q} L$", COLOURS["learn"], ha="left")
    _arrow(ax, critic.top(), actor.bottom(), colour=COLOURS["learn"])
    _label(
        ax,
        critic.x + 0.2,
        (critic.y + actor.y) / 2,
        "policy gradient\n" r"$\nabla_a Q(s_i, \mu(s_i))$",
        COLOURS["learn"],
        ha="left",
    )

    # Soft updates of the target networks.
    for online, copy in ((actor, target_actor), (critic, target_critic)):
        _arrow(ax, online.right(), copy.left(), colour=COLOURS["copy"], dashed=True)
        _label(
            ax,
            (online.right()[0] + copy.left()[0]) / 2,
            online.y + 0.35,
            r"soft update $\tau$",
            COLOURS["copy"],
            va="bottom",
        )
    return fig
