"""Figures and tables of the deployment page of Part II (thesis 001 sec. 5.3.2, mirrored).

Every function takes what :mod:`thesis_lib.navigation.deployment` returned (a
``Deployment`` or a ``NodeRun``) and gives back a ``matplotlib.figure.Figure`` or an HTML string:

- :func:`plot_latency` (R12): per-call latency of every engine and of the node's ticks against the
  200 ms control period;
- :func:`plot_node_timeline` (R11): scan-to-command delay, v, omega and stop reasons per tick,
  episode ends and injected faults;
- :func:`plot_watchdog`: the same timeline for the watchdog demonstration (injected faults shaded);
- :func:`plot_node_graph` (R13): the node/topic graph of the bus, laid out in layers, drawn with
  matplotlib only;
- :func:`deployment_table_html` and :func:`error_log_html`: the parity / FP16 / success table and the
  watchdog's error log.
"""

from __future__ import annotations

import html
from collections import defaultdict
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Ellipse, FancyArrowPatch, FancyBboxPatch

from thesis_lib.core.style import use_style

CONTROL_PERIOD_MS = 200.0
ENGINE_LABELS = {
    "torch_eager": "torch eager",
    "torchscript": "TorchScript",
    "onnxruntime": "onnxruntime (CPU)",
    "node_tick": "node tick (ONNX + scan pooling)",
}
ENGINE_COLOURS = {
    "torch_eager": "#0072B2",
    "torchscript": "#56B4E9",
    "onnxruntime": "#D55E00",
    "node_tick": "#000000",
}
OUTCOME_COLOURS = {"goal": "#009E73", "collision": "#D55E00", "timeout": "#999999", "running": "#56B4E9"}
STOP_COLOURS = {
    "": "#009E73",
    "obstacle": "#E69F00",
    "goal_reached": "#56B4E9",
    "stale_scan": "#D55E00",
    "stale_fix": "#D55E00",
    "stale_imu": "#D55E00",
    "bad_scan": "#CC79A7",
    "bad_fix": "#7B3294",
    "bad_imu": "#7B3294",
    "bad_goal": "#7B3294",
}
FAULT_COLOURS = {"stale_scan": "#D55E00", "nan_fix": "#7B3294", "short_scan": "#CC79A7"}


def _outcome_colour(outcome: str) -> str:
    return OUTCOME_COLOURS.get(outcome, "#CC79A7" if outcome.startswith("stop:") else "#000000")


# --- R12 ------------------------------------------------------------------------------------------


def plot_latency(deployment: Any) -> plt.Figure:
    """R12: histograms of single-state call times per engine (and of the node's ticks in the closed
    loop), log time axis, with the 200 ms control period; and their p50 / p95 / p99."""
    use_style()
    samples = {**deployment.latency_samples, "node_tick": np.asarray(deployment.node.latency_ms)}
    fig, (ax_h, ax_p) = plt.subplots(1, 2, figsize=(11.5, 4.2), gridspec_kw={"width_ratios": [3, 2]})
    low = min(float(np.min(s)) for s in samples.values())
    high = max(max(float(np.max(s)) for s in samples.values()), CONTROL_PERIOD_MS)
    bins = np.geomspace(low * 0.8, high * 1.3, 90)
    for name, s in samples.items():
        p99 = float(np.percentile(s, 99))
        ax_h.hist(
            s,
            bins=bins,
            weights=np.full(len(s), 1.0 / len(s)),
            histtype="step",
            lw=1.6,
            color=ENGINE_COLOURS[name],
            linestyle="--" if name == "node_tick" else "-",
            label=f"{ENGINE_LABELS[name]}: p99 {p99:.3g} ms",
        )
    ax_h.set_ylim(0, ax_h.get_ylim()[1] * 1.45)
    ax_h.axvline(CONTROL_PERIOD_MS, color="k", lw=1.2, ls=":")
    ax_h.text(
        CONTROL_PERIOD_MS,
        ax_h.get_ylim()[1] * 0.95,
        "control period\n200 ms (5 Hz) ",
        ha="right",
        va="top",
        fontsize=8,
    )
    ax_h.set(
        xscale="log",
        xlabel="time per call [ms] (log)",
        ylabel="fraction of calls",
        title="per-call latency, one state, one thread",
    )
    ax_h.legend(fontsize=8, loc="upper left")

    names = list(samples)
    quantiles = (50, 95, 99)
    width = 0.8 / len(quantiles)
    for k, q in enumerate(quantiles):
        values = [float(np.percentile(samples[n], q)) for n in names]
        ax_p.bar(
            np.arange(len(names)) + (k - 1) * width, values, width, label=f"p{q}", color=f"C{k}", alpha=0.85
        )
    for i, n in enumerate(names):
        p99 = float(np.percentile(samples[n], 99))
        ax_p.text(
            i + width, p99 * 1.15, f"{CONTROL_PERIOD_MS / p99:,.0f}×", ha="center", va="bottom", fontsize=8
        )
    ax_p.axhline(CONTROL_PERIOD_MS, color="k", lw=1.2, ls=":")
    ax_p.text(len(names) - 0.5, CONTROL_PERIOD_MS * 0.8, "200 ms", ha="right", va="top", fontsize=8)
    ax_p.set_xticks(np.arange(len(names)), [ENGINE_LABELS[n].replace(" (", "\n(") for n in names], fontsize=8)
    ax_p.set(
        yscale="log",
        ylabel="ms (log)",
        ylim=(low * 0.5, CONTROL_PERIOD_MS * 40),
        title="percentiles (labels: 200 ms / p99)",
    )
    ax_p.legend(fontsize=8, loc="upper left", ncol=3)
    machine = deployment.machine
    fig.suptitle(
        f"{deployment.config.latency_calls:,} timed calls per engine ({deployment.node.latency_ms.size} node "
        f"ticks); {machine['cpu']}; torch {machine['torch']}, onnxruntime {machine['onnxruntime']}",
        fontsize=9,
    )
    return fig


