"""A ROS-like deployment of the actor without ROS (thesis Ch. 1 and sec. 5.3.2; spec sec. 8.2-8.3, claim C12).

The thesis drove its tracked UGV through ROS, with the target from GPS + IMU (sec. 5.1); its node,
topic names and hardware are missing from the source (spec sec. 8.2). This module mirrors that
deployment in one process, so the "real" run of the book goes through the code path a robot would use:

- **messages**: frozen dataclasses with the ROS field names (``sensor_msgs/LaserScan``,
  ``sensor_msgs/NavSatFix``, ``sensor_msgs/Imu``, ``geometry_msgs/PoseStamped`` and ``Twist``); a
  stamp is a float in seconds of the simulated clock;
- :class:`Bus`: synchronous in-process publish/subscribe with a simulated clock and timers;
- :func:`scan_to_beams`: any LaserScan (e.g. 1081 beams over 270 deg) to the 16 thesis beams, by the
  minimum over each 11.25 deg sector (or the nearest beam), no return -> max range (spec sec. 8.3 (1));
  :func:`depth_row_to_scan` turns one depth-image row into a LaserScan (``depthimage_to_laserscan``-like);
- :class:`GeoDatum`: GPS <-> local ENU by the equirectangular approximation (spec sec. 8.3 (2));
- :class:`PolicyNode`: subscribes ``/scan``, ``/fix``, ``/imu/data`` and ``/goal``, builds the 18-vector
  of spec sec. 3.2, runs the policy and publishes ``/cmd_vel`` at 5 Hz, behind a watchdog (spec sec. 8.3
  (3)-(4)), and logs a timeline for figure R11;
- :class:`SimBridge` and :func:`run_closed_loop`: the 2-D simulator's sensors as messages and
  ``/cmd_vel`` back into ``env.step``, closing the loop.

Topic names are generic ROS conventions, not from the thesis (spec sec. 8.3). Frames follow REP-103:
x forward, y left, angles counter-clockwise positive; the local frame is ENU with yaw measured from east.
"""

from __future__ import annotations

import itertools
import logging
import math
import numbers
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

LOGGER = logging.getLogger(__name__)

MAX_RANGE: float = 5.0
"""Laser max range, m (thesis sec. 5.2.1: "maximum value of 5m")."""
COLLISION_RANGE: float = 1.0
"""Safety-stop distance, m: the training collision rule (thesis sec. 5.2.3)."""
GOAL_RADIUS: float = 1.0
"""Goal-reached distance, m (thesis sec. 5.2.3)."""
MIN_DISTANCE: float = 0.1
"""Floor of d in the 1/d feature, m (spec sec. 3.2, REC)."""
MAX_INV_DISTANCE: float = 10.0
"""Cap of the 1/d feature (spec sec. 3.2, REC)."""

LASER_BEAM_ANGLES: np.ndarray = np.deg2rad(-90.0 + 11.25 * (np.arange(16) + 0.5))
"""The 16 laser beams, centred sectors of 11.25 deg over -90..90 deg, index 0 rightmost (spec A1, REC)."""
DEPTH_BEAM_ANGLES: np.ndarray = np.deg2rad(-45.0 + 5.625 * (np.arange(16) + 0.5))
"""The 16 depth-camera beams, centred sectors of 5.625 deg over -45..45 deg (spec A1, REC)."""

SCAN_MODES: tuple[str, ...] = ("min", "nearest")
EARTH_RADIUS: float = 6_378_137.0
"""WGS-84 equatorial radius, m, the sphere of the equirectangular approximation."""

TOPICS: dict[str, str] = {"scan": "/scan", "fix": "/fix", "imu": "/imu/data", "goal": "/goal",
                          "cmd_vel": "/cmd_vel"}
"""Generic ROS topic names (spec sec. 8.3; not from the thesis)."""


# --- messages -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Header:
    """``std_msgs/Header``; ``stamp`` in seconds of the bus clock."""

    stamp: float = 0.0
    frame_id: str = ""
    seq: int = 0


@dataclass(frozen=True)
class Vector3:
    """``geometry_msgs/Vector3``."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass(frozen=True)
class Point:
    """``geometry_msgs/Point``."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass(frozen=True)
class Quaternion:
    """``geometry_msgs/Quaternion`` (identity by default)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    w: float = 1.0


@dataclass(frozen=True)
class Pose:
    """``geometry_msgs/Pose``."""

    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass(frozen=True)
class PoseStamped:
    """``geometry_msgs/PoseStamped``; as a goal, ``pose.position`` is (east, north) of the node's datum."""

    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@dataclass(frozen=True)
class Twist:
    """``geometry_msgs/Twist``: the node uses ``linear.x`` (m/s) and ``angular.z`` (rad/s)."""

    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)

    @classmethod
    def from_vw(cls, v: float, omega: float) -> Twist:
        """A planar command: forward speed ``v`` and yaw rate ``omega``."""
        return cls(linear=Vector3(x=float(v)), angular=Vector3(z=float(omega)))


@dataclass(frozen=True)
class NavSatStatus:
    """``sensor_msgs/NavSatStatus``."""

    STATUS_NO_FIX = -1
    STATUS_FIX = 0
    STATUS_SBAS_FIX = 1
    STATUS_GBAS_FIX = 2
    SERVICE_GPS = 1

    status: int = 0
    service: int = 1


