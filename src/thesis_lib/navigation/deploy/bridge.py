"""The 2-D simulator's sensors as ROS-like messages, and ``/cmd_vel`` back into ``env.step``: the closed
loop through which the book's "real" run drives the node (spec sec. 8.3).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from thesis_lib.core.config import is_int
from thesis_lib.navigation.deploy.bus import Bus
from thesis_lib.navigation.deploy.geo import DEFAULT_DATUM, GeoDatum
from thesis_lib.navigation.deploy.messages import (
    COLLISION_RANGE,
    GOAL_RADIUS,
    LASER_BEAM_ANGLES,
    MAX_RANGE,
    TOPICS,
    Header,
    Imu,
    LaserScan,
    NavSatFix,
    Twist,
    quaternion_from_yaw,
)
from thesis_lib.navigation.deploy.node import PolicyNode, TimelineEntry, timeline_record

# --- the simulator bridge and the closed loop ----------------------------------------------------------


def _env_config(env: Any) -> Any:
    base = getattr(env, "unwrapped", env)
    return getattr(base, "config", None)


def _config_value(env: Any, name: str, default: float) -> float:
    value = getattr(_env_config(env), name, None)
    return float(default if value is None else value)


class SimBridge:
    """The 2-D simulator's sensors as ROS-like messages, and ``/cmd_vel`` back into ``env.step`` (spec sec.
    8.3).

    Every control period (the env's ``control_dt``, 0.2 s) the bridge applies the latest ``/cmd_vel``
    with ``env.step([linear.x / v_max, angular.z / omega_max])`` (zero before the first command), then
    publishes, stamped with the bus time,

    - ``/scan``: a dense LaserScan from ``env.scan`` (``n_scan_beams`` beams over ``scan_fov_deg``,
      centred on the heading; a capped reading, no return within ``max_range``, is sent as ``inf``);
    - ``/fix``: the pose (x east, y north, m) through the datum to WGS-84, plus a bias that walks by
      N(0, gps_bias_walk^2) m per axis at every publish (zero at reset) and N(0, gps_noise^2) m per axis;
    - ``/imu/data``: the yaw plus a bias drawn per episode in [-imu_yaw_bias, imu_yaw_bias] rad and
      N(0, imu_noise^2) rad, as a quaternion;
    - ``/goal``: the target as a NavSatFix (noise-free), latched, whenever it changes.

    With ``latency = (lo, hi)`` the scan, fix and IMU messages of one publish are held back for ``k``
    control periods, ``k`` drawn per episode in [lo, hi]: each arrives ``k`` periods after it was
    measured, stamped with its measurement time (the ROS convention), so the node sees the state of
    ``k`` steps ago; nothing arrives during the first ``k`` periods of an episode. These are the pose
    noise and latency of suite E3 (spec sec. 8.1: a 0.02 m bias walk, a yaw bias of up to 5 deg, 1-2
    steps), applied here to the messages rather than to the env's observation.

    Parameters
    ----------
    env
        A ``MaplessNavEnv`` (or anything with ``pose``, ``target``, ``scan(angles)``, ``reset`` and
        ``step``; gymnasium wrappers are looked through for those).
    bus
        The bus.
    gps_noise, imu_noise
        Standard deviations, m and rad (spec E3: 0.5 m and 2 deg; default 0, the noise-free check).
    gps_bias_walk, imu_yaw_bias
        The GPS bias's random-walk step, m, and the bound of the IMU yaw bias, rad (spec E3: 0.02 m and
        5 deg; default 0).
    latency
        ``(lo, hi)`` control periods of sensor delay, integers, ``0 <= lo <= hi`` (spec E3: (1, 2);
        default (0, 0)).
    range_noise_const, range_noise_prop, range_dropout
        Scan realism, since ``env.scan`` is noise-free: N(0, (const + prop r)^2) m on every valid
        reading and a dropout probability (no return); spec E2: 0.01, 0.01 and 0.02. Default 0.
    n_scan_beams, scan_fov_deg
        The dense scan (REC: 1081 beams over 270 deg, a Hokuyo-class lidar; an assumption, spec A16).
    seed
        Seed of the sensor-noise generator.
    datum
        Where the env's origin is on Earth.
    v_max, omega_max
        Normalisation of ``/cmd_vel``; default the env config's.
    period
        Control period, s; default the env config's ``control_dt``.
    no_return_as_inf
        Send capped readings as ``inf`` (the ROS "no return"), which the node must map back to max range.
    """

    def __init__(
        self,
        env: Any,
        bus: Bus,
        *,
        gps_noise: float = 0.0,
        imu_noise: float = 0.0,
        n_scan_beams: int = 1081,
        scan_fov_deg: float = 270.0,
        seed: int | None = None,
        range_noise_const: float = 0.0,
        range_noise_prop: float = 0.0,
        range_dropout: float = 0.0,
        datum: GeoDatum = DEFAULT_DATUM,
        v_max: float | None = None,
        omega_max: float | None = None,
        period: float | None = None,
        no_return_as_inf: bool = True,
        name: str = "sim_bridge",
        topics: dict[str, str] | None = None,
        gps_bias_walk: float = 0.0,
        imu_yaw_bias: float = 0.0,
        latency: tuple[int, int] = (0, 0),
    ) -> None:
        for label, value in (
            ("gps_noise", gps_noise),
            ("imu_noise", imu_noise),
            ("range_noise_const", range_noise_const),
            ("range_noise_prop", range_noise_prop),
            ("gps_bias_walk", gps_bias_walk),
            ("imu_yaw_bias", imu_yaw_bias),
        ):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"SimBridge.{label} must be a finite number >= 0, got {value!r}")
        if not (len(latency) == 2 and all(is_int(k) for k in latency) and 0 <= latency[0] <= latency[1]):
            raise ValueError(f"SimBridge.latency must be two integers 0 <= lo <= hi, got {latency!r}")
        self.gps_bias_walk, self.imu_yaw_bias = float(gps_bias_walk), float(imu_yaw_bias)
        self.latency = (int(latency[0]), int(latency[1]))
        self._gps_bias, self._yaw_bias, self._delay = np.zeros(2), 0.0, 0
        self._pending: deque[list[tuple[str, Any]]] = deque()
        if not (0.0 <= range_dropout <= 1.0):
            raise ValueError(f"SimBridge.range_dropout must be in [0, 1], got {range_dropout!r}")
        self.range_noise = (float(range_noise_const), float(range_noise_prop))
        self.range_dropout = float(range_dropout)
        if not (is_int(n_scan_beams) and n_scan_beams >= 2):
            raise ValueError(f"SimBridge.n_scan_beams must be an integer >= 2, got {n_scan_beams!r}")
        if not (0.0 < scan_fov_deg <= 360.0):
            raise ValueError(f"SimBridge.scan_fov_deg must be in (0, 360], got {scan_fov_deg!r}")
        self.env, self.bus, self.name = env, bus, name
        self.base = getattr(env, "unwrapped", env)
        self.gps_noise, self.imu_noise = float(gps_noise), float(imu_noise)
        self.rng = np.random.default_rng(seed)
        self.datum = datum
        self.v_max = float(v_max) if v_max is not None else _config_value(env, "v_max", 1.0)
        self.omega_max = float(omega_max) if omega_max is not None else _config_value(env, "omega_max", 1.0)
        self.period = float(period) if period is not None else _config_value(env, "control_dt", 0.2)
        self.max_range = _config_value(env, "max_range", MAX_RANGE)
        self.no_return_as_inf = no_return_as_inf
        fov = math.radians(scan_fov_deg)
        self.scan_angles = np.linspace(-fov / 2.0, fov / 2.0, n_scan_beams)
        self.topics = {**TOPICS, **(topics or {})}
        for key, msg_type in (("scan", LaserScan), ("fix", NavSatFix), ("imu", Imu), ("goal", NavSatFix)):
            bus.advertise(self.topics[key], msg_type, node=name, latch=key == "goal")
        bus.subscribe(self.topics["cmd_vel"], Twist, self._on_cmd, node=name)
        self.cmd: Twist | None = None
        # created now (idle until reset), so that at equal deadlines the bridge's step and publish
        # come before the tick of a node created after it
        self.timer = bus.create_timer(self.period, self._tick, node=name)
        self.timer.cancel()
        self.done = False
        self.outcome = "none"
        self.n_steps = 0
        self.observations: list[np.ndarray] = []
        self.poses: list[np.ndarray] = []
        self.actions: list[np.ndarray] = []
        self.rewards: list[float] = []
        self.infos: list[dict] = []
        self._goal_sent: tuple[float, float] | None = None
        self._seq = 0

    def _on_cmd(self, msg: Twist) -> None:
        self.cmd = msg

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Reset the env, publish the first sensor messages and start the control timer."""
        obs, info = self.env.reset(seed=seed, options=options)
        self.done, self.outcome, self.n_steps, self.cmd, self._goal_sent = False, "none", 0, None, None
        self._gps_bias = np.zeros(2)
        self._yaw_bias = (
            float(self.rng.uniform(-self.imu_yaw_bias, self.imu_yaw_bias)) if self.imu_yaw_bias else 0.0
        )
        lo, hi = self.latency
        self._delay = int(self.rng.integers(lo, hi + 1)) if hi > lo else lo
        self._pending.clear()
        self.observations, self.poses, self.actions, self.rewards, self.infos = [], [], [], [], []
        self._record(obs)
        self.publish_sensors()
        self.timer.restart(self.bus.now() + self.period)
        return obs, info

    def _record(self, obs: np.ndarray) -> None:
        self.observations.append(np.asarray(obs, dtype=np.float64).copy())
        self.poses.append(np.asarray(self.base.pose, dtype=np.float64).copy())

    def _tick(self, now: float) -> None:
        if self.done:
            return
        cmd = self.cmd or Twist()
        action = np.array([cmd.linear.x / self.v_max, cmd.angular.z / self.omega_max], dtype=np.float32)
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.n_steps += 1
        self.actions.append(action)
        self.rewards.append(float(reward))
        self.infos.append(dict(info))
        self._record(obs)
        outcome = info.get("outcome", "none")
        if outcome not in (None, "none") or terminated or truncated:
            self.done = True
            self.outcome = (
                outcome if outcome not in (None, "none") else ("timeout" if truncated else "terminated")
            )
            self.timer.cancel()
        self.publish_sensors()

    def publish_sensors(self) -> None:
        """Measure ``/scan``, ``/fix``, ``/imu/data`` at the bus time and publish them (after the
        episode's latency), and ``/goal`` if it moved."""
        now = self.bus.now()
        messages: list[tuple[str, Any]] = []
        self._seq += 1
        x, y, yaw = (float(v) for v in self.base.pose)
        ranges = np.asarray(self.base.scan(self.scan_angles), dtype=np.float64)
        hit = ranges < self.max_range - 1e-9
        if self.range_noise[0] > 0 or self.range_noise[1] > 0:
            sigma = self.range_noise[0] + self.range_noise[1] * ranges
            ranges = np.where(
                hit,
                np.clip(ranges + sigma * self.rng.standard_normal(len(ranges)), 0.0, self.max_range),
                ranges,
            )
        if self.range_dropout > 0:
            hit = hit & (self.rng.random(len(ranges)) >= self.range_dropout)
        ranges = np.where(hit, ranges, np.inf if self.no_return_as_inf else self.max_range)
        increment = float(self.scan_angles[1] - self.scan_angles[0])
        messages.append(
            (
                self.topics["scan"],
                LaserScan(
                    header=Header(stamp=now, frame_id="laser", seq=self._seq),
                    angle_min=float(self.scan_angles[0]),
                    angle_max=float(self.scan_angles[-1]),
                    angle_increment=increment,
                    time_increment=0.0,
                    scan_time=self.period,
                    range_min=0.0,
                    range_max=self.max_range,
                    ranges=ranges,
                ),
            )
        )
        if self.gps_bias_walk > 0:
            self._gps_bias = self._gps_bias + self.rng.normal(0.0, self.gps_bias_walk, 2)
        east, north = x + self._gps_bias[0], y + self._gps_bias[1]
        if self.gps_noise > 0:
            east, north = (
                east + self.rng.normal(0.0, self.gps_noise),
                north + self.rng.normal(0.0, self.gps_noise),
            )
        lat, lon, alt = self.datum.to_geodetic(east, north, 0.0)
        var = self.gps_noise**2
        messages.append(
            (
                self.topics["fix"],
                NavSatFix(
                    header=Header(stamp=now, frame_id="gps", seq=self._seq),
                    latitude=lat,
                    longitude=lon,
                    altitude=alt,
                    position_covariance=(var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, 4 * var),
                    position_covariance_type=(
                        NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
                        if var > 0
                        else NavSatFix.COVARIANCE_TYPE_UNKNOWN
                    ),
                ),
            )
        )
        measured_yaw = (
            yaw + self._yaw_bias + (self.rng.normal(0.0, self.imu_noise) if self.imu_noise > 0 else 0.0)
        )
        var = self.imu_noise**2
        messages.append(
            (
                self.topics["imu"],
                Imu(
                    header=Header(stamp=now, frame_id="imu", seq=self._seq),
                    orientation=quaternion_from_yaw(measured_yaw),
                    orientation_covariance=(var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, var),
                ),
            )
        )
        self._pending.append(messages)
        while len(self._pending) > self._delay:  # what was measured _delay periods ago arrives now
            for topic, message in self._pending.popleft():
                self.bus.publish(topic, message)
        target = tuple(float(v) for v in self.base.target)
        if target != self._goal_sent:
            lat, lon, alt = self.datum.to_geodetic(target[0], target[1], 0.0)
            self.bus.publish(
                self.topics["goal"],
                NavSatFix(
                    header=Header(stamp=now, frame_id="map", seq=self._seq),
                    latitude=lat,
                    longitude=lon,
                    altitude=alt,
                ),
            )
            self._goal_sent = target  # type: ignore[assignment]


