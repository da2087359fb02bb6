"""The policy node (spec sec. 8.3 (3)-(4)): subscribes ``/scan``, ``/fix``, ``/imu/data`` and ``/goal``,
builds the 18-vector of spec sec. 3.2, runs the policy and publishes ``/cmd_vel`` at 5 Hz behind a
watchdog, and logs a timeline for figure R11. The thesis's own node, topic names and hardware are
missing from the source (spec sec. 8.2).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import numbers
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from thesis_lib.core.config import is_int
from thesis_lib.navigation.deploy.bus import Bus
from thesis_lib.navigation.deploy.geo import GeoDatum
from thesis_lib.navigation.deploy.messages import (
    COLLISION_RANGE,
    GOAL_RADIUS,
    LASER_BEAM_ANGLES,
    MAX_RANGE,
    SCAN_MODES,
    TOPICS,
    Imu,
    LaserScan,
    NavSatFix,
    NavSatStatus,
    PoseStamped,
    Quaternion,
    Twist,
    build_observation,
    scan_to_beams,
    target_polar,
    yaw_from_quaternion,
)

LOGGER = logging.getLogger(__name__)

MIN_USABLE_FRACTION: float = 0.9
"""A scan drives the robot only if at least this fraction of its readings is usable: a return within
``[range_min, range_max]``, or an explicit no-return (``+inf`` or above ``range_max``, REP 117). NaN and
other invalid readings count against it (REC: the book's choice; a working lidar loses a few percent,
a dead one reads NaN everywhere)."""
FRONT_HALF_ANGLE: float = math.radians(10.0)
"""The front sector, +-10 deg around the heading, in which every reading must be usable and none too
close (REC: the book's choice). Free space the node cannot see ahead is not free."""
MAX_FUTURE_STAMP: float = 0.1
"""Largest clock skew, s, by which a header stamp may lie in the node's future (REC: half a control
period)."""
FIX_JUMP_TOLERANCE: float = 5.0
"""Distance, m, that one fix may lie beyond what ``v_max`` allows since the last accepted fix (REC: seven
standard deviations of the difference of two fixes with the E3 stand-in's 0.5 m GPS noise). The first
fix has nothing to be checked against; a wrong first fix makes every later good one a jump, so the node
stops rather than drives."""

# --- the policy node ----------------------------------------------------------------------------------


STOP_REASONS: tuple[str, ...] = (
    "no_scan",
    "no_fix",
    "no_imu",
    "no_goal",  # a message has never arrived
    "stale_scan",
    "stale_fix",
    "stale_imu",  # watchdog: older than stale_after
    "bad_scan",
    "bad_fix",
    "bad_imu",
    "bad_goal",  # malformed message
    "obstacle",
    "goal_reached",  # safety stops (thesis sec. 5.2.3 rules)
    "policy_error",
    "internal_error",
)
"""Why the node published a zero Twist; ``None`` in the timeline means it drove."""
_NOT_ERRORS = ("obstacle", "goal_reached")


@dataclass(frozen=True)
class TimelineEntry:
    """One control tick of :class:`PolicyNode` (figure R11).

    Attributes
    ----------
    stamp
        Bus time of the tick (= the cmd_vel publish time), s.
    scan_stamp, fix_stamp
        Header stamps of the scan and fix used (NaN if none).
    scan_age_s
        ``stamp - scan_stamp``: sensor-to-command delay on the simulated clock.
    latency_ms
        Wall-clock time of the tick's computation (validation, downsampling, inference, publish).
    v, omega
        The published command, m/s and rad/s.
    stop_reason
        One of :data:`STOP_REASONS`, or ``None`` when the policy drove.
    observation, action
        The 18-vector and the raw policy output (``None`` when not computed).
    distance, heading
        Target polar coordinates of the tick (NaN when not computed).
    """

    stamp: float
    scan_stamp: float
    fix_stamp: float
    scan_age_s: float
    latency_ms: float
    v: float
    omega: float
    stop_reason: str | None
    observation: tuple[float, ...] | None = None
    action: tuple[float, ...] | None = None
    distance: float = math.nan
    heading: float = math.nan


class _Stop(Exception):
    """Internal: a tick ends in a stop command with this reason and message."""

    def __init__(self, reason: str, message: str) -> None:
        super().__init__(message)
        self.reason = reason
        self.message = message


class PolicyNode:
    """The deployed actor as a ROS-like node (spec sec. 8.3 (1)-(4)).

    Every ``1 / rate_hz`` s the node checks its inputs, builds the 18-vector of spec sec. 3.2 from the
    latest ``/scan`` (min-pooled to the 16 beams), ``/fix`` (to local ENU), ``/imu/data`` (yaw) and
    ``/goal``, runs ``policy`` and publishes ``Twist(v = a_0 v_max, omega = a_1 omega_max)`` on
    ``/cmd_vel``. It publishes a zero Twist instead, and logs why, when

    - a message has never arrived, or is malformed (NaN or out-of-range fix, no GPS fix, empty
      ranges or a length more than one beam off what the scan's angles imply, or other than
      ``expected_scan_beams``, a scan that does not cover the beam sectors, a degenerate quaternion),
      or the policy output is not two finite numbers;
    - a scan cannot be trusted: fewer than :data:`MIN_USABLE_FRACTION` of its readings usable (a dead
      lidar reads NaN), or a reading within :data:`FRONT_HALF_ANGLE` of the heading NaN, ``-inf`` or
      below ``range_min`` (REP 117); a header stamp lies more than :data:`MAX_FUTURE_STAMP` in the
      future; a fix lies farther from the last accepted one than ``v_max`` allows, plus
      :data:`FIX_JUMP_TOLERANCE`;
    - the watchdog fires: the scan, fix or IMU header stamp is older than ``stale_after`` (spec: scan
      or fix, 0.5 s; the IMU check is this mirror's addition);
    - the safety rules of training fire: min beam range < ``collision_range`` or target distance <
      ``goal_radius`` (thesis sec. 5.2.3; the obstacle wins when both hold, spec A13).

    No exception leaves a callback or a tick: errors become stop commands, logged with
    ``logging`` (the first tick of each new reason) and kept in :attr:`errors`. Every tick is one
    :class:`TimelineEntry` in :attr:`timeline`.

    Parameters
    ----------
    bus
        The bus to live on.
    policy
        ``obs float32[1, 18] -> actions [1, 2]`` (e.g. an
        :class:`~thesis_lib.navigation.deploy.onnx.OnnxPolicy`).
    v_max, omega_max
        Action scales, m/s and rad/s (spec A7: 1 and 1).
    rate_hz
        Control rate (spec A8: 5 Hz, the 0.2 s control period).
    stale_after
        Watchdog age limit, s (spec sec. 8.3: 0.5).
    beam_angles
        The 16 target beams, rad (default :data:`LASER_BEAM_ANGLES`; :data:`DEPTH_BEAM_ANGLES` for a depth
        scan).
    scan_mode
        ``"min"`` (REC) or ``"nearest"``, see :func:`scan_to_beams`.
    max_range, collision_range, goal_radius
        Thesis constants, m (5, 1, 1).
    datum
        Local ENU origin; ``None`` takes the first valid fix.
    observation_fn
        ``(ranges_m, d, heading) -> 18-vector``; default :func:`build_observation` (pass the env's
        ``observation_from`` to share its code).
    expected_scan_beams
        If set, a scan of any other length is malformed.
    first_tick
        Bus time of the first tick (default: one period from now).
    name, topics
        Node name (for the bus graph) and topic names (default :data:`TOPICS`).
    """

    def __init__(
        self,
        bus: Bus,
        policy: Callable[[np.ndarray], np.ndarray],
        *,
        v_max: float,
        omega_max: float,
        rate_hz: float = 5.0,
        stale_after: float = 0.5,
        beam_angles: Sequence[float] | np.ndarray = LASER_BEAM_ANGLES,
        scan_mode: str = "min",
        max_range: float = MAX_RANGE,
        collision_range: float = COLLISION_RANGE,
        goal_radius: float = GOAL_RADIUS,
        datum: GeoDatum | None = None,
        observation_fn: Callable[..., np.ndarray] | None = None,
        expected_scan_beams: int | None = None,
        first_tick: float | None = None,
        name: str = "policy_node",
        topics: dict[str, str] | None = None,
    ) -> None:
        for label, value in (
            ("v_max", v_max),
            ("omega_max", omega_max),
            ("rate_hz", rate_hz),
            ("stale_after", stale_after),
            ("max_range", max_range),
        ):
            if not (_is_real(value) and math.isfinite(value) and value > 0):
                raise ValueError(f"PolicyNode.{label} must be a finite number > 0, got {value!r}")
        for label, value in (("collision_range", collision_range), ("goal_radius", goal_radius)):
            if not (_is_real(value) and math.isfinite(value) and value >= 0):
                raise ValueError(f"PolicyNode.{label} must be a finite number >= 0, got {value!r}")
        if scan_mode not in SCAN_MODES:
            raise ValueError(f"PolicyNode.scan_mode must be one of {SCAN_MODES}, got {scan_mode!r}")
        angles = np.asarray(beam_angles, dtype=np.float64)
        if angles.shape != (16,) or not np.all(np.isfinite(angles)):
            raise ValueError(
                f"PolicyNode.beam_angles must be 16 finite angles (rad), got shape {angles.shape}"
            )
        if expected_scan_beams is not None and not (is_int(expected_scan_beams) and expected_scan_beams > 0):
            raise ValueError(
                f"PolicyNode.expected_scan_beams must be None or an integer > 0, got {expected_scan_beams!r}"
            )
        self.bus, self.policy, self.name = bus, policy, name
        self.v_max, self.omega_max = float(v_max), float(omega_max)
        self.period = 1.0 / float(rate_hz)
        self.stale_after = float(stale_after)
        self.beam_angles = angles
        self.scan_mode = scan_mode
        self.max_range = float(max_range)
        self.collision_range = float(collision_range)
        self.goal_radius = float(goal_radius)
        self.datum = datum
        self.observation_fn = observation_fn or (
            lambda r, d, h: build_observation(r, d, h, max_range=self.max_range)
        )
        self.expected_scan_beams = expected_scan_beams
        self.topics = {**TOPICS, **(topics or {})}
        self.timeline: list[TimelineEntry] = []
        self.errors: list[tuple[float, str, str]] = []
        self._latest: dict[str, Any] = {"scan": None, "fix": None, "imu": None, "goal": None}
        self._last_reason: str | None = "startup"
        self._last_fix: tuple[float, float, float] | None = None  # stamp, east, north of the last good fix
        for key, msg_type in (("scan", LaserScan), ("fix", NavSatFix), ("imu", Imu)):
            bus.subscribe(self.topics[key], msg_type, self._store(key), node=name)
        bus.subscribe(self.topics["goal"], (NavSatFix, PoseStamped), self._store("goal"), node=name)
        bus.advertise(self.topics["cmd_vel"], Twist, node=name)
        self.timer = bus.create_timer(self.period, self._tick, first_at=first_tick, node=name)

    # callbacks

    def _store(self, key: str) -> Callable[[Any], None]:
        # a callback only stores the message: validation happens in the tick, where errors become stops
        def callback(message: Any) -> None:
            self._latest[key] = message

        return callback

    def relocated(self) -> None:
        """The robot was moved by hand (a new episode): the next fix is not checked for a jump."""
        self._last_fix = None

    def set_goal(self, goal: NavSatFix | PoseStamped) -> None:
        """Set the goal directly (a ``PoseStamped`` is (east, north) about the datum)."""
        self._latest["goal"] = goal

    # the tick

    def _tick(self, now: float) -> None:
        start = time.perf_counter()
        scan, fix = self._latest["scan"], self._latest["fix"]
        scan_stamp = _stamp_of(scan)
        fix_stamp = _stamp_of(fix)
        observation = action = None
        distance = heading = math.nan
        reason: str | None = None
        v = omega = 0.0
        try:
            obs, distance, heading, min_range = self._observe(now)
            observation = tuple(float(x) for x in obs)
            if min_range < self.collision_range:
                raise _Stop("obstacle", f"min beam range {min_range:.3f} m < {self.collision_range} m")
            if distance < self.goal_radius:
                raise _Stop("goal_reached", f"target distance {distance:.3f} m < {self.goal_radius} m")
            try:
                raw = np.asarray(self.policy(np.asarray(obs, dtype=np.float32)[None, :]), dtype=np.float64)
            except Exception as exc:
                raise _Stop("policy_error", f"the policy raised {exc!r}") from exc
            flat = raw.reshape(-1)
            if flat.shape != (2,) or not np.all(np.isfinite(flat)):
                raise _Stop("policy_error", f"the policy must return 2 finite numbers, got {raw.tolist()!r}")
            action = (float(flat[0]), float(flat[1]))
            v = float(np.clip(flat[0], 0.0, 1.0)) * self.v_max
            omega = float(np.clip(flat[1], -1.0, 1.0)) * self.omega_max
        except _Stop as stop:
            reason, v, omega = stop.reason, 0.0, 0.0
            self._report(now, stop.reason, stop.message)
        except Exception as exc:  # nothing escapes a tick
            reason, v, omega = "internal_error", 0.0, 0.0
            self._report(now, "internal_error", f"{type(exc).__name__}: {exc}")
        if reason is None and self._last_reason is not None:
            LOGGER.info("%s t=%.3f: driving (was %s)", self.name, now, self._last_reason)
            self._last_reason = None
        try:
            self.bus.publish(self.topics["cmd_vel"], Twist.from_vw(v, omega))
        except Exception as exc:
            self._report(now, "internal_error", f"publishing cmd_vel: {exc!r}")
            reason = "internal_error"
        self.timeline.append(
            TimelineEntry(
                stamp=now,
                scan_stamp=scan_stamp,
                fix_stamp=fix_stamp,
                scan_age_s=now - scan_stamp,
                latency_ms=(time.perf_counter() - start) * 1e3,
                v=v,
                omega=omega,
                stop_reason=reason,
                observation=observation,
                action=action,
                distance=float(distance),
                heading=float(heading),
            )
        )

    def _observe(self, now: float) -> tuple[np.ndarray, float, float, float]:
        """Validate the latest messages and build the 18-vector; raises :class:`_Stop`."""
        for key in ("scan", "fix", "imu", "goal"):
            if self._latest[key] is None:
                raise _Stop(f"no_{key}", f"no {self.topics[key]} message received yet")
        scan, fix, imu, goal = (self._latest[k] for k in ("scan", "fix", "imu", "goal"))
        for key, message in (("scan", scan), ("fix", fix), ("imu", imu)):
            stamp = _stamp_of(message)
            if not math.isfinite(stamp):
                raise _Stop(
                    f"bad_{key}", f"{self.topics[key]} header.stamp is not a finite number: {stamp!r}"
                )
            if stamp - now > MAX_FUTURE_STAMP:
                raise _Stop(
                    f"bad_{key}",
                    f"{self.topics[key]} header.stamp is {stamp - now:.3f} s in the future "
                    f"(more than {MAX_FUTURE_STAMP} s of clock skew)",
                )
            if now - stamp > self.stale_after:
                raise _Stop(
                    f"stale_{key}",
                    f"{self.topics[key]} is {now - stamp:.3f} s old (> stale_after = {self.stale_after} s)",
                )
        ranges = self._beams(scan)
        east, north = self._enu_of_fix(fix, "fix")
        yaw = self._yaw(imu)
        goal_xy = self._goal_xy(goal)
        distance, heading = target_polar((east, north), yaw, goal_xy)
        obs = np.asarray(self.observation_fn(ranges, distance, heading), dtype=np.float32).reshape(-1)
        if obs.shape != (18,) or not np.all(np.isfinite(obs)):
            raise _Stop(
                "internal_error", f"observation_fn must return 18 finite numbers, got shape {obs.shape}"
            )
        return obs, distance, heading, float(np.min(ranges))

    def _beams(self, scan: Any) -> np.ndarray:
        if not isinstance(scan, LaserScan):
            raise _Stop(
                "bad_scan", f"{self.topics['scan']} must carry a LaserScan, got {type(scan).__name__}"
            )
        n = int(np.asarray(scan.ranges).size) if np.asarray(scan.ranges).ndim == 1 else -1
        if n <= 0:
            raise _Stop(
                "bad_scan",
                f"{self.topics['scan']} ranges must be a non-empty 1-D array, "
                f"got shape {list(np.asarray(scan.ranges).shape)}",
            )
        if (
            not all(_finite(x) for x in (scan.angle_min, scan.angle_max, scan.angle_increment))
            or scan.angle_increment == 0
        ):
            raise _Stop(
                "bad_scan",
                f"{self.topics['scan']} angle_min/angle_max/angle_increment must be finite "
                f"and the increment non-zero, got {scan.angle_min!r}, {scan.angle_max!r}, "
                f"{scan.angle_increment!r}",
            )
        expected = int(round((scan.angle_max - scan.angle_min) / scan.angle_increment)) + 1
        if abs(n - expected) > 1:  # drivers differ by one beam; anything else is a broken message
            raise _Stop(
                "bad_scan",
                f"{self.topics['scan']} has {n} ranges but its angles "
                f"({scan.angle_min:.4f}..{scan.angle_max:.4f} by {scan.angle_increment:.6f} rad) "
                f"imply {expected}",
            )
        if self.expected_scan_beams is not None and n != self.expected_scan_beams:
            raise _Stop(
                "bad_scan", f"{self.topics['scan']} has {n} ranges, expected {self.expected_scan_beams}"
            )
        scan = self._checked_readings(scan, n)
        try:
            return scan_to_beams(
                scan, self.beam_angles, mode=self.scan_mode, max_range=self.max_range, allow_gaps=False
            )
        except ValueError as exc:
            raise _Stop("bad_scan", f"{self.topics['scan']}: {exc}") from exc

    def _checked_readings(self, scan: LaserScan, n: int) -> LaserScan:
        """The scan, if its readings can be trusted (REP 117: -inf too close, +inf no return, NaN invalid).

        Raises a ``bad_scan`` stop when fewer than :data:`MIN_USABLE_FRACTION` of the readings are usable,
        or when a reading in the front sector is not usable or is too close. Elsewhere a too-close
        reading becomes ``range_min``: an obstacle at the nearest distance the sensor can measure, which
        the safety rule then stops for, instead of the free space that ``scan_to_beams`` would read.
        """
        topic = self.topics["scan"]
        try:
            ranges = np.asarray(scan.ranges, dtype=np.float64)
            low, high = float(scan.range_min), float(scan.range_max)
        except (TypeError, ValueError) as exc:
            raise _Stop("bad_scan", f"{topic} ranges and range limits must be numbers: {exc}") from exc
        low = low if math.isfinite(low) and low >= 0 else 0.0
        high = high if not math.isnan(high) else math.inf
        with np.errstate(invalid="ignore"):
            too_close = (ranges == -np.inf) | (np.isfinite(ranges) & (ranges < low))
            usable = ~np.isnan(ranges) & ~too_close
        if usable.mean() < MIN_USABLE_FRACTION:
            raise _Stop(
                "bad_scan",
                f"{topic}: only {int(usable.sum())} of {n} readings are usable "
                f"({int(np.isnan(ranges).sum())} NaN, {int(too_close.sum())} too close), "
                f"fewer than {MIN_USABLE_FRACTION:.0%}",
            )
        theta = scan.angle_min + np.arange(n) * scan.angle_increment
        front = np.abs((theta + math.pi) % (2.0 * math.pi) - math.pi) <= FRONT_HALF_ANGLE
        if np.any(front & (too_close | ~usable)):
            raise _Stop(
                "bad_scan",
                f"{topic}: {int(np.sum(front & ~usable))} reading(s) within "
                f"{math.degrees(FRONT_HALF_ANGLE):.0f} deg of the heading are NaN, -inf or below range_min",
            )
        if np.any(too_close):
            scan = dataclasses.replace(scan, ranges=np.where(too_close, low, ranges))
        return scan

    def _enu_of_fix(self, fix: Any, key: str) -> tuple[float, float]:
        topic = self.topics[key]
        if not isinstance(fix, NavSatFix):
            raise _Stop(f"bad_{key}", f"{topic} must carry a NavSatFix, got {type(fix).__name__}")
        lat, lon = fix.latitude, fix.longitude
        if not (_finite(lat) and _finite(lon) and -90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            raise _Stop(
                f"bad_{key}",
                f"{topic} latitude/longitude must be finite degrees in range, got {lat!r}, {lon!r}",
            )
        if not (isinstance(fix.status, NavSatStatus) and is_int(fix.status.status)):
            raise _Stop(f"bad_{key}", f"{topic} status must be a NavSatStatus with an integer status")
        if fix.status.status < NavSatStatus.STATUS_FIX:
            raise _Stop(f"bad_{key}", f"{topic} status is {fix.status.status} (no GPS fix)")
        if self.datum is None:
            self.datum = GeoDatum(
                latitude=lat, longitude=lon, altitude=fix.altitude if _finite(fix.altitude) else 0.0
            )
            LOGGER.info("%s: local ENU datum set to the first fix (%.7f, %.7f)", self.name, lat, lon)
        east, north, _ = self.datum.to_enu(lat, lon)
        if key == "fix":
            self._check_jump(fix, east, north)
        return east, north

    def _check_jump(self, fix: NavSatFix, east: float, north: float) -> None:
        """Refuse a fix farther from the last accepted one than the robot can drive (``bad_fix``)."""
        stamp = _stamp_of(fix)
        if self._last_fix is not None:
            last_stamp, last_east, last_north = self._last_fix
            jump = math.hypot(east - last_east, north - last_north)
            reach = self.v_max * max(stamp - last_stamp, 0.0) + FIX_JUMP_TOLERANCE
            if jump > reach:
                raise _Stop(
                    "bad_fix",
                    f"{self.topics['fix']} lies {jump:.1f} m from the last accepted fix, farther than the "
                    f"{reach:.1f} m the robot can drive in {stamp - last_stamp:.2f} s at v_max",
                )
        self._last_fix = (stamp, east, north)

    def _yaw(self, imu: Any) -> float:
        topic = self.topics["imu"]
        if not isinstance(imu, Imu):
            raise _Stop("bad_imu", f"{topic} must carry an Imu, got {type(imu).__name__}")
        q = imu.orientation
        if not isinstance(q, Quaternion):
            raise _Stop("bad_imu", f"{topic} orientation must be a Quaternion, got {type(q).__name__}")
        parts = (q.x, q.y, q.z, q.w)
        if not all(_finite(p) for p in parts) or math.sqrt(sum(p * p for p in parts)) < 1e-6:
            raise _Stop("bad_imu", f"{topic} orientation must be a finite non-zero quaternion, got {parts!r}")
        return yaw_from_quaternion(q)

    def _goal_xy(self, goal: Any) -> tuple[float, float]:
        if isinstance(goal, PoseStamped):
            x, y = goal.pose.position.x, goal.pose.position.y
            if not (_finite(x) and _finite(y)):
                raise _Stop("bad_goal", f"{self.topics['goal']} position must be finite, got {x!r}, {y!r}")
            return float(x), float(y)
        if isinstance(goal, NavSatFix):
            return self._enu_of_fix(goal, "goal")
        raise _Stop(
            "bad_goal", f"{self.topics['goal']} must be a NavSatFix or PoseStamped, got {type(goal).__name__}"
        )

    # logging

    def _report(self, now: float, reason: str, message: str) -> None:
        if reason not in _NOT_ERRORS:
            self.errors.append((now, reason, message))
        if reason != self._last_reason:
            level = logging.INFO if reason in _NOT_ERRORS else logging.ERROR
            LOGGER.log(level, "%s t=%.3f: stop (%s): %s", self.name, now, reason, message)
            self._last_reason = reason

    def timeline_records(self) -> list[dict[str, Any]]:
        """The timeline as plain dicts (without the observation/action vectors), for a DataFrame or CSV."""
        return [timeline_record(entry) for entry in self.timeline]


_RECORD_KEYS = (
    "stamp",
    "scan_stamp",
    "fix_stamp",
    "scan_age_s",
    "latency_ms",
    "v",
    "omega",
    "stop_reason",
    "distance",
    "heading",
)


def timeline_record(entry: TimelineEntry) -> dict[str, Any]:
    """One timeline entry as a plain dict, without the observation and action vectors."""
    return {key: getattr(entry, key) for key in _RECORD_KEYS}


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _finite(value: Any) -> bool:
    """A finite real number: a string, a bool or None is not one, even when ``float()`` would take it."""
    return _is_real(value) and math.isfinite(value)


def _stamp_of(message: Any) -> float:
    try:
        return float(message.header.stamp)
    except (AttributeError, TypeError, ValueError):
        return math.nan
