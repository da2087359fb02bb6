"""Thesis 001 sec. 5.3.2, mirrored: the trained actor deployed through ONNX and a ROS-like node.

The thesis deployed its trained network "with TensorRT" on a tracked robot driven through ROS (Ch. 1);
its sec. 5.3.2 (hardware, the ROS graph, the real runs) is missing from the source. The book stands
in for it (``../shared/specs/navigation.md`` sec. 8.2-8.3, claim C12, figures R11-R13) with one
cached job, :func:`deployment_run`, which takes the main laser run of
:mod:`thesis_lib.navigation.experiments` and

1. exports its actor to ONNX (opset 17, BN folded) in a temporary folder, and keeps the file size,
   the folded BN count and the operator counts;
2. measures parity, max |a_torch - a_onnx|, on ``parity_states`` random states (every feature
   uniform over its range) and as many on-policy E0 states, against the 1e-5 target, together with
   the float64 references (the float32 noise floor of torch itself, to read a miss against);
3. emulates TensorRT's FP16 mode (weights rounded to float16; and weights plus float16 activations)
   and reports the action deviation;
4. evaluates the torch, ONNX and FP16 policies on the same ``suite_episodes`` fixed E0 episodes
   (the "success change" of C12);
5. times ``latency_calls`` single-state calls of torch eager, TorchScript and onnxruntime, keeping
   every sample (R12);
6. drives the ONNX policy through :class:`~thesis_lib.navigation.deploy.bridge.SimBridge` and
   :class:`~thesis_lib.navigation.deploy.node.PolicyNode` in the E3 "real robot" stand-in for ``node_steps``
   control steps, episode after episode on one bus clock (R11 timeline, R13 node/topic graph);
7. repeats that loop with a fault injector between bridge and node (a stale scan, a NaN GPS fix, a
   scan of the wrong length) to show the watchdog's stop commands and logged errors.

The data of the figures ``navigation/latency`` (R12), ``navigation/node-timeline`` (R11),
``navigation/node-graph`` (R13) and ``navigation/watchdog`` are computed here (and registered in
:mod:`thesis_lib.navigation.plots`); :func:`c12` gives the measured values of C12.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import math
import platform
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import MISSING, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import onnxruntime
import torch

from thesis_lib.core.config import is_number, parameters_docstring, setting, validate
from thesis_lib.core.profiles import PROFILES, budget, current_profile
from thesis_lib.core.runner import run_jobs
from thesis_lib.core.seeding import spawn_seeds
from thesis_lib.navigation import experiments as navigation
from thesis_lib.navigation.deploy import geo, messages
from thesis_lib.navigation.deploy import onnx as op
from thesis_lib.navigation.deploy.bridge import SimBridge
from thesis_lib.navigation.deploy.bus import Bus
from thesis_lib.navigation.deploy.messages import SCAN_MODES
from thesis_lib.navigation.deploy.node import LOGGER as NODE_LOGGER
from thesis_lib.navigation.deploy.node import PolicyNode
from thesis_lib.navigation.env import SENSORS, SUITES, MaplessNavEnv, NavConfig, suite

torch.set_num_threads(1)

NOTEBOOK = "notebooks/navigation/deployment.md"
DEPLOY_SEED = 5_320  # thesis sec. 5.3.2; the seed of the on-policy states, random states and node episodes
CONTROL_PERIOD_MS = 200.0  # 5 Hz (spec sec. 8.3 (3); control_dt of the env)
ENGINES: tuple[str, ...] = op.ENGINES
FP16_MODES: tuple[str, ...] = ("weights", "weights+activations")
STATE_SETS: tuple[str, ...] = ("random", "on_policy")
SAFETY_STOPS: tuple[str, ...] = ("obstacle", "goal_reached")
FAULT_KINDS: tuple[str, ...] = ("stale_scan", "nan_fix", "short_scan")
SIM_TOPICS: dict[str, str] = {"scan": "/sim/scan", "fix": "/sim/fix"}
"""Where the bridge publishes scan and fix in the watchdog demonstration, upstream of the fault injector."""


# --- configuration ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class DeployConfig:
    """The deployment checks of spec sec. 8.3 on the main laser run of ``profile``.

    The budgets (``parity_states``, ``latency_calls``, ``node_steps``, ``suite_episodes``) come from
    ``budget("navigation")`` (:func:`deploy_config`); the thesis's sec. 5.3.2 is missing, so everything
    is REC. The closed loop runs in ``node_suite`` (E3, the "real robot" stand-in), the success change
    is measured on ``eval_suite`` (E0); the bridge adds E3's sensor errors (GPS noise and bias walk, IMU
    yaw noise and bias, range noise and dropout, latency) to the messages, since the node builds its
    own observation from them. The bridge publishes a dense scan (``n_scan_beams`` over ``scan_fov_deg``,
    a Hokuyo-class lidar, spec A16) that the node pools to the 16 beams (``scan_mode``).

    An episode of the closed loop also ends when the node has held a safety stop (obstacle closer than
    1 m, or goal reached by its own GPS estimate) for ``safety_hold_ticks`` ticks while the simulator
    has not ended it: the robot stands and will not move again. ``faults`` is the watchdog
    demonstration, each fault ``(kind, t_start, t_end)`` in seconds of the bus clock: ``stale_scan``
    drops the scans, ``nan_fix`` sends NaN latitudes, ``short_scan`` cuts ``short_scan_cut`` ranges off
    every scan, for messages stamped in ``[t_start, t_end)``.
    """

    profile: str = setting(
        MISSING, "REC §5.6", "the compute profile whose main laser run is deployed", choices=PROFILES
    )
    sensor: str = setting(
        "laser", "THESIS §5.1", 'the deployed agent\'s sensor ("a laser scanner first")', choices=SENSORS
    )
    parity_states: int = setting(
        10_000,
        "REC §8.3",
        "random states (and as many on-policy ones) of the torch/ONNX parity check",
        integer=True,
        low=1,
    )
    parity_target: float = setting(
        1e-5, "REC §8.3 (C12)", "the parity target, max |a_torch - a_onnx|", low=0.0, low_open=True
    )
    opset: int = setting(17, "REC §8.3", "ONNX opset of the export", integer=True, low=13)
    latency_calls: int = setting(
        2_000, "REC §8.3", "timed single-state calls per engine", integer=True, low=1
    )
    latency_warmup: int = setting(
        50, "REC (the book's choice)", "untimed calls per engine before timing", integer=True, low=0
    )
    suite_episodes: int = setting(
        200,
        "REC §8.1",
        "fixed episodes on which the torch, ONNX and FP16 policies are scored",
        integer=True,
        low=1,
    )
    eval_suite: str = setting("E0", "REC §8.3 (C12)", "the suite of the success change", choices=SUITES)
    node_suite: str = setting(
        "E3",
        "REC §8.3",
        'the suite of the closed loop through the node (the "real robot" stand-in)',
        choices=SUITES,
    )
    node_steps: int = setting(
        600, "REC §8.3", "control steps of the closed loop, episode after episode", integer=True, low=1
    )
    n_scan_beams: int = setting(
        1081, "REC §8.3 (A16)", "beams of the dense scan the bridge publishes", integer=True, low=2
    )
    scan_fov_deg: float = setting(
        270.0, "REC §8.3 (A16)", "field of view of the dense scan [deg]", low=0.0, high=360.0, low_open=True
    )
    scan_mode: str = setting(
        "min",
        "REC §8.3",
        "how the node pools the dense scan to 16 beams: min-pooling of each sector, or the nearest beam",
        choices=SCAN_MODES,
    )
    stale_after: float = setting(
        0.5,
        "REC §8.3",
        "the watchdog: a zero Twist when the scan or the fix is older than this [s]",
        low=0.0,
        low_open=True,
    )
    safety_hold_ticks: int = setting(
        5,
        "REC (the book's choice)",
        "ticks of a held safety stop that end a closed-loop episode (1 s)",
        integer=True,
        low=1,
    )
    watchdog_steps: int = setting(
        50, "REC (the book's choice)", "control steps of the fault demonstration", integer=True, low=1
    )
    faults: tuple[tuple[str, float, float], ...] = setting(
        (("stale_scan", 2.0, 3.4), ("nan_fix", 5.0, 5.6), ("short_scan", 7.0, 7.6)),
        "REC (the book's choice)",
        "the injected faults (kind, t_start, t_end) of the watchdog demonstration [s of the bus clock]",
        instance=tuple,
    )
    short_scan_cut: int = setting(
        81, "REC (the book's choice)", "ranges cut off every scan by a short_scan fault", integer=True, low=1
    )

    def __post_init__(self) -> None:
        validate(self)
        for i, fault in enumerate(self.faults):
            if not (isinstance(fault, tuple) and len(fault) == 3):
                raise ValueError(f"faults[{i}]={fault!r} must be a (kind, t_start, t_end) tuple")
            kind, start, end = fault
            if kind not in FAULT_KINDS:
                raise ValueError(f"faults[{i}]: fault kind must be one of {FAULT_KINDS}, got {kind!r}")
            if not (is_number(start) and is_number(end) and 0.0 <= start < end):
                raise ValueError(
                    f"faults[{i}]: fault window must satisfy 0 <= t_start < t_end, got ({start!r}, {end!r})"
                )


DeployConfig.__doc__ = parameters_docstring(DeployConfig)


def deploy_config(profile: str | None = None, **changes: Any) -> DeployConfig:
    """The deployment checks under ``profile``'s budget (and any field overridden by ``changes``)."""
    profile = current_profile(profile)
    b = budget("navigation", profile)
    config = DeployConfig(
        profile=profile,
        parity_states=b["parity_states"],
        latency_calls=b["latency_calls"],
        node_steps=b["node_steps"],
        suite_episodes=b["suite_episodes"],
    )
    return dataclasses.replace(config, **changes)