@dataclass(frozen=True, eq=False)
class ClosedLoopResult:
    """What :func:`run_closed_loop` returns.

    Attributes
    ----------
    outcome
        The env's outcome (``"goal"``, ``"collision"``, ``"timeout"``), or ``"none"`` if ``steps`` ran out.
    n_steps
        Env steps taken.
    timeline
        The node's :class:`TimelineEntry` per tick (figure R11).
    env_observations
        ``[n_steps + 1, 18]``: the env's own observation at each sensor publish (reset, then every step).
    poses
        ``[n_steps + 1, 3]``: x, y, yaw after reset and every step.
    actions
        ``[n_steps, 2]``: the normalised actions the bridge applied.
    errors
        The node's ``(stamp, reason, message)`` errors.
    graph
        The bus's node/topic graph (figure R13).
    """

    outcome: str
    n_steps: int
    timeline: tuple[TimelineEntry, ...]
    env_observations: np.ndarray
    poses: np.ndarray
    actions: np.ndarray
    errors: tuple[tuple[float, str, str], ...]
    graph: dict[str, dict[str, Any]]

    def timeline_records(self) -> list[dict[str, Any]]:
        """The timeline as plain dicts (without the observation/action vectors), for a DataFrame or CSV."""
        return [timeline_record(entry) for entry in self.timeline]