@dataclass(frozen=True)
class NavSatFix:
    """``sensor_msgs/NavSatFix``: WGS-84 degrees and metres."""

    COVARIANCE_TYPE_UNKNOWN = 0
    COVARIANCE_TYPE_DIAGONAL_KNOWN = 2

    header: Header = field(default_factory=Header)
    status: NavSatStatus = field(default_factory=NavSatStatus)
    latitude: float = 0.0
    longitude: float = 0.0
    altitude: float = 0.0
    position_covariance: tuple[float, ...] = (0.0,) * 9
    position_covariance_type: int = 0


@dataclass(frozen=True)
class Imu:
    """``sensor_msgs/Imu``: the node reads the yaw of ``orientation`` (ENU, from east, CCW)."""

    header: Header = field(default_factory=Header)
    orientation: Quaternion = field(default_factory=Quaternion)
    orientation_covariance: tuple[float, ...] = (0.0,) * 9
    angular_velocity: Vector3 = field(default_factory=Vector3)
    angular_velocity_covariance: tuple[float, ...] = (0.0,) * 9
    linear_acceleration: Vector3 = field(default_factory=Vector3)
    linear_acceleration_covariance: tuple[float, ...] = (0.0,) * 9


@dataclass(frozen=True, eq=False)
class LaserScan:
    """``sensor_msgs/LaserScan``: beam ``j`` is at ``angle_min + j * angle_increment`` (rad, CCW).

    ``ranges`` and ``intensities`` are stored as read-only float32 arrays (ROS ``float32[]``); values
    outside ``[range_min, range_max]``, inf and NaN mean "no valid return".
    """

    header: Header = field(default_factory=Header)
    angle_min: float = 0.0
    angle_max: float = 0.0
    angle_increment: float = 0.0
    time_increment: float = 0.0
    scan_time: float = 0.0
    range_min: float = 0.0
    range_max: float = MAX_RANGE
    ranges: Any = ()
    intensities: Any = ()

    def __post_init__(self) -> None:
        for name in ("ranges", "intensities"):
            array = np.array(getattr(self, name), dtype=np.float32)
            array.flags.writeable = False
            object.__setattr__(self, name, array)

    def angles(self) -> np.ndarray:
        """The beam angles ``angle_min + j * angle_increment``, rad."""
        return self.angle_min + np.arange(len(self.ranges)) * self.angle_increment