# --- the ROS-like closed loop, episode after episode --------------------------------------------------


@dataclass(frozen=True)
class NodeEpisode:
    """One episode of the closed loop: its reset seed, how it ended, its env steps and bus times, and, at
    its last step, whether the robot touched an obstacle, whether the env's own 16 (noisy) beams read
    under the 1 m rule, and their smallest range (m; NaN when the episode ended before a step)."""

    seed: int
    outcome: str
    n_steps: int
    t_start: float
    t_end: float
    contact: bool = False
    sensor_collision: bool = False
    env_min_range: float = math.nan


@dataclass(frozen=True)
class NodeRun:
    """The policy node's timeline over one or more episodes on one bus clock (figures R11, R13).

    Per-tick arrays (one entry per node tick; an episode's first and last states both get a tick):
    ``stamp`` (bus time of the tick, s), ``scan_age_s`` (tick time minus the stamp of the scan
    used, on the bus clock), ``latency_ms`` (wall-clock time of the tick: validation, scan pooling,
    inference, publish), ``v`` and ``omega`` (the published ``/cmd_vel``), ``stop_reason`` (``""``
    when the policy drove), ``min_range_m`` (the smallest of the node's 16 pooled beams, NaN when the
    tick built no observation) and ``episode`` (index into ``episodes``). ``log`` holds the records the
    node wrote with ``logging`` (``"LEVEL t=...: message"``).
    """

    stamp: np.ndarray
    scan_age_s: np.ndarray
    latency_ms: np.ndarray
    min_range_m: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    stop_reason: np.ndarray
    episode: np.ndarray
    episodes: tuple[NodeEpisode, ...]
    errors: tuple[tuple[float, str, str], ...]
    graph: dict[str, dict[str, Any]]
    counts: dict[str, int]
    faults: tuple[tuple[str, float, float], ...]
    paths: tuple[np.ndarray, ...]
    v_max: float
    omega_max: float
    stale_after: float
    log: tuple[str, ...] = ()

    @property
    def env_steps(self) -> int:
        return int(sum(e.n_steps for e in self.episodes))

    @property
    def delay_ms(self) -> np.ndarray:
        """Scan stamp to ``/cmd_vel`` stamp: the scan's age on the bus clock plus the measured
        compute time."""
        return self.scan_age_s * 1e3 + self.latency_ms

    def stops(self) -> dict[str, int]:
        """Ticks per stop reason."""
        reasons, counts = np.unique(self.stop_reason[self.stop_reason != ""], return_counts=True)
        return {str(r): int(c) for r, c in zip(reasons, counts)}