# --- R11 ------------------------------------------------------------------------------------------


def plot_node_timeline(run: Any, *, title: str | None = None) -> plt.Figure:
    """R11: per node tick, the delay from the scan's stamp to the ``/cmd_vel`` stamp (scan age on the bus
    clock plus the measured compute time), the smallest of the node's 16 beams, the commanded v and omega
    (held until the next tick), and why the node stopped; episode ends are marked by outcome, injected
    faults shaded."""
    use_style()
    fig, axes = plt.subplots(
        5, 1, figsize=(11.5, 9.0), sharex=True, gridspec_kw={"height_ratios": [2.2, 1.5, 1.5, 1.5, 1.3]}
    )
    ax_d, ax_r, ax_v, ax_w, ax_s = axes
    t = np.asarray(run.stamp)
    delay = np.maximum(np.asarray(run.delay_ms), 1e-3)  # NaN (not drawn) before the first scan arrives
    for kind, start, end in run.faults:
        for ax in axes:
            ax.axvspan(start, end, color=FAULT_COLOURS.get(kind, "#999999"), alpha=0.14, lw=0)
        ax_d.text(
            (start + end) / 2,
            1.0,
            kind.replace("_", " "),
            transform=ax_d.get_xaxis_transform(),
            ha="center",
            va="bottom",
            fontsize=8,
            color=FAULT_COLOURS.get(kind, "#555555"),
        )
    for episode in run.episodes[1:]:
        for ax in axes:
            ax.axvline(episode.t_start, color="#777777", lw=0.6, ls="--")
    ax_d.semilogy(t, delay, ".", ms=3, color="#0072B2", label="scan stamp → /cmd_vel stamp")
    ax_d.axhline(CONTROL_PERIOD_MS, color="k", ls=":", lw=1)
    ax_d.axhline(run.stale_after * 1e3, color="#D55E00", ls=":", lw=1)
    ax_d.text(t[-1], CONTROL_PERIOD_MS, "control period ", ha="right", va="bottom", fontsize=8)
    ax_d.text(t[-1], run.stale_after * 1e3, "watchdog ", ha="right", va="bottom", fontsize=8, color="#D55E00")
    ax_d.set(
        ylabel="delay [ms] (log)", ylim=(min(float(np.nanmin(delay)) * 0.5, 0.1), run.stale_after * 1e3 * 8)
    )
    ax_d.legend(fontsize=8, loc="upper left")

    ax_r.plot(t, run.min_range_m, ".-", ms=2.5, lw=0.8, color="#009E73")
    ax_r.axhline(1.0, color="#D55E00", ls=":", lw=1)
    ax_r.text(t[-1], 1.0, "1 m rule ", ha="right", va="bottom", fontsize=8, color="#D55E00")
    ax_r.set(ylabel="min range [m]\n(node, 16 beams)", ylim=(0.0, 5.3))
    episode_of_tick = np.asarray(run.episode)
    for k in range(len(run.episodes)):  # one line per episode: an episode's last command is never applied
        mask = episode_of_tick == k
        ax_v.step(t[mask], np.asarray(run.v)[mask], where="post", color="#0072B2", lw=1.2)
        ax_w.step(t[mask], np.asarray(run.omega)[mask], where="post", color="#CC79A7", lw=1.2)
    ax_v.axhline(run.v_max, color="#999999", lw=0.8, ls=":")
    ax_v.set(ylabel="v [m/s]", ylim=(-0.05 * run.v_max, 1.1 * run.v_max))
    for sign in (-1, 1):
        ax_w.axhline(sign * run.omega_max, color="#999999", lw=0.8, ls=":")
    ax_w.set(ylabel="ω [rad/s]", ylim=(-1.15 * run.omega_max, 1.15 * run.omega_max))
    seen: set[str] = set()
    for episode in run.episodes:
        label = episode.outcome if episode.outcome not in seen else None
        seen.add(episode.outcome)
        ax_v.plot(
            episode.t_end,
            run.v_max * 1.02,
            "v",
            ms=7,
            color=_outcome_colour(episode.outcome),
            label=label,
            clip_on=False,
        )
    ax_v.legend(fontsize=7, loc="lower left", ncol=5, title="episode end", title_fontsize=7)

    reasons = np.asarray(run.stop_reason, dtype=object)
    levels = [""] + sorted({str(r) for r in reasons if r})
    for i, level in enumerate(levels):
        mask = reasons == level
        ax_s.plot(
            t[mask], np.full(mask.sum(), i), "|", ms=9, mew=1.5, color=STOP_COLOURS.get(level, "#000000")
        )
    ax_s.set_yticks(range(len(levels)), ["driving"] + levels[1:], fontsize=8)
    ax_s.set_ylim(-0.6, len(levels) - 0.4)
    ax_s.grid(False, axis="y")
    ax_s.set(xlabel="bus time [s]")
    n_ep = len(run.episodes)
    fig.suptitle(
        title
        or f"policy node, {run.env_steps} control steps, {n_ep} episode{'s' * (n_ep != 1)}: "
        f"{len(run.errors)} logged errors",
        fontsize=10,
    )
    return fig


