"""Thesis 001 sec. 5.2.1-5.2.4: the 2-D world and the DDPG agent, shown before any training.

The figure data of the two executed pages that come before training (Part II,
``notebooks/navigation/environment.md`` and ``notebooks/navigation/agent.md``). Nothing here trains;
every function runs in well under a second or two, and returns plain data (dataclasses of arrays
and numbers, never an env or a torch module):

- :func:`fig_5_1`: one layout seen by the laser (16 beams over +-90 deg from the centre) and by
  the depth camera (16 beams over +-45 deg from the front edge), thesis Fig 5.1;
- :func:`fig_5_2`: a sampled training layout for each sensor, with start pose and target (Fig 5.2);
- :func:`reward`: the step reward of eq. 5.3 under the ratio reading ``-d/n^2`` (the book's) and
  the product reading ``-d n^2`` (spec sec. 3.5, A3; claim C8), computed by
  :func:`~thesis_lib.navigation.env.nav_reward`;
- :func:`fig_5_3`, :func:`fig_5_4`: the actor and the critic, read off the torch modules of
  :mod:`thesis_lib.navigation.ddpg`, with their parameter tables at the thesis's widths (512/100)
  and at the widths the current profile trains with;
- :func:`table_5_1`: Table 5.1 from :class:`~thesis_lib.navigation.ddpg.NoiseConfig`, executed
  noise samples under the template reading and a true OU process, and the epsilon schedules;
- :func:`hyperparameters`: every setting of the environment and of the agent, with the value the
  profile uses and its provenance;
- :func:`env_speed`: a quick measurement of environment steps per second (not cached);
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import torch
from torch import nn

from thesis_lib.core.config import provenance_table as config_provenance_table
from thesis_lib.core.profiles import budget, current_profile
from thesis_lib.navigation.ddpg import (
    Actor,
    Critic,
    DDPGConfig,
    Exploration,
    NetConfig,
    NoiseConfig,
    epsilon_at,
    parameter_counts,
)
from thesis_lib.navigation.env import MaplessNavEnv, NavConfig, nav_reward, provenance_table

NOTEBOOK_ENV = "notebooks/navigation/environment.md"
NOTEBOOK_AGENT = "notebooks/navigation/agent.md"

#: Fig 5.1: the first seed from this one whose layout gives both sensors something to see.
FIG_5_1_SEED = 501
#: Fig 5.2: the reset seeds of the laser (a) and the depth (b) training layouts.
FIG_5_2_SEEDS: dict[str, int] = {"laser": 5201, "depth": 5202}
#: The Keras-style totals of spec sec. 5.3 (trainable + BN moving statistics) at the thesis's widths.
THESIS_WIDTHS = (512, 100)
SPEC_TOTALS: dict[str, int] = {"actor": 1_386_798, "critic": 1_492_369}
#: Table 5.1 as the thesis prints it.
THESIS_TABLE_5_1: dict[str, float] = {"theta": 1.0, "sigma": 0.2, "mu_v": 0.5, "mu_omega": 0.0}
NOISE_SEED = 51
NOISE_ACTION = (0.1, 0.3)  # a fixed actor output [v, omega]: a slow, turning robot
NOISE_EPSILONS = (1.0, 0.5, 0.1)
NOISE_STEPS = 200
SPEED_SEED = 7


# --- scenes (Figs 5.1, 5.2) ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Scene:
    """One state of the world as plain arrays: enough to redraw it and to read its observation.

    ``obstacles`` are the obstacle polygons (world frame, metres); ``pose`` is ``[x, y, yaw]``;
    ``origin`` the sensor origin; ``beam_angles`` the robot-frame beam angles [rad], index 0 the
    rightmost; ``ranges`` the measured ranges [m]; ``observation`` the 18-vector the agent gets.
    """

    sensor: str
    seed: int
    arena_size: float
    obstacles: list[np.ndarray]
    target: np.ndarray
    pose: np.ndarray
    robot_polygon: np.ndarray
    origin: np.ndarray
    beam_angles: np.ndarray
    ranges: np.ndarray
    max_range: float
    collision_range: float
    observation: np.ndarray
    target_distance: float

    @property
    def fov_deg(self) -> float:
        """The angular span of the beams' sectors [deg] (the field of view for centred sectors)."""
        step = float(np.diff(self.beam_angles).mean()) if len(self.beam_angles) > 1 else 0.0
        return math.degrees(self.beam_angles[-1] - self.beam_angles[0] + step)