class FaultInjector:
    """A node between the bridge and the policy node that corrupts messages in given time windows.

    It subscribes to the bridge's ``/sim/scan`` and ``/sim/fix`` and republishes them on ``/scan``
    and ``/fix``: unchanged, except for messages stamped in a fault window (:data:`FAULT_KINDS`):
    ``stale_scan`` drops the scan (the node keeps its last, ageing one), ``nan_fix`` replaces the
    latitude by NaN, ``short_scan`` removes the last ``cut`` ranges while the angle fields still
    describe the full scan.
    """

    def __init__(
        self,
        bus: Bus,
        faults: Sequence[tuple[str, float, float]],
        *,
        cut: int = 81,
        name: str = "fault_injector",
    ) -> None:
        self.bus, self.faults, self.cut, self.name = bus, tuple(faults), int(cut), name
        self.injected: list[tuple[float, str]] = []
        bus.subscribe(SIM_TOPICS["scan"], messages.LaserScan, self._on_scan, node=name)
        bus.subscribe(SIM_TOPICS["fix"], messages.NavSatFix, self._on_fix, node=name)
        bus.advertise(messages.TOPICS["scan"], messages.LaserScan, node=name)
        bus.advertise(messages.TOPICS["fix"], messages.NavSatFix, node=name)

    def _active(self, kind: str, stamp: float) -> bool:
        return any(k == kind and start - 1e-9 <= stamp < end - 1e-9 for k, start, end in self.faults)

    def _on_scan(self, scan: messages.LaserScan) -> None:
        stamp = scan.header.stamp
        if self._active("stale_scan", stamp):
            self.injected.append((stamp, "stale_scan"))
            return
        if self._active("short_scan", stamp):
            self.injected.append((stamp, "short_scan"))
            scan = dataclasses.replace(
                scan,
                ranges=np.array(scan.ranges[: -self.cut]),
                intensities=np.array(scan.intensities[: -self.cut]),
            )
        self.bus.publish(messages.TOPICS["scan"], scan)

    def _on_fix(self, fix: messages.NavSatFix) -> None:
        if self._active("nan_fix", fix.header.stamp):
            self.injected.append((fix.header.stamp, "nan_fix"))
            fix = dataclasses.replace(fix, latitude=math.nan)
        self.bus.publish(messages.TOPICS["fix"], fix)