# --- R13 ------------------------------------------------------------------------------------------


def plot_watchdog(run: Any) -> plt.Figure:
    """The node timeline of the watchdog demonstration (the loop with injected faults)."""
    return plot_node_timeline(run, title="policy node with injected faults (watchdog demonstration)")


def graph_layers(
    graph: dict[str, dict[str, Any]],
) -> tuple[dict[tuple[str, str], tuple[int, float]], list[tuple[tuple[str, str], tuple[str, str], bool]]]:
    """A layered layout of a node/topic graph: vertex -> (layer, position in layer), and the edges
    ``(source, target, is_back_edge)``. Vertices are ``("node", name)`` and ``("topic", name)``.

    The node that publishes the most topics is the root; edges that close a cycle (found by a depth-first
    search from it) are back edges; every other vertex sits one layer after its furthest predecessor,
    and vertices of a layer are ordered by the mean position of their predecessors.
    """
    edges: list[tuple[tuple[str, str], tuple[str, str]]] = []
    vertices: set[tuple[str, str]] = set()
    published: dict[str, int] = defaultdict(int)
    for topic, info in sorted(graph.items()):
        t = ("topic", topic)
        vertices.add(t)
        for pub in sorted(info["publishers"]):
            edges.append((("node", pub), t))
            vertices.add(("node", pub))
            published[pub] += 1
        for sub in info["subscribers"]:
            edges.append((t, ("node", sub)))
            vertices.add(("node", sub))
    adjacency: dict[tuple[str, str], list[tuple[str, str]]] = defaultdict(list)
    for a, b in edges:
        adjacency[a].append(b)
    state: dict[tuple[str, str], int] = {}
    back: set[tuple[tuple[str, str], tuple[str, str]]] = set()

    def visit(u: tuple[str, str]) -> None:
        state[u] = 1
        for v in adjacency[u]:
            if state.get(v) == 1:
                back.add((u, v))
            elif v not in state:
                visit(v)
        state[u] = 2

    nodes = sorted(v for v in vertices if v[0] == "node")
    if nodes:
        visit(max(nodes, key=lambda v: (published[v[1]], [-ord(c) for c in v[1]])))
    for v in sorted(vertices):
        if v not in state:
            visit(v)
    forward = [(a, b) for a, b in edges if (a, b) not in back]
    layer = {v: 0 for v in vertices}
    for _ in range(len(vertices)):
        for a, b in forward:
            layer[b] = max(layer[b], layer[a] + 1)
    position: dict[tuple[str, str], tuple[int, float]] = {}
    for level in range(max(layer.values(), default=0) + 1):
        members = [v for v in sorted(vertices) if layer[v] == level]

        def key(v: tuple[str, str]) -> tuple[float, str]:
            preds = [position[a][1] for a, b in forward if b == v and a in position]
            return (float(np.mean(preds)) if preds else 0.0, v[1])

        members.sort(key=key)
        for i, v in enumerate(members):
            position[v] = (level, i - (len(members) - 1) / 2)
    return position, [(a, b, (a, b) in back) for a, b in edges]