def _scene(env: MaplessNavEnv, seed: int, observation: np.ndarray) -> Scene:
    x, y, _ = env.pose
    return Scene(
        sensor=env.config.sensor,
        seed=int(seed),
        arena_size=env.config.arena_size,
        obstacles=env.obstacle_polygons,
        target=env.target,
        pose=env.pose,
        robot_polygon=env.robot_polygon(),
        origin=env.sensor_origin(),
        beam_angles=env.beam_angles,
        ranges=env.last_ranges,
        max_range=env.config.max_range,
        collision_range=env.config.collision_range,
        observation=np.asarray(observation, dtype=np.float64),
        target_distance=float(math.hypot(env.target[0] - x, env.target[1] - y)),
    )


def scene_env(scene: Scene, **overrides: Any) -> MaplessNavEnv:
    """A fresh environment placed in ``scene`` (same obstacles, pose and target), for drawing it."""
    env = MaplessNavEnv(NavConfig(sensor=scene.sensor, arena_size=scene.arena_size, **overrides))
    env.reset(
        seed=scene.seed,
        options={"obstacles": list(scene.obstacles), "pose": scene.pose, "target": scene.target},
    )
    return env


def same_layout(scene: Scene, sensor: str) -> Scene:
    """``scene`` as seen by ``sensor``: the same obstacles, robot pose and target."""
    env = scene_env(replace(scene, sensor=sensor))
    obs = env.observation_from(env.last_ranges, *_polar(env))
    return _scene(env, scene.seed, obs)


def _polar(env: MaplessNavEnv) -> tuple[float, float]:
    x, y, yaw = env.pose
    dx, dy = env.target[0] - x, env.target[1] - y
    return math.hypot(dx, dy), math.atan2(dy, dx) - yaw


@dataclass(frozen=True)
class SensorComparison:
    """Fig 5.1: the same layout, pose and target seen by the laser and by the depth camera."""

    laser: Scene
    depth: Scene


def fig_5_1(profile: str | None = None) -> SensorComparison:
    """Thesis Fig 5.1, with a fixed seed. Layouts are drawn from ``FIG_5_1_SEED`` on until one gives
    an informative picture: the robot starts at least 5 m (the maximum range) from every wall, so
    that every return is an obstacle, at least 5 laser beams and 4 depth beams return, and the depth
    camera, whose origin is the front edge, starts at least 1.5 m from everything. The profile does
    not matter."""
    del profile
    env = MaplessNavEnv(NavConfig(sensor="laser"))
    for seed in range(FIG_5_1_SEED, FIG_5_1_SEED + 1000):
        obs, _ = env.reset(seed=seed)
        x, y, _ = env.pose
        reach, side = env.config.max_range, env.config.arena_size
        if min(x, y, side - x, side - y) < reach:
            continue
        laser = _scene(env, seed, obs)
        depth = same_layout(laser, "depth")
        hits_laser = int(np.sum(laser.ranges < laser.max_range))
        hits_depth = int(np.sum(depth.ranges < depth.max_range))
        if hits_laser >= 5 and hits_depth >= 4 and depth.ranges.min() >= 1.5:
            return SensorComparison(laser, depth)
    raise RuntimeError("no informative layout in 1000 seeds")  # pragma: no cover - never with the defaults


@dataclass(frozen=True)
class TrainingLayouts:
    """Fig 5.2: one sampled training layout per sensor (a: laser, b: depth), start pose and target."""

    laser: Scene
    depth: Scene