def bridge_noise(env_config: NavConfig) -> dict[str, Any]:
    """The sensor noise the bridge adds to its messages, taken from an env config (E2/E3 values).

    ``env.scan`` and the true pose are noise-free, so the messages carry E3's noise only if the
    bridge adds it: white GPS noise and its bias walk, IMU yaw noise and bias, range noise and
    dropout, and the observation latency (the messages arrive late). E3's beam jitter and 1 cm
    quantisation act on the env's own observation only, which the node does not use.
    """
    return {
        "gps_noise": env_config.gps_noise,
        "imu_noise": math.radians(env_config.imu_yaw_noise_deg),
        "range_noise_const": env_config.range_noise_const,
        "range_noise_prop": env_config.range_noise_prop,
        "range_dropout": env_config.range_dropout,
        "gps_bias_walk": env_config.gps_bias_walk,
        "imu_yaw_bias": math.radians(env_config.imu_yaw_bias_deg),
        "latency": env_config.obs_latency,
    }


class _LogCapture(logging.Handler):
    """Keeps the node's log records (instead of printing them) for the page's error log."""

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(f"{record.levelname} {record.getMessage()}")


@contextlib.contextmanager
def _captured_node_log():
    logger, capture = NODE_LOGGER, _LogCapture()
    saved = (logger.propagate, logger.level)
    logger.addHandler(capture)
    logger.propagate = False
    logger.setLevel(logging.INFO)
    try:
        yield capture.lines
    finally:
        logger.removeHandler(capture)
        logger.propagate, level = saved
        logger.setLevel(level)