def plot_node_graph(run: Any) -> plt.Figure:
    """R13: the nodes (ellipses) and topics (boxes, with message type and count) of the bus, arrows from
    publisher to topic to subscriber, laid out by :func:`graph_layers`; the loop closing back to the
    simulator is drawn as an arc below."""
    use_style()
    graph = run.graph if hasattr(run, "graph") else run
    counts = getattr(run, "counts", {}) or {}
    position, edges = graph_layers(graph)
    n_layers = max(p[0] for p in position.values()) + 1
    tallest = max(sum(1 for p in position.values() if p[0] == level) for level in range(n_layers))
    dx, dy, box_w, box_h = 2.7, 1.15, 1.9, 0.78
    fig, ax = plt.subplots(figsize=(1.9 * n_layers + 1.2, 0.95 * tallest + 2.0))
    xy = {v: (p[0] * dx, -p[1] * dy) for v, p in position.items()}
    for (kind, name), (x, y) in xy.items():
        if kind == "node":
            ax.add_patch(
                Ellipse((x, y), box_w, box_h, facecolor="#DCEBF7", edgecolor="#0072B2", lw=1.5, zorder=3)
            )
            ax.text(x, y, name, ha="center", va="center", fontsize=9, fontweight="bold", zorder=4)
        else:
            ax.add_patch(
                FancyBboxPatch(
                    (x - box_w / 2, y - box_h / 2),
                    box_w,
                    box_h,
                    boxstyle="round,pad=0.02",
                    facecolor="#F2F2F2",
                    edgecolor="#555555",
                    lw=1.0,
                    zorder=3,
                )
            )
            types = "/".join(graph[name]["types"])
            count = counts.get(name)
            label = f"{name}\n{types}" + (f"\n{count:,} msgs" if count is not None else "")
            ax.text(x, y, label, ha="center", va="center", fontsize=7.5, family="monospace", zorder=4)
    low = min(y for _, y in xy.values())
    for a, b, is_back in edges:
        (xa, ya), (xb, yb) = xy[a], xy[b]
        if is_back:
            bottom = low - 0.9 * dy
            path_x = [xa, xa, xb, xb]
            path_y = [ya - box_h / 2, bottom, bottom, yb - box_h / 2]
            ax.plot(path_x[:3], path_y[:3], color="#D55E00", lw=1.3, zorder=2)
            ax.add_patch(
                FancyArrowPatch(
                    (path_x[2], path_y[2]),
                    (path_x[3], path_y[3]),
                    arrowstyle="-|>",
                    mutation_scale=12,
                    color="#D55E00",
                    lw=1.3,
                    zorder=2,
                )
            )
            continue
        start = (xa + box_w / 2, ya) if xb > xa else (xa - box_w / 2, ya)
        end = (xb - box_w / 2, yb) if xb > xa else (xb + box_w / 2, yb)
        ax.add_patch(
            FancyArrowPatch(
                start,
                end,
                arrowstyle="-|>",
                mutation_scale=12,
                color="#333333",
                lw=1.1,
                connectionstyle="arc3,rad=0.0",
                zorder=2,
            )
        )
    xs = [x for x, _ in xy.values()]
    ys = [y for _, y in xy.values()]
    ax.set_xlim(min(xs) - box_w, max(xs) + box_w)
    ax.set_ylim(low - 1.3 * dy, max(ys) + box_h)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(
        "nodes (ellipses) and topics (boxes) of the in-process bus; arrows: publish → subscribe", fontsize=9
    )
    return fig