def fig_5_2(profile: str | None = None) -> TrainingLayouts:
    """Thesis Fig 5.2: the training world's generator (spec sec. 4.2) reset with the fixed seeds
    :data:`FIG_5_2_SEEDS`. The thesis does not say how its laser and camera worlds differ (A18);
    here only the sensor does. The profile does not matter."""
    del profile
    scenes = {}
    for sensor, seed in FIG_5_2_SEEDS.items():
        env = MaplessNavEnv(NavConfig(sensor=sensor))
        obs, _ = env.reset(seed=seed)
        scenes[sensor] = _scene(env, seed, obs)
    return TrainingLayouts(**scenes)


# --- the reward (eq. 5.3) -----------------------------------------------------------------------------


@dataclass(frozen=True)
class RewardReadings:
    """The non-terminal reward of eq. 5.3 on a grid of clearances and target distances.

    ``ratio[i, j]`` and ``product[i, j]`` are :func:`nav_reward` at target distance ``distance[i]``
    (metres; ``d_hat = distance / diagonal``) and smallest range ``clearance[j]`` (metres, the
    non-terminal range [1, 5] m), under ``reward_form="ratio"`` (the book's reading) and
    ``"product"`` (the literal extraction). ``best_clearance`` is, per reading and distance, the
    clearance with the highest reward.
    """

    clearance: np.ndarray
    distance: np.ndarray
    d_hat: np.ndarray
    diagonal: float
    ratio: np.ndarray
    product: np.ndarray
    best_clearance: dict[str, np.ndarray]
    goal_reward: float
    collision_reward: float
    collision_range: float


def reward(
    profile: str | None = None, d_hat: tuple[float, ...] = (0.1, 0.25, 0.5, 1.0), n_points: int = 81
) -> RewardReadings:
    """Eq. 5.3's shaping term, ``-d_hat / n^2`` and ``-d_hat n^2``, for clearances from the 1 m
    collision range to the 5 m maximum range, at the normalised target distances ``d_hat``. The
    profile does not matter."""
    del profile
    readings = {form: NavConfig(reward_form=form) for form in ("ratio", "product")}
    base = readings["ratio"]
    clearance = np.linspace(base.collision_range, base.max_range, n_points)
    distance = np.asarray(d_hat, dtype=np.float64) * base.diagonal
    values = {
        form: np.array([[nav_reward(config, float(d), float(n)) for n in clearance] for d in distance])
        for form, config in readings.items()
    }
    best = {form: clearance[np.argmax(v, axis=1)] for form, v in values.items()}
    return RewardReadings(
        clearance=clearance,
        distance=distance,
        d_hat=distance / base.diagonal,
        diagonal=base.diagonal,
        ratio=values["ratio"],
        product=values["product"],
        best_clearance=best,
        goal_reward=base.reward_goal,
        collision_reward=base.reward_collision,
        collision_range=base.collision_range,
    )


# --- the networks (Figs 5.3, 5.4) ---------------------------------------------------------------------

_NORM_NAMES = {nn.BatchNorm1d: "BN", nn.LayerNorm: "LN"}
# The output activations are applied in ``forward`` (torch.sigmoid, torch.tanh), not as modules.
_HEAD_ACTIVATIONS = {"v_head": "sigmoid", "omega_head": "tanh", "q_head": "linear"}
_HEAD_OUTPUTS = {"v_head": "v (linear velocity)", "omega_head": "ω (angular velocity)", "q_head": "Q(s, a)"}
_INPUT_NAMES = {
    "laser": "ranges",
    "distance": "1/d (target distance)",
    "heading": "h (heading error)",
    "action": "action [v, ω]",
}


@dataclass(frozen=True)
class Block:
    """One box of the drawing: a Dense layer with the normalisation and activation that follow it.

    ``modules`` are the torch submodule paths it groups (``"laser.0"``, ...); ``units`` its output
    width; ``fan_in`` its input width; the parameter counts are Keras-style
    (:func:`~thesis_lib.navigation.ddpg.parameter_counts`).
    """

    label: str
    units: int
    fan_in: int
    norm: str
    activation: str
    modules: tuple[str, ...]
    trainable: int
    non_trainable: int

    @property
    def total(self) -> int:
        return self.trainable + self.non_trainable