def drive(
    env: MaplessNavEnv,
    policy: Callable[[np.ndarray], np.ndarray],
    *,
    steps: int,
    seed: int,
    noise: dict[str, Any] | None = None,
    faults: Sequence[tuple[str, float, float]] = (),
    n_scan_beams: int = 1081,
    scan_fov_deg: float = 270.0,
    scan_mode: str = "min",
    stale_after: float = 0.5,
    safety_hold_ticks: int = 5,
    short_scan_cut: int = 81,
) -> NodeRun:
    """Drive ``policy`` through bridge and node for ``steps`` env steps, resetting after every episode end.

    The pieces are those of :func:`thesis_lib.navigation.deploy.bridge.run_closed_loop`, on one bus for all
    episodes: at ``t = 0`` the bridge publishes the first sensors and the node ticks on them; at every
    ``t = k dt`` the bridge applies the latest ``/cmd_vel`` with ``env.step`` and publishes, then
    the node ticks. An episode ends at the env's goal, collision or time-out, or when the node has held
    a safety stop for ``safety_hold_ticks`` ticks (outcome ``"stop:obstacle"`` / ``"stop:goal_reached"``);
    the bridge is then reset with the next seed and the node ticks at once on the new state.
    With ``faults``, a :class:`FaultInjector` sits between the bridge's scan and fix and the node.
    """
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps!r}")
    with _captured_node_log() as lines:
        run = _drive(
            env,
            policy,
            steps=steps,
            seed=seed,
            noise=noise,
            faults=faults,
            n_scan_beams=n_scan_beams,
            scan_fov_deg=scan_fov_deg,
            scan_mode=scan_mode,
            stale_after=stale_after,
            safety_hold_ticks=safety_hold_ticks,
            short_scan_cut=short_scan_cut,
        )
    return dataclasses.replace(run, log=tuple(lines))


def _drive(
    env: MaplessNavEnv,
    policy: Callable[[np.ndarray], np.ndarray],
    *,
    steps: int,
    seed: int,
    noise: dict[str, Any] | None,
    faults: Sequence[tuple[str, float, float]],
    n_scan_beams: int,
    scan_fov_deg: float,
    scan_mode: str,
    stale_after: float,
    safety_hold_ticks: int,
    short_scan_cut: int,
) -> NodeRun:
    dt = env.config.control_dt
    bus = Bus(start_time=0.0)
    noise = dict(noise or {})
    gps_noise, imu_noise = noise.pop("gps_noise", 0.0), noise.pop("imu_noise", 0.0)
    bridge = SimBridge(
        env,
        bus,
        gps_noise=gps_noise,
        imu_noise=imu_noise,
        n_scan_beams=n_scan_beams,
        scan_fov_deg=scan_fov_deg,
        seed=seed,
        topics=SIM_TOPICS if faults else None,
        **noise,
    )
    injector = FaultInjector(bus, faults, cut=short_scan_cut) if faults else None
    cfg = env.config
    node = PolicyNode(
        bus,
        policy,
        v_max=bridge.v_max,
        omega_max=bridge.omega_max,
        rate_hz=1.0 / dt,
        stale_after=stale_after,
        beam_angles=env.beam_angles,
        scan_mode=scan_mode,
        max_range=bridge.max_range,
        collision_range=cfg.collision_range,
        goal_radius=cfg.goal_radius,
        datum=geo.DEFAULT_DATUM,
        observation_fn=env.observation_from,
        first_tick=0.0,
    )
    seeds = iter(spawn_seeds(seed, steps + 1))  # at most one episode per step
    episodes: list[NodeEpisode] = []
    paths: list[np.ndarray] = []
    tick_episode: list[int] = []
    taken = 0

    def begin() -> tuple[int, float, int]:
        episode_seed = next(seeds)
        first = len(node.timeline)
        bridge.reset(seed=episode_seed, options={"mode": "full"})
        node.relocated()  # the reset put the robot somewhere else: its next fix is no jump
        node.timer.restart(bus.now())
        bus.advance(0.0)  # the node's first tick, on the new episode's first state
        return episode_seed, bus.now(), first

    episode_seed, t_start, first = begin()
    while True:
        bus.advance(dt)
        taken += 1
        held = 0
        for entry in reversed(node.timeline[first:]):
            if entry.stop_reason not in SAFETY_STOPS:
                break
            held += 1
        outcome = None
        if bridge.done:
            outcome = bridge.outcome
        elif held >= safety_hold_ticks:
            outcome = f"stop:{node.timeline[-1].stop_reason}"
            bridge.timer.cancel()
        elif taken >= steps:
            outcome = "running"
        if outcome is not None:
            info = bridge.infos[-1] if bridge.infos else {}
            episodes.append(
                NodeEpisode(
                    int(episode_seed),
                    outcome,
                    bridge.n_steps,
                    t_start,
                    bus.now(),
                    contact=bool(info.get("physical_contact", False)),
                    sensor_collision=bool(info.get("sensor_collision", False)),
                    env_min_range=float(info.get("min_range", math.nan)),
                )
            )
            paths.append(np.array(bridge.poses)[:, :2])
            tick_episode.extend([len(episodes) - 1] * (len(node.timeline) - len(tick_episode)))
            if taken >= steps:
                break
            episode_seed, t_start, first = begin()
    timeline = node.timeline
    return NodeRun(
        stamp=np.array([e.stamp for e in timeline]),
        scan_age_s=np.array([e.scan_age_s for e in timeline]),
        latency_ms=np.array([e.latency_ms for e in timeline]),
        min_range_m=np.array(
            [cfg.max_range * min(e.observation[:16]) if e.observation else math.nan for e in timeline]
        ),
        v=np.array([e.v for e in timeline]),
        omega=np.array([e.omega for e in timeline]),
        stop_reason=np.array([e.stop_reason or "" for e in timeline], dtype=object),
        episode=np.array(tick_episode, dtype=int),
        episodes=tuple(episodes),
        errors=tuple(node.errors),
        graph=bus.graph(),
        counts=dict(bus.counts),
        faults=tuple(faults) if injector else (),
        paths=tuple(paths),
        v_max=bridge.v_max,
        omega_max=bridge.omega_max,
        stale_after=float(stale_after),
    )