# --- tables ---------------------------------------------------------------------------------------


def _e(x: float) -> str:
    return f"{x:.2e}"


def deployment_table_html(deployment: Any) -> str:
    """The parity / FP16 / success table of the page (C12), as HTML."""
    d = deployment
    target = d.config.parity_target
    n = d.config.parity_states
    rows = []
    for name, label in (("random", "random states"), ("on_policy", "on-policy E0 states")):
        p = d.parity[name]
        rows.append(
            (
                f"ONNX vs torch, max |Δa|, {n:,} {label}",
                _e(p["float32"]),
                f"&lt; {target:.0e}: {'met' if p['float32'] < target else 'missed'}",
            )
        )
    for name, label in (("random", "random"), ("on_policy", "on-policy")):
        p = d.parity[name]
        rows.append(
            (
                f"max |Δa| from a float64 copy: ONNX / torch float32 ({label})",
                f"{_e(p['float64'])} / {_e(p['torch_floor'])}",
                "torch's own: the float32 noise floor",
            )
        )
    for mode, label in (("weights", "FP16 weights"), ("weights+activations", "FP16 weights + activations")):
        f = d.fp16[mode]["on_policy"]
        rows.append(
            (
                f"{label}: max / mean |Δa| (on-policy)",
                f"{_e(f['max'])} / {_e(f['mean'])}",
                f"max over v: {_e(f['max_v'])}, ω: {_e(f['max_omega'])}",
            )
        )
    episodes = d.config.suite_episodes
    s = d.success
    rows.append(
        (
            f"E0 success, torch / ONNX / FP16 ({episodes} fixed episodes)",
            f"{s['torch']:.1%} / {s['onnx']:.1%} / {s['fp16']:.1%}",
            f"change: ONNX {s['onnx'] - s['torch']:+.1%}, FP16 {s['fp16'] - s['torch']:+.1%}",
        )
    )
    rows.append(
        (
            "E0 episodes whose outcome changed vs torch",
            f"ONNX {d.outcome_changes('onnx')} / FP16 {d.outcome_changes('fp16')}",
            f"of {episodes}",
        )
    )
    head = "<tr><th>quantity</th><th>measured</th><th>target / reading</th></tr>"
    body = "".join(
        f"<tr><td>{html.escape(q)}</td><td><code>{html.escape(m)}</code></td><td>{r}</td></tr>"
        for q, m, r in rows
    )
    return f'<table class="deploy-c12"><thead>{head}</thead><tbody>{body}</tbody></table>'


def error_log_html(run: Any) -> str:
    """The node's logged errors grouped into runs of one reason: first and last tick, count, first message."""
    groups: list[list[Any]] = []
    for stamp, reason, message in run.errors:
        if groups and groups[-1][1] == reason and stamp - groups[-1][2] < 0.21:
            groups[-1][2] = stamp
            groups[-1][3] += 1
        else:
            groups.append([stamp, reason, stamp, 1, message])
    if not groups:
        return "<p>no errors were logged</p>"
    reasons = np.asarray(run.stop_reason, dtype=object)
    t = np.asarray(run.stamp)
    rows = []
    for first, reason, last, count, message in groups:
        mask = (t >= first - 1e-9) & (t <= last + 1e-9) & (reasons == reason)
        command = f"v = {np.max(np.abs(run.v[mask])):.1f}, ω = {np.max(np.abs(run.omega[mask])):.1f}"
        rows.append(
            f"<tr><td>{first:.1f}–{last:.1f} s</td><td><code>{html.escape(reason)}</code></td>"
            f"<td>{count}</td><td>{command}</td><td><code>{html.escape(message)}</code></td></tr>"
        )
    head = (
        "<tr><th>bus time</th><th>stop reason</th><th>ticks</th><th>published (max |·|)</th>"
        "<th>first logged message</th></tr>"
    )
    return f'<table class="deploy-errors"><thead>{head}</thead><tbody>{"".join(rows)}</tbody></table>'