@dataclass(frozen=True)
class Branch:
    """An input branch (or an output head): its name, input or output, and its blocks in order."""

    name: str
    io: str
    width: int
    blocks: tuple[Block, ...]

    @property
    def total(self) -> int:
        return sum(b.total for b in self.blocks)


@dataclass(frozen=True)
class NetworkLayout:
    """The layout of an actor or a critic, read off its torch module.

    ``branches`` are the input branches in the order ``forward`` concatenates them; ``merge_width``
    the concatenation's width; ``trunk`` the blocks after it; ``heads`` the output layers;
    ``output`` what the network returns. Counts are Keras-style, in total.
    """

    network: str
    width: int
    branch_width: int
    branches: tuple[Branch, ...]
    merge_width: int
    trunk: tuple[Block, ...]
    heads: tuple[Branch, ...]
    output: str
    trainable: int
    non_trainable: int

    @property
    def total(self) -> int:
        return self.trainable + self.non_trainable

    @property
    def bn_layers(self) -> int:
        blocks = [b for br in self.branches for b in br.blocks] + list(self.trunk)
        return sum(b.norm == "BN" for b in blocks)


def _activation_name(module: nn.Module) -> str | None:
    for cls, name in ((nn.ReLU, "ReLU"), (nn.Sigmoid, "sigmoid"), (nn.Tanh, "tanh")):
        if isinstance(module, cls):
            return name
    return None


def _blocks(prefix: str, modules: list[tuple[str, nn.Module]]) -> list[Block]:
    """Group a sequence of modules into Dense [+ norm] [+ activation] blocks."""
    groups: list[list[tuple[str, nn.Module]]] = []
    for name, module in modules:
        if isinstance(module, nn.Linear) or not groups:
            groups.append([])
        groups[-1].append((name, module))
    blocks = []
    for group in groups:
        dense = group[0][1]
        if not isinstance(dense, nn.Linear):
            raise ValueError(f"{prefix}: a block must start with a Linear layer, got {type(dense).__name__}")
        norm = next((_NORM_NAMES[type(m)] for _, m in group[1:] if type(m) in _NORM_NAMES), "")
        act = next((a for _, m in group[1:] if (a := _activation_name(m))), None) or "linear"
        parts = (
            [f"Dense {dense.out_features}"] + ([norm] if norm else []) + ([act] if act != "linear" else [])
        )
        label = " · ".join(parts) + (" (linear)" if act == "linear" else "")
        trainable, non_trainable, _ = parameter_counts(nn.ModuleList([m for _, m in group]))
        blocks.append(
            Block(
                label=label,
                units=dense.out_features,
                fan_in=dense.in_features,
                norm=norm,
                activation=act,
                modules=tuple(f"{prefix}.{n}" if prefix else n for n, _ in group),
                trainable=trainable,
                non_trainable=non_trainable,
            )
        )
    return blocks