# --- latency ---------------------------------------------------------------------------------------


def percentiles(samples_ms: np.ndarray) -> dict[str, float]:
    """p50, p95, p99, mean and max of latency samples, ms."""
    p50, p95, p99 = np.percentile(samples_ms, [50, 95, 99])
    return {
        "p50_ms": float(p50),
        "p95_ms": float(p95),
        "p99_ms": float(p99),
        "mean_ms": float(np.mean(samples_ms)),
        "max_ms": float(np.max(samples_ms)),
        "n_calls": len(samples_ms),
    }


# --- the job --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Deployment:
    """Everything :func:`deployment_run` measured (see the module docstring).

    ``export``: ONNX file size (bytes), folded BN count, operators, parameters (ONNX and torch).
    ``parity``: state set -> ``float32`` (ONNX vs the torch actor, the C12 number), ``float64`` (ONNX
    vs a float64 copy) and ``torch_floor`` (torch float32 vs float64). ``fp16``: mode -> state set ->
    action deviation (max, mean, per action). ``success``: policy (torch, onnx, fp16) -> E0 success
    rate; ``outcomes`` the per-episode outcomes. ``latency``: engine -> percentiles; ``latency_samples``
    the raw samples, ms. ``node``: the closed loop in E3; ``watchdog``: the same loop with faults.
    """

    config: DeployConfig
    seed: int
    export: dict[str, Any]
    parity: dict[str, dict[str, float]]
    fp16: dict[str, dict[str, dict[str, float]]]
    success: dict[str, float]
    outcomes: dict[str, np.ndarray]
    latency: dict[str, dict[str, float]]
    latency_samples: dict[str, np.ndarray]
    node: NodeRun
    watchdog: NodeRun
    machine: dict[str, str]
    train_wall_time_s: float
    wall_time_s: float

    @property
    def parity_max(self) -> float:
        """The C12 parity number: the largest float32 torch/ONNX difference over both state sets."""
        return max(values["float32"] for values in self.parity.values())

    @property
    def parity_ok(self) -> bool:
        return self.parity_max < self.config.parity_target

    def outcome_changes(self, policy: str) -> int:
        """Episodes of the E0 evaluation whose outcome differs between torch and ``policy``."""
        return int(np.sum(self.outcomes[policy] != self.outcomes["torch"]))


def random_states(n: int, env_config: NavConfig, seed: int) -> np.ndarray:
    """``n`` states with every feature uniform over its range: ranges/5 in [0, 1], 1/d from the arena
    diagonal's reciprocal to the 1/d cap (10), heading/pi in [-1, 1]."""
    rng = np.random.default_rng(seed)
    states = np.empty((n, 18), dtype=np.float32)
    states[:, :16] = rng.random((n, 16))
    low = 1.0 / (env_config.arena_size * math.sqrt(2.0))
    states[:, 16] = rng.uniform(low, 1.0 / env_config.distance_floor, n)
    states[:, 17] = rng.uniform(-1.0, 1.0, n)
    return states