def run_closed_loop(
    env: Any,
    policy: Callable[[np.ndarray], np.ndarray],
    *,
    steps: int,
    seed: int | None = None,
    options: dict | None = None,
    gps_noise: float = 0.0,
    imu_noise: float = 0.0,
    n_scan_beams: int = 1081,
    scan_fov_deg: float = 270.0,
    scan_mode: str = "min",
    node_phase_s: float = 0.0,
    stale_after: float = 0.5,
    use_env_observation: bool = True,
    noise_seed: int | None = None,
    datum: GeoDatum = DEFAULT_DATUM,
    node_kwargs: dict[str, Any] | None = None,
    bridge_kwargs: dict[str, Any] | None = None,
) -> ClosedLoopResult:
    """One episode through bus, bridge and node: the book's "real" run (spec sec. 8.3, figure R11).

    The bridge (period ``control_dt``) and the node (rate ``1 / control_dt``, 5 Hz) share a bus. At
    ``t = 0`` the bridge publishes the first sensors; the node ticks at ``t = k dt + node_phase_s``
    (after the bridge when the phase is 0) and publishes ``/cmd_vel``; at ``t = (k + 1) dt`` the bridge
    applies it with ``env.step`` and publishes the new sensors. The loop ends at the env's first
    goal, collision or time-out (after the node's tick on that final state), or after ``steps`` steps.

    Parameters
    ----------
    env
        A ``MaplessNavEnv`` (its config gives v_max, omega_max, control_dt, max_range,
        collision_range and goal_radius).
    policy
        ``obs [1, 18] -> [1, 2]``, e.g. an ``OnnxPolicy``.
    steps
        Maximum env steps, >= 1.
    seed, options
        Passed to ``env.reset``.
    gps_noise, imu_noise, n_scan_beams, scan_fov_deg
        The bridge's sensors (see :class:`SimBridge`).
    scan_mode, stale_after
        The node's downsampling and watchdog (see :class:`PolicyNode`).
    node_phase_s
        Delay of the node's tick after the sensor publish, s, in [0, control_dt).
    use_env_observation
        Build the 18-vector with the env's ``observation_from`` when it has one (else the same formula,
        :func:`build_observation`).
    noise_seed
        Seed of the sensor noise (default: ``seed``).
    datum
        The env origin's geodetic position, shared by bridge and node.
    node_kwargs, bridge_kwargs
        Further :class:`PolicyNode` and :class:`SimBridge` arguments (e.g. ``expected_scan_beams``,
        ``range_noise_const``). The node's beams default to the env's ``beam_angles``.

    Raises
    ------
    ValueError
        If ``steps`` < 1 or ``node_phase_s`` is outside [0, control_dt).
    """
    if not (is_int(steps) and steps >= 1):
        raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
    dt = _config_value(env, "control_dt", 0.2)
    if not (0.0 <= node_phase_s < dt):
        raise ValueError(f"node_phase_s must be in [0, control_dt={dt}), got {node_phase_s!r}")
    bus = Bus(start_time=0.0)
    bridge = SimBridge(
        env,
        bus,
        gps_noise=gps_noise,
        imu_noise=imu_noise,
        n_scan_beams=n_scan_beams,
        scan_fov_deg=scan_fov_deg,
        seed=seed if noise_seed is None else noise_seed,
        datum=datum,
        **(bridge_kwargs or {}),
    )
    base = getattr(env, "unwrapped", env)
    observation_fn = getattr(base, "observation_from", None) if use_env_observation else None
    env_beams = getattr(base, "beam_angles", None)
    beams = (
        np.asarray(env_beams, dtype=np.float64) if isinstance(env_beams, np.ndarray) else LASER_BEAM_ANGLES
    )
    kwargs = dict(
        beam_angles=beams,
        v_max=bridge.v_max,
        omega_max=bridge.omega_max,
        rate_hz=1.0 / dt,
        stale_after=stale_after,
        scan_mode=scan_mode,
        max_range=bridge.max_range,
        collision_range=_config_value(env, "collision_range", COLLISION_RANGE),
        goal_radius=_config_value(env, "goal_radius", GOAL_RADIUS),
        datum=datum,
        observation_fn=observation_fn,
        first_tick=node_phase_s,
    )
    kwargs.update(node_kwargs or {})
    node = PolicyNode(bus, policy, **kwargs)  # subscribed before the first sensor messages go out
    bridge.reset(seed=seed, options=options)
    for _ in range(steps):
        bus.advance(dt)
        if bridge.done:
            bus.advance(node_phase_s)  # the node's tick on the final state (its stop command)
            break
    return ClosedLoopResult(
        outcome=bridge.outcome,
        n_steps=bridge.n_steps,
        timeline=tuple(node.timeline),
        env_observations=np.array(bridge.observations),
        poses=np.array(bridge.poses),
        actions=np.array(bridge.actions).reshape(-1, 2),
        errors=tuple(node.errors),
        graph=bus.graph(),
    )