def network_layout(module: Actor | Critic) -> NetworkLayout:
    """The layout of ``module`` (an :class:`Actor` or a :class:`Critic`), from its submodules.

    Sequential children other than ``merge`` are the input branches, in definition order (the order
    of the concatenation in ``forward``); ``merge`` is the trunk after the concatenation; Linear
    children are the output heads, whose activations ``forward`` applies (sigmoid for ``v``, tanh for
    ``omega``, none for ``Q``). The merge width is checked against the branches' output widths.
    """
    branches, heads, trunk = [], [], None
    for name, child in module.named_children():
        if isinstance(child, nn.Sequential) and name != "merge":
            blocks = _blocks(name, list(child.named_children()))
            io = f"{_INPUT_NAMES.get(name, name)} ({blocks[0].fan_in})"
            branches.append(Branch(name=name, io=io, width=blocks[0].fan_in, blocks=tuple(blocks)))
        elif name == "merge":
            trunk = _blocks(name, list(child.named_children()))
        elif isinstance(child, nn.Linear):
            (block,) = _blocks("", [(name, child)])
            act = _HEAD_ACTIVATIONS.get(name, "linear")
            label = f"Dense {child.out_features} · {act}" if act != "linear" else block.label
            heads.append(
                Branch(
                    name=name,
                    io=_HEAD_OUTPUTS.get(name, name),
                    width=child.out_features,
                    blocks=(replace(block, label=label, activation=act),),
                )
            )
    if trunk is None or not branches or not heads:
        raise ValueError(f"{type(module).__name__} has no merge, branches or heads to draw")
    merge_width = sum(b.blocks[-1].units for b in branches)
    if merge_width != trunk[0].fan_in:
        raise ValueError(f"branch outputs sum to {merge_width}, but the merge takes {trunk[0].fan_in}")
    trainable, non_trainable, _ = parameter_counts(module)
    is_actor = isinstance(module, Actor)
    output = f"concatenate → [v, ω] ({sum(h.width for h in heads)})" if is_actor else "Q(s, a) (1)"
    return NetworkLayout(
        network="actor" if is_actor else "critic",
        width=module.net.width,
        branch_width=module.net.branch_width,
        branches=tuple(branches),
        merge_width=merge_width,
        trunk=tuple(trunk),
        heads=tuple(heads),
        output=output,
        trainable=trainable,
        non_trainable=non_trainable,
    )


def _layers_text(branch: Branch) -> str:
    """``"16 → 5 × [Dense 512 · BN · ReLU] → Dense 100 (linear)"``: a branch's blocks, runs collapsed."""
    parts, i, blocks = [str(branch.width)], 0, branch.blocks
    while i < len(blocks):
        j = i
        while j + 1 < len(blocks) and blocks[j + 1].label == blocks[i].label:
            j += 1
        parts.append(f"{j - i + 1} × [{blocks[i].label}]" if j > i else blocks[i].label)
        i = j + 1
    return " → ".join(parts)


@dataclass(frozen=True)
class NetworkFigure:
    """Fig 5.3 or 5.4: the layout at the thesis's widths (``full``) and at the profile's
    (``trained``), and the parameter table: one row per part, Keras-style totals at both widths.
    ``reconstructed`` names the submodules the thesis text does not describe (the critic after its
    merge, A9); ``spec_total`` is the spec's count at full width (sec. 5.3)."""

    full: NetworkLayout
    trained: NetworkLayout
    profile: str
    spec_total: int
    rows: list[dict[str, Any]]
    reconstructed: tuple[str, ...]


def _parameter_rows(full: NetworkLayout, trained: NetworkLayout) -> list[dict[str, Any]]:
    rows = []
    for fb, tb in zip(full.branches, trained.branches):
        rows.append(
            {"part": f"{fb.name} branch", "layers": _layers_text(fb), "full": fb.total, "trained": tb.total}
        )
    rows.append(
        {
            "part": "merge",
            "layers": f"concatenate ({full.merge_width}) → " + " → ".join(b.label for b in full.trunk),
            "full": sum(b.total for b in full.trunk),
            "trained": sum(b.total for b in trained.trunk),
        }
    )
    rows.append(
        {
            "part": "heads",
            "layers": ", ".join(f"{h.blocks[0].label} → {h.io}" for h in full.heads),
            "full": sum(h.total for h in full.heads),
            "trained": sum(h.total for h in trained.heads),
        }
    )
    rows.append(
        {"part": "total (Keras “Total params”)", "layers": "", "full": full.total, "trained": trained.total}
    )
    rows.append(
        {
            "part": "of which non-trainable (BN moving mean and variance)",
            "layers": f"{full.bn_layers} BN layers",
            "full": full.non_trainable,
            "trained": trained.non_trainable,
        }
    )
    rows.append({"part": "trainable", "layers": "", "full": full.trainable, "trained": trained.trainable})
    return rows


def profile_net(profile: str | None = None) -> NetConfig:
    """The networks the profile trains: the thesis's topology at ``budget("navigation")`` widths."""
    b = budget("navigation", profile)
    return NetConfig(width=int(b["width"]), branch_width=int(b["branch_width"]))