def _machine() -> dict[str, str]:
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": model,
        "python": platform.python_version(),
        "torch": torch.__version__,
        "onnxruntime": onnxruntime.__version__,
        "threads": str(torch.get_num_threads()),
    }


def deployment_run(config: DeployConfig, seed: int) -> Deployment:
    """All the deployment checks of spec sec. 8.3 on the main run of ``config.profile`` (see module doc)."""
    start = time.perf_counter()
    torch.set_num_threads(1)
    run = navigation.main_run(config.profile, sensor=config.sensor)
    actor = run.result.actor()
    seeds = spawn_seeds(seed, 4)  # random states, on-policy states, node episodes, (spare)
    eval_env_config = suite(config.eval_suite, sensor=config.sensor)
    torch_policy = op.TorchPolicy(actor)
    states = {
        "random": random_states(config.parity_states, run.config.env, seeds[0]),
        "on_policy": op.collect_states(
            MaplessNavEnv(eval_env_config), torch_policy, config.parity_states, seed=seeds[1]
        ),
    }
    fp16_actors = {
        "weights": op.fp16_rounded(actor),
        "weights+activations": op.fp16_rounded(actor, activations=True),
    }
    fp16 = {
        mode: {name: op.action_deviation(actor, module, s) for name, s in states.items()}
        for mode, module in fp16_actors.items()
    }
    with tempfile.TemporaryDirectory(prefix="thesis-deploy-") as workdir:
        path = op.export_actor(actor, Path(workdir) / "actor.onnx", opset=config.opset)
        summary = op.onnx_summary(path)
        export = {
            "file_bytes": path.stat().st_size,
            "folded_batchnorm": int(summary["metadata"]["folded_batchnorm"]),
            "bn_layers": sum(isinstance(m, torch.nn.BatchNorm1d) for m in actor.modules()),
            "ops": summary["ops"],
            "opset": summary["opset"],
            "inputs": summary["inputs"],
            "outputs": summary["outputs"],
            "onnx_parameters": summary["parameters"],
            "torch_parameters": sum(p.numel() for p in actor.parameters()),
            "torch_buffers": sum(b.numel() for b in actor.buffers() if b.is_floating_point()),
        }
        onnx_policy = op.OnnxPolicy(path)
        parity = {
            name: {
                "float32": op.parity(actor, onnx_policy, s, reference="float32"),
                "float64": op.parity(actor, onnx_policy, s, reference="float64"),
                "torch_floor": op.float32_noise_floor(actor, s),
            }
            for name, s in states.items()
        }
        policies = {
            "torch": torch_policy,
            "onnx": onnx_policy,
            "fp16": op.TorchPolicy(fp16_actors["weights+activations"]),
        }
        evaluations = {
            name: navigation.evaluate_policy(
                policy, eval_env_config, episodes=config.suite_episodes, seed=navigation.EVAL_SEED
            )
            for name, policy in policies.items()
        }
        engines = {
            "torch_eager": op.TorchPolicy(run.result.actor()),
            "torchscript": op.torchscript_policy(actor),
            "onnxruntime": onnx_policy,
        }
        samples = {
            name: op.time_calls(
                fn, states["on_policy"], n_calls=config.latency_calls, warmup=config.latency_warmup
            )
            for name, fn in engines.items()
        }
        node_env_config = suite(config.node_suite, sensor=config.sensor)
        loop = dict(
            noise=bridge_noise(node_env_config),
            n_scan_beams=config.n_scan_beams,
            scan_fov_deg=config.scan_fov_deg,
            scan_mode=config.scan_mode,
            stale_after=config.stale_after,
            safety_hold_ticks=config.safety_hold_ticks,
        )
        node = drive(
            MaplessNavEnv(node_env_config), onnx_policy, steps=config.node_steps, seed=seeds[2], **loop
        )
        watchdog = drive(
            MaplessNavEnv(node_env_config),
            onnx_policy,
            steps=config.watchdog_steps,
            seed=seeds[2],
            faults=config.faults,
            short_scan_cut=config.short_scan_cut,
            **loop,
        )
    return Deployment(
        config=config,
        seed=seed,
        export=export,
        parity=parity,
        fp16=fp16,
        success={name: e.success for name, e in evaluations.items()},
        outcomes={name: np.asarray(e.outcome) for name, e in evaluations.items()},
        latency={name: percentiles(s) for name, s in samples.items()},
        latency_samples=samples,
        node=node,
        watchdog=watchdog,
        machine=_machine(),
        train_wall_time_s=float(run.wall_time_s),
        wall_time_s=time.perf_counter() - start,
    )