def quaternion_from_yaw(yaw: float) -> Quaternion:
    """The rotation by ``yaw`` (rad) about z."""
    return Quaternion(z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def yaw_from_quaternion(q: Quaternion) -> float:
    """The yaw (rad, in (-pi, pi]) of a quaternion, ZYX convention; it need not be normalised."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z)


# --- GPS <-> local ENU --------------------------------------------------------------------------------


@dataclass(frozen=True)
class GeoDatum:
    """Origin of the local ENU frame; equirectangular projection about it (spec sec. 8.3 (2)).

    ``east = R (lon - lon0) cos(lat0)``, ``north = R (lat - lat0)`` (angles in radians),
    ``up = alt - alt0``, with R the WGS-84 equatorial radius. Over the ~100 m of a run the error
    against the ellipsoid is far below GPS noise (metres); the inverse is exact.

    Parameters
    ----------
    latitude, longitude
        Datum, degrees; latitude strictly inside (-90, 90) (cos(lat0) must not vanish).
    altitude
        Datum altitude, m.
    radius
        Sphere radius, m.
    """

    latitude: float
    longitude: float
    altitude: float = 0.0
    radius: float = EARTH_RADIUS

    def __post_init__(self) -> None:
        if not (math.isfinite(self.latitude) and -89.0 <= self.latitude <= 89.0):
            raise ValueError(f"GeoDatum.latitude must be a finite number in [-89, 89] deg, got {self.latitude!r}")
        if not (math.isfinite(self.longitude) and -180.0 <= self.longitude <= 180.0):
            raise ValueError(f"GeoDatum.longitude must be a finite number in [-180, 180] deg, "
                             f"got {self.longitude!r}")
        if not math.isfinite(self.altitude):
            raise ValueError(f"GeoDatum.altitude must be a finite number, got {self.altitude!r}")
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"GeoDatum.radius must be a finite number > 0, got {self.radius!r}")

    def to_enu(self, latitude: float, longitude: float, altitude: float = 0.0) -> tuple[float, float, float]:
        """Geodetic (deg, deg, m) -> local (east, north, up) in m."""
        dlon = (longitude - self.longitude + 180.0) % 360.0 - 180.0
        east = self.radius * math.radians(dlon) * math.cos(math.radians(self.latitude))
        north = self.radius * math.radians(latitude - self.latitude)
        return east, north, altitude - self.altitude

    def to_geodetic(self, east: float, north: float, up: float = 0.0) -> tuple[float, float, float]:
        """Local (east, north, up) in m -> geodetic (deg, deg, m); the inverse of :meth:`to_enu`."""
        latitude = self.latitude + math.degrees(north / self.radius)
        longitude = self.longitude + math.degrees(east / (self.radius * math.cos(math.radians(self.latitude))))
        return latitude, (longitude + 180.0) % 360.0 - 180.0, self.altitude + up


DEFAULT_DATUM = GeoDatum(latitude=43.7167, longitude=10.4000)
"""An arbitrary datum near Pisa (the thesis's university); the robot's real site is unknown (spec A16)."""


# --- scans --------------------------------------------------------------------------------------------


def _sector_width(angles: np.ndarray, sector_width: float | None) -> float:
    if sector_width is not None:
        if not (math.isfinite(sector_width) and sector_width > 0):
            raise ValueError(f"sector_width must be a finite number > 0 (rad), got {sector_width!r}")
        return float(sector_width)
    if len(angles) < 2:
        raise ValueError("sector_width must be given when angles holds a single beam")
    return float(np.median(np.diff(np.sort(angles))))


def scan_to_beams(scan: LaserScan, angles: Sequence[float] | np.ndarray = LASER_BEAM_ANGLES, *,
                  mode: str = "min", max_range: float = MAX_RANGE, sector_width: float | None = None,
                  allow_gaps: bool = True) -> np.ndarray:
    """Reduce any LaserScan to one range per target beam (spec sec. 8.3 (1), thesis sec. 5.2.1).

    Each target beam ``angles[i]`` owns the sector ``[angles[i] - w/2, angles[i] + w/2]`` (w = the
    beam spacing, 11.25 deg for the laser); every scan beam belongs to the sector of the nearest target
    angle, if within w/2. Invalid readings (inf, NaN, outside ``[range_min, range_max]``: the ROS
    convention for "no return") count as ``max_range``, and every value is clipped to ``[0, max_range]``.

    Parameters
    ----------
    scan
        The scan, any beam count, angle range and increment sign (angles are compared modulo 2 pi, so a
        360 deg scan from 0 to 2 pi works).
    angles
        Target beam angles, rad, robot frame (default: the 16 centred laser beams of spec A1).
    mode
        ``"min"``: minimum over each sector (REC: conservative, an obstacle between two thesis beams
        is not missed); ``"nearest"``: the scan beam nearest the target angle.
    max_range
        The thesis max range, m (5).
    sector_width
        Sector width, rad; default the median spacing of ``angles``.
    allow_gaps
        What to do when a sector holds no scan beam (outside the scan's field of view): ``True`` gives
        ``max_range``, ``False`` raises ``ValueError`` (the node's choice: free space it cannot see is
        not free).

    Returns
    -------
    np.ndarray
        ``float64[len(angles)]`` ranges in metres.

    Raises
    ------
    ValueError
        For an unknown ``mode``, empty or non-1-D ``ranges``, non-finite or zero angle fields, or a gap
        with ``allow_gaps=False``.
    """
    if mode not in SCAN_MODES:
        raise ValueError(f"mode must be one of {SCAN_MODES}, got {mode!r}")
    if not (math.isfinite(max_range) and max_range > 0):
        raise ValueError(f"max_range must be a finite number > 0 (m), got {max_range!r}")
    targets = np.asarray(angles, dtype=np.float64)
    if targets.ndim != 1 or len(targets) == 0 or not np.all(np.isfinite(targets)):
        raise ValueError(f"angles must be a non-empty 1-D array of finite angles (rad), got shape {targets.shape}")
    width = _sector_width(targets, sector_width)
    ranges = np.asarray(scan.ranges, dtype=np.float64)
    if ranges.ndim != 1 or len(ranges) == 0:
        raise ValueError(f"scan.ranges must be a non-empty 1-D array, got shape {list(ranges.shape)}")
    if not (math.isfinite(scan.angle_min) and math.isfinite(scan.angle_increment) and scan.angle_increment != 0):
        raise ValueError(f"scan.angle_min and scan.angle_increment must be finite, the increment non-zero, "
                         f"got {scan.angle_min!r} and {scan.angle_increment!r}")
    theta = scan.angle_min + np.arange(len(ranges)) * scan.angle_increment
    low = scan.range_min if math.isfinite(scan.range_min) else 0.0
    high = scan.range_max if not math.isnan(scan.range_max) else np.inf
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(ranges) & (ranges >= low) & (ranges <= high)
    values = np.clip(np.where(valid, ranges, max_range), 0.0, max_range)

    tol = 1e-9
    delta = theta[None, :] - targets[:, None]  # [n_targets, n_scan], wrapped: a 0..2 pi scan works too
    offset = np.abs((delta + math.pi) % (2.0 * math.pi) - math.pi)
    out = np.full(len(targets), float(max_range))
    if mode == "min":
        owner = np.argmin(offset, axis=0)
        inside = offset[owner, np.arange(len(theta))] <= width / 2 + tol
        counts = np.bincount(owner[inside], minlength=len(targets))
        np.minimum.at(out, owner[inside], values[inside])
    else:
        nearest = np.argmin(offset, axis=1)
        counts = (offset[np.arange(len(targets)), nearest] <= width / 2 + tol).astype(int)
        out = np.where(counts > 0, values[nearest], float(max_range))
    if not allow_gaps and np.any(counts == 0):
        missing = np.flatnonzero(counts == 0).tolist()
        raise ValueError(f"the scan ({math.degrees(theta.min()):.1f}..{math.degrees(theta.max()):.1f} deg) leaves "
                         f"beam sectors {missing} empty; allow_gaps=True would read them as max range")
    return out


def depth_row_to_scan(depth_row: Sequence[float] | np.ndarray, *, hfov_rad: float = math.pi / 2,
                      range_min: float = 0.0, range_max: float = MAX_RANGE, stamp: float = 0.0,
                      frame_id: str = "camera_depth_frame") -> LaserScan:
    """One row of a pinhole depth image -> a LaserScan (``depthimage_to_laserscan``-like, spec sec. 8.3 (1)).

    Column ``u`` (0 = image left) of depth ``z`` is the ray at ``theta_u = atan((cx - u) / fx)`` (left
    positive) with range ``z sqrt(1 + ((u - cx) / fx)^2)``, where ``fx = (W / 2) / tan(hfov / 2)`` and
    ``cx = (W - 1) / 2``. The pixel rays are binned, minimum per bin, onto a uniform scan whose
    increment is the widest pixel spacing, so no bin is empty. Depth <= 0 or non-finite is "no data"
    (inf). The scan's origin is the camera (spec A15: +1 m forward of the vehicle centre).

    Parameters
    ----------
    depth_row
        Depths z in m, at least 2 columns.
    hfov_rad
        Horizontal field of view, rad, in (0, pi) (thesis: 90 deg).
    range_min, range_max, stamp, frame_id
        Copied into the LaserScan.

    Raises
    ------
    ValueError
        If the row is not 1-D with at least 2 columns or ``hfov_rad`` is not in (0, pi).
    """
    depth = np.asarray(depth_row, dtype=np.float64)
    if depth.ndim != 1 or len(depth) < 2:
        raise ValueError(f"depth_row must be 1-D with at least 2 columns, got shape {list(depth.shape)}")
    if not (0.0 < hfov_rad < math.pi):
        raise ValueError(f"hfov_rad must be in (0, pi), got {hfov_rad!r}")
    width = len(depth)
    fx = (width / 2.0) / math.tan(hfov_rad / 2.0)
    lateral = (np.arange(width) - (width - 1) / 2.0) / fx
    theta = np.arctan(-lateral)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(depth) & (depth > 0)
    rng = np.where(ok, depth * np.sqrt(1.0 + lateral ** 2), np.inf)
    lo, hi = float(theta.min()), float(theta.max())
    step = float(np.max(np.abs(np.diff(theta))))
    n_bins = int(math.floor((hi - lo) / step + 1e-9)) + 1
    increment = (hi - lo) / (n_bins - 1) if n_bins > 1 else hi - lo
    index = np.clip(np.rint((theta - lo) / increment).astype(int), 0, n_bins - 1)
    ranges = np.full(n_bins, np.inf)
    np.minimum.at(ranges, index, rng)
    return LaserScan(header=Header(stamp=stamp, frame_id=frame_id), angle_min=lo,
                     angle_max=lo + increment * (n_bins - 1), angle_increment=increment, range_min=range_min,
                     range_max=range_max, ranges=ranges)


def build_observation(ranges_m: Sequence[float] | np.ndarray, d: float, heading: float, *,
                      max_range: float = MAX_RANGE) -> np.ndarray:
    """The 18-vector of spec sec. 3.2: ``[r_i / 5 clipped to [0, 1]] + [min(1 / max(d, 0.1), 10)] + [h / pi]``.

    The same formula as the env's ``observation_from`` (a NaN range reads as no return, 1.0).
    """
    ranges = np.asarray(ranges_m, dtype=np.float64)
    scaled = np.clip(np.nan_to_num(ranges / max_range, nan=1.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    inv_d = min(1.0 / max(float(d), MIN_DISTANCE), MAX_INV_DISTANCE)
    return np.concatenate([scaled, [inv_d, float(heading) / math.pi]]).astype(np.float32)


def target_polar(position: tuple[float, float], yaw: float, goal: tuple[float, float]) -> tuple[float, float]:
    """Distance and heading of ``goal`` in the robot frame (thesis sec. 5.2.1): ``h = atan2(y_R, x_R)``."""
    dx, dy = goal[0] - position[0], goal[1] - position[1]
    c, s = math.cos(yaw), math.sin(yaw)
    return math.hypot(dx, dy), math.atan2(-s * dx + c * dy, c * dx + s * dy)


# --- the bus ------------------------------------------------------------------------------------------


@dataclass
class Timer:
    """A periodic bus timer; :meth:`cancel` stops it."""

    period: float
    callback: Callable[[float], None]
    first_at: float
    node: str
    order: int = 0
    count: int = 0
    cancelled: bool = False

    def next_deadline(self) -> float:
        """When the next call is due (multiplied, not accumulated, so it does not drift)."""
        return self.first_at + self.count * self.period

    def cancel(self) -> None:
        """Stop calling back."""
        self.cancelled = True

    def restart(self, first_at: float) -> None:
        """Call back again, first at ``first_at``; the timer keeps its place among simultaneous ones."""
        self.first_at, self.count, self.cancelled = float(first_at), 0, False


class Bus:
    """Synchronous in-process publish/subscribe with a simulated clock (spec sec. 8.3, "no ROS").

    ``publish`` calls every subscriber of the topic at once, in subscription order. Time moves only
    through :meth:`advance` / :meth:`advance_to`, which fire the due timers in deadline order (ties in
    creation order), with :meth:`now` set to each deadline while its callback runs. A topic takes one
    message type, fixed by its first ``advertise``/``subscribe``/``publish``.

    Parameters
    ----------
    start_time
        Initial clock, s.
    record
        Keep every published message in :attr:`history` as ``(stamp, topic, message)``.
    """

    def __init__(self, *, start_time: float = 0.0, record: bool = False) -> None:
        self._now = float(start_time)
        self._subscribers: dict[str, list[tuple[str, Callable[[Any], None]]]] = {}
        self._types: dict[str, tuple[type, ...]] = {}
        self._advertised: dict[str, set[type]] = {}
        self._latched: dict[str, Any] = {}
        self._publishers: dict[str, set[str]] = {}
        self._timers: list[Timer] = []
        self._order = itertools.count()
        self.record = record
        self.history: list[tuple[float, str, Any]] = []
        self.counts: dict[str, int] = {}

    def now(self) -> float:
        """The simulated clock, s."""
        return self._now

    def _check(self, topic: str, msg_type: type) -> None:
        accepted = self._types.get(topic)
        if accepted and not issubclass(msg_type, accepted):
            names = tuple(t.__name__ for t in accepted)
            raise TypeError(f"topic {topic!r} carries one of {names}, not {msg_type.__name__}")

    def advertise(self, topic: str, msg_type: type, *, node: str = "anonymous", latch: bool = False) -> None:
        """Declare that ``node`` publishes ``msg_type`` on ``topic`` (for :meth:`graph`).

        ``latch=True`` is ROS's latched topic: a new subscriber gets the last message at once.
        """
        self._check(topic, msg_type)
        if latch:
            self._latched.setdefault(topic, None)
        self._publishers.setdefault(topic, set()).add(node)
        self._advertised.setdefault(topic, set()).add(msg_type)

    def subscribe(self, topic: str, msg_type: type | tuple[type, ...], callback: Callable[[Any], None], *,
                  node: str = "anonymous") -> None:
        """Call ``callback(message)`` for every message published on ``topic``.

        ``msg_type`` (a type or a tuple of types) is what the subscriber accepts; the first subscriber
        fixes the topic's types, later ones must accept the same, and publishing anything else raises
        ``TypeError``.
        """
        types = msg_type if isinstance(msg_type, tuple) else (msg_type,)
        known = self._types.get(topic)
        if known is not None and set(known) != set(types):
            raise TypeError(f"topic {topic!r} carries {tuple(t.__name__ for t in known)}, a subscriber "
                            f"cannot ask for {tuple(t.__name__ for t in types)}")
        for advertised in self._advertised.get(topic, ()):
            if not issubclass(advertised, types):
                raise TypeError(f"topic {topic!r} is advertised with {advertised.__name__}, "
                                f"not one of {tuple(t.__name__ for t in types)}")
        self._types[topic] = types
        self._subscribers.setdefault(topic, []).append((node, callback))
        if self._latched.get(topic) is not None:
            callback(self._latched[topic])

    def publish(self, topic: str, message: Any) -> int:
        """Deliver ``message`` to the subscribers of ``topic`` now; returns how many got it."""
        self._check(topic, type(message))
        self.counts[topic] = self.counts.get(topic, 0) + 1
        if topic in self._latched:
            self._latched[topic] = message
        if self.record:
            self.history.append((self._now, topic, message))
        subscribers = list(self._subscribers.get(topic, ()))
        for _, callback in subscribers:
            callback(message)
        return len(subscribers)

    def create_timer(self, period: float, callback: Callable[[float], None], *, first_at: float | None = None,
                     node: str = "anonymous") -> Timer:
        """Call ``callback(now)`` every ``period`` s, first at ``first_at`` (default ``now + period``)."""
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be a finite number > 0 (s), got {period!r}")
        timer = Timer(period=float(period), callback=callback,
                      first_at=self._now + period if first_at is None else float(first_at), node=node,
                      order=next(self._order))
        self._timers.append(timer)
        return timer

    def advance_to(self, t: float) -> None:
        """Run the clock to ``t``, firing every timer due on the way (deadline <= t)."""
        if t < self._now - 1e-12:
            raise ValueError(f"t must not be before now={self._now}, got {t!r}")
        eps = 1e-9
        while True:
            due = [(tm.next_deadline(), tm.order, tm) for tm in self._timers
                   if not tm.cancelled and tm.next_deadline() <= t + eps]
            if not due:
                break
            earliest = min(item[0] for item in due)  # deadlines within eps are simultaneous: creation order
            deadline, _, timer = min((item for item in due if item[0] <= earliest + eps), key=lambda item: item[1])
            self._now = max(self._now, deadline)
            timer.count += 1
            timer.callback(self._now)
        self._now = max(self._now, float(t))

    def advance(self, dt: float) -> None:
        """Run the clock ``dt`` s forward (see :meth:`advance_to`)."""
        if not (math.isfinite(dt) and dt >= 0):
            raise ValueError(f"dt must be a finite number >= 0 (s), got {dt!r}")
        self.advance_to(self._now + dt)

    def graph(self) -> dict[str, dict[str, Any]]:
        """Topic -> message types, publishers and subscribers (the node/topic graph of figure R13)."""
        topics = set(self._types) | set(self._advertised)
        graph = {}
        for topic in sorted(topics):
            types = {t.__name__ for t in (*self._types.get(topic, ()), *self._advertised.get(topic, ()))}
            graph[topic] = {"types": sorted(types), "publishers": sorted(self._publishers.get(topic, ())),
                            "subscribers": [name for name, _ in self._subscribers.get(topic, ())]}
        return graph


# --- the policy node ----------------------------------------------------------------------------------


STOP_REASONS: tuple[str, ...] = (
    "no_scan", "no_fix", "no_imu", "no_goal",           # a message has never arrived
    "stale_scan", "stale_fix", "stale_imu",             # watchdog: older than stale_after
    "bad_scan", "bad_fix", "bad_imu", "bad_goal",       # malformed message
    "obstacle", "goal_reached",                         # safety stops (thesis sec. 5.2.3 rules)
    "policy_error", "internal_error",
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
        ``obs float32[1, 18] -> actions [1, 2]`` (e.g. an :class:`~thesis_lib.deploy.onnx_policy.OnnxPolicy`).
    v_max, omega_max
        Action scales, m/s and rad/s (spec A7: 1 and 1).
    rate_hz
        Control rate (spec A8: 5 Hz, the 0.2 s control period).
    stale_after
        Watchdog age limit, s (spec sec. 8.3: 0.5).
    beam_angles
        The 16 target beams, rad (default :data:`LASER_BEAM_ANGLES`; :data:`DEPTH_BEAM_ANGLES` for a depth scan).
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

    def __init__(self, bus: Bus, policy: Callable[[np.ndarray], np.ndarray], *, v_max: float, omega_max: float,
                 rate_hz: float = 5.0, stale_after: float = 0.5,
                 beam_angles: Sequence[float] | np.ndarray = LASER_BEAM_ANGLES, scan_mode: str = "min",
                 max_range: float = MAX_RANGE, collision_range: float = COLLISION_RANGE,
                 goal_radius: float = GOAL_RADIUS, datum: GeoDatum | None = None,
                 observation_fn: Callable[..., np.ndarray] | None = None, expected_scan_beams: int | None = None,
                 first_tick: float | None = None, name: str = "policy_node",
                 topics: dict[str, str] | None = None) -> None:
        for label, value in (("v_max", v_max), ("omega_max", omega_max), ("rate_hz", rate_hz),
                             ("stale_after", stale_after), ("max_range", max_range)):
            if not (_is_real(value) and math.isfinite(value) and value > 0):
                raise ValueError(f"PolicyNode.{label} must be a finite number > 0, got {value!r}")
        for label, value in (("collision_range", collision_range), ("goal_radius", goal_radius)):
            if not (_is_real(value) and math.isfinite(value) and value >= 0):
                raise ValueError(f"PolicyNode.{label} must be a finite number >= 0, got {value!r}")
        if scan_mode not in SCAN_MODES:
            raise ValueError(f"PolicyNode.scan_mode must be one of {SCAN_MODES}, got {scan_mode!r}")
        angles = np.asarray(beam_angles, dtype=np.float64)
        if angles.shape != (16,) or not np.all(np.isfinite(angles)):
            raise ValueError(f"PolicyNode.beam_angles must be 16 finite angles (rad), got shape {angles.shape}")
        if expected_scan_beams is not None and not (_is_int(expected_scan_beams) and expected_scan_beams > 0):
            raise ValueError(f"PolicyNode.expected_scan_beams must be None or an integer > 0, "
                             f"got {expected_scan_beams!r}")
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
        self.observation_fn = observation_fn or (lambda r, d, h: build_observation(r, d, h, max_range=self.max_range))
        self.expected_scan_beams = expected_scan_beams
        self.topics = {**TOPICS, **(topics or {})}
        self.timeline: list[TimelineEntry] = []
        self.errors: list[tuple[float, str, str]] = []
        self._latest: dict[str, Any] = {"scan": None, "fix": None, "imu": None, "goal": None}
        self._last_reason: str | None = "startup"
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
        self.timeline.append(TimelineEntry(
            stamp=now, scan_stamp=scan_stamp, fix_stamp=fix_stamp, scan_age_s=now - scan_stamp,
            latency_ms=(time.perf_counter() - start) * 1e3, v=v, omega=omega, stop_reason=reason,
            observation=observation, action=action, distance=float(distance), heading=float(heading)))

    def _observe(self, now: float) -> tuple[np.ndarray, float, float, float]:
        """Validate the latest messages and build the 18-vector; raises :class:`_Stop`."""
        for key in ("scan", "fix", "imu", "goal"):
            if self._latest[key] is None:
                raise _Stop(f"no_{key}", f"no {self.topics[key]} message received yet")
        scan, fix, imu, goal = (self._latest[k] for k in ("scan", "fix", "imu", "goal"))
        for key, message in (("scan", scan), ("fix", fix), ("imu", imu)):
            stamp = _stamp_of(message)
            if not math.isfinite(stamp):
                raise _Stop(f"bad_{key}", f"{self.topics[key]} header.stamp is not a finite number: {stamp!r}")
            if now - stamp > self.stale_after:
                raise _Stop(f"stale_{key}", f"{self.topics[key]} is {now - stamp:.3f} s old "
                                            f"(> stale_after = {self.stale_after} s)")
        ranges = self._beams(scan)
        east, north = self._enu_of_fix(fix, "fix")
        yaw = self._yaw(imu)
        goal_xy = self._goal_xy(goal)
        distance, heading = target_polar((east, north), yaw, goal_xy)
        obs = np.asarray(self.observation_fn(ranges, distance, heading), dtype=np.float32).reshape(-1)
        if obs.shape != (18,) or not np.all(np.isfinite(obs)):
            raise _Stop("internal_error", f"observation_fn must return 18 finite numbers, got shape {obs.shape}")
        return obs, distance, heading, float(np.min(ranges))

    def _beams(self, scan: Any) -> np.ndarray:
        if not isinstance(scan, LaserScan):
            raise _Stop("bad_scan", f"{self.topics['scan']} must carry a LaserScan, got {type(scan).__name__}")
        n = int(np.asarray(scan.ranges).size) if np.asarray(scan.ranges).ndim == 1 else -1
        if n <= 0:
            raise _Stop("bad_scan", f"{self.topics['scan']} ranges must be a non-empty 1-D array, "
                                    f"got shape {list(np.asarray(scan.ranges).shape)}")
        if not all(math.isfinite(x) for x in (scan.angle_min, scan.angle_max, scan.angle_increment)) \
                or scan.angle_increment == 0:
            raise _Stop("bad_scan", f"{self.topics['scan']} angle_min/angle_max/angle_increment must be finite "
                                    f"and the increment non-zero, got {scan.angle_min!r}, {scan.angle_max!r}, "
                                    f"{scan.angle_increment!r}")
        expected = int(round((scan.angle_max - scan.angle_min) / scan.angle_increment)) + 1
        if abs(n - expected) > 1:  # drivers differ by one beam; anything else is a broken message
            raise _Stop("bad_scan", f"{self.topics['scan']} has {n} ranges but its angles "
                                    f"({scan.angle_min:.4f}..{scan.angle_max:.4f} by {scan.angle_increment:.6f} rad) "
                                    f"imply {expected}")
        if self.expected_scan_beams is not None and n != self.expected_scan_beams:
            raise _Stop("bad_scan", f"{self.topics['scan']} has {n} ranges, expected {self.expected_scan_beams}")
        try:
            return scan_to_beams(scan, self.beam_angles, mode=self.scan_mode, max_range=self.max_range,
                                 allow_gaps=False)
        except ValueError as exc:
            raise _Stop("bad_scan", f"{self.topics['scan']}: {exc}") from exc

    def _enu_of_fix(self, fix: Any, key: str) -> tuple[float, float]:
        topic = self.topics[key]
        if not isinstance(fix, NavSatFix):
            raise _Stop(f"bad_{key}", f"{topic} must carry a NavSatFix, got {type(fix).__name__}")
        lat, lon = fix.latitude, fix.longitude
        if not (_finite(lat) and _finite(lon) and -90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            raise _Stop(f"bad_{key}", f"{topic} latitude/longitude must be finite degrees in range, "
                                      f"got {lat!r}, {lon!r}")
        if fix.status.status < NavSatStatus.STATUS_FIX:
            raise _Stop(f"bad_{key}", f"{topic} status is {fix.status.status} (no GPS fix)")
        if self.datum is None:
            self.datum = GeoDatum(latitude=lat, longitude=lon, altitude=fix.altitude if _finite(fix.altitude) else 0.0)
            LOGGER.info("%s: local ENU datum set to the first fix (%.7f, %.7f)", self.name, lat, lon)
        east, north, _ = self.datum.to_enu(lat, lon)
        return east, north

    def _yaw(self, imu: Any) -> float:
        topic = self.topics["imu"]
        if not isinstance(imu, Imu):
            raise _Stop("bad_imu", f"{topic} must carry an Imu, got {type(imu).__name__}")
        q = imu.orientation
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
        raise _Stop("bad_goal", f"{self.topics['goal']} must be a NavSatFix or PoseStamped, got {type(goal).__name__}")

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
        return [_record_of(entry) for entry in self.timeline]


_RECORD_KEYS = ("stamp", "scan_stamp", "fix_stamp", "scan_age_s", "latency_ms", "v", "omega", "stop_reason",
                "distance", "heading")


def _record_of(entry: TimelineEntry) -> dict[str, Any]:
    return {key: getattr(entry, key) for key in _RECORD_KEYS}


def _is_real(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_int(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _finite(value: Any) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def _stamp_of(message: Any) -> float:
    try:
        return float(message.header.stamp)
    except (AttributeError, TypeError, ValueError):
        return math.nan


# --- the simulator bridge and the closed loop ----------------------------------------------------------


def _env_config(env: Any) -> Any:
    base = getattr(env, "unwrapped", env)
    return getattr(base, "config", None)


def _config_value(env: Any, name: str, default: float) -> float:
    value = getattr(_env_config(env), name, None)
    return float(default if value is None else value)


class SimBridge:
    """The 2-D simulator's sensors as ROS-like messages, and ``/cmd_vel`` back into ``env.step`` (spec sec. 8.3).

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

    def __init__(self, env: Any, bus: Bus, *, gps_noise: float = 0.0, imu_noise: float = 0.0,
                 n_scan_beams: int = 1081, scan_fov_deg: float = 270.0, seed: int | None = None,
                 range_noise_const: float = 0.0, range_noise_prop: float = 0.0, range_dropout: float = 0.0,
                 datum: GeoDatum = DEFAULT_DATUM, v_max: float | None = None, omega_max: float | None = None,
                 period: float | None = None, no_return_as_inf: bool = True, name: str = "sim_bridge",
                 topics: dict[str, str] | None = None, gps_bias_walk: float = 0.0, imu_yaw_bias: float = 0.0,
                 latency: tuple[int, int] = (0, 0)) -> None:
        for label, value in (("gps_noise", gps_noise), ("imu_noise", imu_noise),
                             ("range_noise_const", range_noise_const), ("range_noise_prop", range_noise_prop),
                             ("gps_bias_walk", gps_bias_walk), ("imu_yaw_bias", imu_yaw_bias)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"SimBridge.{label} must be a finite number >= 0, got {value!r}")
        if not (len(latency) == 2 and all(_is_int(k) for k in latency) and 0 <= latency[0] <= latency[1]):
            raise ValueError(f"SimBridge.latency must be two integers 0 <= lo <= hi, got {latency!r}")
        self.gps_bias_walk, self.imu_yaw_bias = float(gps_bias_walk), float(imu_yaw_bias)
        self.latency = (int(latency[0]), int(latency[1]))
        self._gps_bias, self._yaw_bias, self._delay = np.zeros(2), 0.0, 0
        self._pending: deque[list[tuple[str, Any]]] = deque()
        if not (0.0 <= range_dropout <= 1.0):
            raise ValueError(f"SimBridge.range_dropout must be in [0, 1], got {range_dropout!r}")
        self.range_noise = (float(range_noise_const), float(range_noise_prop))
        self.range_dropout = float(range_dropout)
        if not (_is_int(n_scan_beams) and n_scan_beams >= 2):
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
        self._yaw_bias = float(self.rng.uniform(-self.imu_yaw_bias, self.imu_yaw_bias)) if self.imu_yaw_bias else 0.0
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
            self.outcome = outcome if outcome not in (None, "none") else ("timeout" if truncated else "terminated")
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
            ranges = np.where(hit, np.clip(ranges + sigma * self.rng.standard_normal(len(ranges)), 0.0,
                                           self.max_range), ranges)
        if self.range_dropout > 0:
            hit = hit & (self.rng.random(len(ranges)) >= self.range_dropout)
        ranges = np.where(hit, ranges, np.inf if self.no_return_as_inf else self.max_range)
        increment = float(self.scan_angles[1] - self.scan_angles[0])
        messages.append((self.topics["scan"], LaserScan(
            header=Header(stamp=now, frame_id="laser", seq=self._seq), angle_min=float(self.scan_angles[0]),
            angle_max=float(self.scan_angles[-1]), angle_increment=increment, time_increment=0.0,
            scan_time=self.period, range_min=0.0, range_max=self.max_range, ranges=ranges)))
        if self.gps_bias_walk > 0:
            self._gps_bias = self._gps_bias + self.rng.normal(0.0, self.gps_bias_walk, 2)
        east, north = x + self._gps_bias[0], y + self._gps_bias[1]
        if self.gps_noise > 0:
            east, north = east + self.rng.normal(0.0, self.gps_noise), north + self.rng.normal(0.0, self.gps_noise)
        lat, lon, alt = self.datum.to_geodetic(east, north, 0.0)
        var = self.gps_noise ** 2
        messages.append((self.topics["fix"], NavSatFix(
            header=Header(stamp=now, frame_id="gps", seq=self._seq), latitude=lat, longitude=lon, altitude=alt,
            position_covariance=(var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, 4 * var),
            position_covariance_type=(NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN if var > 0
                                      else NavSatFix.COVARIANCE_TYPE_UNKNOWN))))
        measured_yaw = yaw + self._yaw_bias + (self.rng.normal(0.0, self.imu_noise) if self.imu_noise > 0 else 0.0)
        var = self.imu_noise ** 2
        messages.append((self.topics["imu"], Imu(
            header=Header(stamp=now, frame_id="imu", seq=self._seq), orientation=quaternion_from_yaw(measured_yaw),
            orientation_covariance=(var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, var))))
        self._pending.append(messages)
        while len(self._pending) > self._delay:  # what was measured _delay periods ago arrives now
            for topic, message in self._pending.popleft():
                self.bus.publish(topic, message)
        target = tuple(float(v) for v in self.base.target)
        if target != self._goal_sent:
            lat, lon, alt = self.datum.to_geodetic(target[0], target[1], 0.0)
            self.bus.publish(self.topics["goal"], NavSatFix(
                header=Header(stamp=now, frame_id="map", seq=self._seq), latitude=lat, longitude=lon, altitude=alt))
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
        return [_record_of(entry) for entry in self.timeline]


def run_closed_loop(env: Any, policy: Callable[[np.ndarray], np.ndarray], *, steps: int, seed: int | None = None,
                    options: dict | None = None, gps_noise: float = 0.0, imu_noise: float = 0.0,
                    n_scan_beams: int = 1081, scan_fov_deg: float = 270.0, scan_mode: str = "min",
                    node_phase_s: float = 0.0, stale_after: float = 0.5, use_env_observation: bool = True,
                    noise_seed: int | None = None, datum: GeoDatum = DEFAULT_DATUM,
                    node_kwargs: dict[str, Any] | None = None,
                    bridge_kwargs: dict[str, Any] | None = None) -> ClosedLoopResult:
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
    if not (_is_int(steps) and steps >= 1):
        raise ValueError(f"steps must be an integer >= 1, got {steps!r}")
    dt = _config_value(env, "control_dt", 0.2)
    if not (0.0 <= node_phase_s < dt):
        raise ValueError(f"node_phase_s must be in [0, control_dt={dt}), got {node_phase_s!r}")
    bus = Bus(start_time=0.0)
    bridge = SimBridge(env, bus, gps_noise=gps_noise, imu_noise=imu_noise, n_scan_beams=n_scan_beams,
                       scan_fov_deg=scan_fov_deg, seed=seed if noise_seed is None else noise_seed, datum=datum,
                       **(bridge_kwargs or {}))
    base = getattr(env, "unwrapped", env)
    observation_fn = getattr(base, "observation_from", None) if use_env_observation else None
    env_beams = getattr(base, "beam_angles", None)
    beams = np.asarray(env_beams, dtype=np.float64) if isinstance(env_beams, np.ndarray) else LASER_BEAM_ANGLES
    kwargs = dict(beam_angles=beams, v_max=bridge.v_max, omega_max=bridge.omega_max, rate_hz=1.0 / dt,
                  stale_after=stale_after, scan_mode=scan_mode, max_range=bridge.max_range,
                  collision_range=_config_value(env, "collision_range", COLLISION_RANGE),
                  goal_radius=_config_value(env, "goal_radius", GOAL_RADIUS), datum=datum,
                  observation_fn=observation_fn, first_tick=node_phase_s)
    kwargs.update(node_kwargs or {})
    node = PolicyNode(bus, policy, **kwargs)  # subscribed before the first sensor messages go out
    bridge.reset(seed=seed, options=options)
    for _ in range(steps):
        bus.advance(dt)
        if bridge.done:
            bus.advance(node_phase_s)  # the node's tick on the final state (its stop command)
            break
    return ClosedLoopResult(outcome=bridge.outcome, n_steps=bridge.n_steps, timeline=tuple(node.timeline),
                            env_observations=np.array(bridge.observations), poses=np.array(bridge.poses),
                            actions=np.array(bridge.actions).reshape(-1, 2), errors=tuple(node.errors),
                            graph=bus.graph())