def _network_figure(kind: type[Actor] | type[Critic], profile: str | None) -> NetworkFigure:
    torch.set_num_threads(1)
    profile = current_profile(profile)
    full = network_layout(kind(NetConfig(width=THESIS_WIDTHS[0], branch_width=THESIS_WIDTHS[1])))
    trained = network_layout(kind(profile_net(profile)))
    name = "actor" if kind is Actor else "critic"
    return NetworkFigure(
        full=full,
        trained=trained,
        profile=profile,
        spec_total=SPEC_TOTALS[name],
        rows=_parameter_rows(full, trained),
        reconstructed=("merge", "q_head") if kind is Critic else (),
    )


def fig_5_3(profile: str | None = None) -> NetworkFigure:
    """Thesis Fig 5.3: the :class:`~thesis_lib.navigation.ddpg.Actor`'s layout and parameters, at the
    thesis's widths and at the profile's."""
    return _network_figure(Actor, profile)


def fig_5_4(profile: str | None = None) -> NetworkFigure:
    """Thesis Fig 5.4: the :class:`~thesis_lib.navigation.ddpg.Critic`'s layout and parameters
    (the head after the merge is the reconstruction A9), at the thesis's widths and the profile's."""
    return _network_figure(Critic, profile)


# --- exploration (Table 5.1, eq. 5.2) -------------------------------------------------------------------


@dataclass(frozen=True)
class NoiseFigure:
    """Table 5.1 and what it does.

    ``table``: the rows of Table 5.1 (parameter, value from ``NoiseConfig``, the thesis's value).
    ``template`` and ``ou``: executed actions (clipped to the box), shape ``(len(epsilons), steps, 2)``,
    for the fixed actor output ``action`` under the template reading and a true OU process (mode
    ``"ou"``, ``dt`` of the config), drawn from the same ``xi`` stream. ``stats``: per reading and
    epsilon, the mean and standard deviation of the executed ``v`` and ``omega`` and the fraction
    of steps that were clipped. ``episodes``/``eps_episode``: epsilon per episode (the book's schedule);
    ``steps``/``eps_by_step``: epsilon against environment steps for the per-episode schedule at two
    episode lengths, the template's ``"linear_step"`` option and the per-step decay reading.
    """

    table: list[dict[str, Any]]
    action: np.ndarray
    epsilons: np.ndarray
    template: np.ndarray
    ou: np.ndarray
    mu: np.ndarray
    sigma: float
    theta: float
    dt: float
    stats: list[dict[str, Any]]
    episodes: np.ndarray
    eps_episode: np.ndarray
    episodes_to: dict[str, int]
    steps: np.ndarray
    eps_by_step: dict[str, np.ndarray]
    eps_decay: float
    eps_explore_steps: int


def _executed(noise: NoiseConfig, action: np.ndarray, epsilon: float, steps: int, seed: int) -> np.ndarray:
    """``steps`` perturbed actions (before clipping) of one episode, from a fresh noise process."""
    explore = Exploration(noise, np.random.default_rng(seed))
    explore.reset()
    return np.array([explore(action, epsilon) for _ in range(steps)])