def deployment(profile: str | None = None) -> Deployment:
    """The deployment checks under ``profile`` (cached; run in this process, so the timings are not
    shared with other jobs' workers)."""
    return run_jobs(deployment_run, [(deploy_config(profile), DEPLOY_SEED)], n_jobs=1, desc="deployment")[0]


# --- figures and C12 ------------------------------------------------------------------------------


def latency_figure(profile: str | None = None) -> Deployment:
    """R12: the latency samples of every engine and the node's ticks, against the 200 ms period."""
    return deployment(profile)


def node_timeline(profile: str | None = None) -> NodeRun:
    """R11: the node's timeline in the closed-loop E3 run."""
    return deployment(profile).node


def node_graph(profile: str | None = None) -> NodeRun:
    """R13: the bus's node/topic graph of the closed-loop run (with its message counts)."""
    return deployment(profile).node


def watchdog_timeline(profile: str | None = None) -> NodeRun:
    """The watchdog demonstration: the closed loop again, with the faults of ``DeployConfig.faults``."""
    return deployment(profile).watchdog


def c12(profile: str | None = None) -> dict[str, Any]:
    """The measured values of claim C12 (on-board inference with an optimised runtime).

    Keys: ``parity_max`` (max |torch - ONNX| over both state sets, float32), ``parity_target`` (1e-5),
    ``parity_random``, ``parity_on_policy``, ``parity_ok``, ``noise_floor`` (torch float32 vs float64,
    the larger of the two sets), ``fp16_max_deviation`` / ``fp16_mean_deviation`` (weights and
    activations in float16, on-policy states), ``fp16_weights_max_deviation``, ``success_torch``,
    ``success_onnx``, ``success_fp16`` (E0), ``success_change_onnx`` / ``success_change_fp16``,
    ``outcome_changes_onnx`` / ``outcome_changes_fp16`` (episodes), ``episodes``, ``p99_ms`` (engine ->
    p99), ``p99_max_ms``, ``node_tick_p99_ms``, ``control_period_ms`` (200), ``n_calls``.
    """
    d = deployment(profile)
    strict = d.fp16["weights+activations"]["on_policy"]
    return {
        "parity_max": d.parity_max,
        "parity_target": d.config.parity_target,
        "parity_ok": d.parity_ok,
        "parity_random": d.parity["random"]["float32"],
        "parity_on_policy": d.parity["on_policy"]["float32"],
        "noise_floor": max(v["torch_floor"] for v in d.parity.values()),
        "fp16_max_deviation": strict["max"],
        "fp16_mean_deviation": strict["mean"],
        "fp16_weights_max_deviation": d.fp16["weights"]["on_policy"]["max"],
        "success_torch": d.success["torch"],
        "success_onnx": d.success["onnx"],
        "success_fp16": d.success["fp16"],
        "success_change_onnx": d.success["onnx"] - d.success["torch"],
        "success_change_fp16": d.success["fp16"] - d.success["torch"],
        "outcome_changes_onnx": d.outcome_changes("onnx"),
        "outcome_changes_fp16": d.outcome_changes("fp16"),
        "episodes": d.config.suite_episodes,
        "p99_ms": {engine: d.latency[engine]["p99_ms"] for engine in ENGINES},
        "p99_max_ms": max(d.latency[engine]["p99_ms"] for engine in ENGINES),
        "node_tick_p99_ms": float(np.percentile(d.node.latency_ms, 99)),
        "control_period_ms": CONTROL_PERIOD_MS,
        "n_calls": d.config.latency_calls,
    }