def table_5_1(
    profile: str | None = None,
    action: tuple[float, float] = NOISE_ACTION,
    epsilons: tuple[float, ...] = NOISE_EPSILONS,
    steps: int = NOISE_STEPS,
) -> NoiseFigure:
    """Table 5.1 from the default :class:`NoiseConfig`, and ``steps`` executed actions for the fixed
    actor output ``action`` at each epsilon, under ``mode="template"`` and ``mode="ou"``. The profile
    does not matter."""
    del profile
    template_cfg = NoiseConfig()
    ou_cfg = replace(template_cfg, mode="ou")
    a = np.asarray(action, dtype=np.float64)
    low, high = np.array([0.0, -1.0]), np.array([1.0, 1.0])
    table = [
        {
            "parameter": "θ",
            "field": "theta",
            "value": template_cfg.theta,
            "thesis": THESIS_TABLE_5_1["theta"],
        },
        {
            "parameter": "σ",
            "field": "sigma",
            "value": template_cfg.sigma,
            "thesis": THESIS_TABLE_5_1["sigma"],
        },
        {
            "parameter": "µ linear action",
            "field": "mu[0]",
            "value": template_cfg.mu[0],
            "thesis": THESIS_TABLE_5_1["mu_v"],
        },
        {
            "parameter": "µ angular action",
            "field": "mu[1]",
            "value": template_cfg.mu[1],
            "thesis": THESIS_TABLE_5_1["mu_omega"],
        },
    ]
    executed: dict[str, np.ndarray] = {}
    stats = []
    for mode, cfg in (("template", template_cfg), ("ou", ou_cfg)):
        runs = []
        for eps in epsilons:
            raw = _executed(cfg, a, eps, steps, NOISE_SEED)
            clipped = np.clip(raw, low, high)
            runs.append(clipped)
            stats.append(
                {
                    "reading": mode,
                    "epsilon": float(eps),
                    "v_mean": float(clipped[:, 0].mean()),
                    "v_std": float(clipped[:, 0].std()),
                    "omega_mean": float(clipped[:, 1].mean()),
                    "omega_std": float(clipped[:, 1].std()),
                    "clipped": float(np.mean(np.any(raw != clipped, axis=1))),
                }
            )
        executed[mode] = np.array(runs)
    episodes = np.arange(0, 1501)
    eps_episode = np.array([epsilon_at(template_cfg, episode=int(k), step=0) for k in episodes])
    episodes_to = {f"{level:g}": int(np.argmax(eps_episode < level)) for level in (0.5, 0.1, 0.01)}
    step_axis = np.unique(np.round(np.geomspace(1, 300_000, 400)).astype(np.int64))
    linear = replace(template_cfg, eps_schedule="linear_step")
    eps_by_step = {
        "per episode, 500-step episodes": template_cfg.eps0 * template_cfg.eps_decay ** (step_axis // 500),
        "per episode, 100-step episodes": template_cfg.eps0 * template_cfg.eps_decay ** (step_axis // 100),
        f"linear_step (template, {linear.eps_explore_steps:,} steps)": np.array(
            [epsilon_at(linear, episode=0, step=int(t)) for t in step_axis]
        ),
        "per step (rejected reading)": template_cfg.eps0
        * template_cfg.eps_decay ** step_axis.astype(np.float64),
    }
    return NoiseFigure(
        table=table,
        action=a,
        epsilons=np.asarray(epsilons, dtype=np.float64),
        template=executed["template"],
        ou=executed["ou"],
        mu=np.asarray(template_cfg.mu),
        sigma=template_cfg.sigma,
        theta=template_cfg.theta,
        dt=ou_cfg.dt,
        stats=stats,
        episodes=episodes,
        eps_episode=eps_episode,
        episodes_to=episodes_to,
        steps=step_axis,
        eps_by_step=eps_by_step,
        eps_decay=template_cfg.eps_decay,
        eps_explore_steps=linear.eps_explore_steps,
    )


# --- hyper-parameters ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Setting:
    """One row of the hyper-parameter table: the value in force under the profile, and its provenance.

    ``group`` is ``"environment"`` (a :class:`NavConfig` field) or ``"agent"`` (a
    :class:`DDPGConfig` field, nested ones dotted: ``net.width``). ``provenance`` is the library's
    tag (THESIS, AMBIG, EXT or REC, with the thesis's or the spec's section or ambiguity id);
    where the profile changes a default, it says so and keeps the default's tag.
    """

    group: str
    name: str
    value: str
    default: str
    provenance: str
    description: str


def _fmt(value: Any, name: str = "") -> str:
    """A setting's value for a table: thousands separators (not for seeds), short floats, tuples."""
    if name.endswith("seed"):
        return str(value)
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return str(value)
    if isinstance(value, tuple):
        return "(" + ", ".join(_fmt(v) for v in value) + ")"
    if isinstance(value, (int, np.integer)):
        return f"{int(value):,}"
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if v != 0 and (abs(v) < 1e-2 or abs(v) >= 1e5):
            return f"{v:.0e}".replace("e-0", "e-").replace("e+0", "e")
        return f"{v:g}"
    return str(value)


def agent_config(profile: str | None = None) -> DDPGConfig:
    """The DDPG settings the profile's training runs use: library defaults, with the networks'
    widths, the batch, the warm-up, the step budget and the evaluation cadence from
    ``budget("navigation")`` (the same fields the training experiment sets)."""
    b = budget("navigation", profile)
    return DDPGConfig(
        net=profile_net(profile),
        batch_size=int(b["batch_size"]),
        warmup=int(b["warmup"]),
        total_steps=int(b["train_steps"]),
        eval_every=int(b["eval_every"]),
        eval_episodes=int(b["eval_episodes"]),
    )


def _agent_rows(config: Any, prefix: str = "") -> list[tuple[str, Any, Any, str, str]]:
    """``(dotted name, value, default, provenance, doc)`` for every setting of ``config``, the rows of a
    nested configuration (``net``, ``noise``) in its place."""
    rows = []
    for r in config_provenance_table(config):
        if dataclasses.is_dataclass(r["value"]):
            rows += _agent_rows(r["value"], f"{prefix}{r['name']}.")
        else:
            rows.append((prefix + r["name"], r["value"], r["default"], r["provenance"], r["doc"]))
    return rows


def hyperparameters(profile: str | None = None) -> list[Setting]:
    """Every setting of the training world (``NavConfig`` of E0, thesis reset rules) and of the agent
    (``DDPGConfig`` under the profile), with its value, default and provenance, all read from the
    configurations' :func:`~thesis_lib.core.config.setting` fields
    (:func:`thesis_lib.core.config.provenance_table`)."""
    profile = current_profile(profile)
    rows = [
        Setting(
            "environment",
            r["name"],
            _fmt(r["value"], r["name"]),
            _fmt(r["default"], r["name"]),
            r["provenance"],
            r["doc"],
        )
        for r in provenance_table(NavConfig(sensor="laser", reset_mode="thesis"))
    ]
    for name, value, base, tag, doc in _agent_rows(agent_config(profile)):
        provenance = tag if value == base else f"REC: {profile} profile (default {_fmt(base, name)}: {tag})"
        rows.append(Setting("agent", name, _fmt(value, name), _fmt(base, name), provenance, doc))
    return rows


# --- the environment's speed, and a short random episode -----------------------------------------------


@dataclass(frozen=True)
class EnvSpeed:
    """Environment steps per second under a uniformly random policy, resets included."""

    dynamics: tuple[str, ...]
    steps: int
    seconds: np.ndarray
    episodes: np.ndarray

    @property
    def steps_per_s(self) -> np.ndarray:
        return self.steps / self.seconds

    @property
    def ms_per_step(self) -> np.ndarray:
        return 1e3 * self.seconds / self.steps


def env_speed(profile: str | None = None, sensor: str = "laser") -> EnvSpeed:
    """Time ``steps`` random-policy steps (1,000 under smoke, 3,000 otherwise) of the kinematic and
    the dynamic robot; every episode end is followed by a reset, as in training. Not cached: it is
    a measurement of the machine that builds the book."""
    steps = 1_000 if current_profile(profile) == "smoke" else 3_000
    names = ("kinematic", "dynamic")
    seconds, episodes = [], []
    for dynamics in names:
        env = MaplessNavEnv(NavConfig(sensor=sensor, dynamics=dynamics))
        rng = np.random.default_rng(SPEED_SEED)
        actions = np.column_stack([rng.uniform(0, 1, steps), rng.uniform(-1, 1, steps)]).astype(np.float32)
        env.reset(seed=SPEED_SEED)
        n_episodes = 0
        start = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                n_episodes += 1
                env.reset()
        seconds.append(time.perf_counter() - start)
        episodes.append(n_episodes)
    return EnvSpeed(dynamics=names, steps=steps, seconds=np.array(seconds), episodes=np.array(episodes))
