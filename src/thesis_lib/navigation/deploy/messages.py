"""ROS-like messages for the deployed actor (thesis Ch. 1, sec. 5.3.2; spec sec. 8.2-8.3), and the scans'
conversion
to the 18-number observation of spec sec. 3.2.

- frozen dataclasses with the ROS field names (``sensor_msgs/LaserScan``, ``sensor_msgs/NavSatFix``,
  ``sensor_msgs/Imu``, ``geometry_msgs/PoseStamped`` and ``Twist``); a stamp is a float in seconds of
  the simulated clock;
- :func:`scan_to_beams`: any LaserScan (e.g. 1081 beams over 270 deg) to the 16 thesis beams, by the
  minimum over each 11.25 deg sector (or the nearest beam), no return -> max range (spec sec. 8.3 (1));
  :func:`depth_row_to_scan` turns one depth-image row into a LaserScan (``depthimage_to_laserscan``-like);
  :func:`build_observation` and :func:`target_polar` make the policy's input.

Topic names are generic ROS conventions, not from the thesis (spec sec. 8.3). Frames follow REP-103:
x forward, y left, angles counter-clockwise positive; the local frame is ENU with yaw measured from east.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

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

TOPICS: dict[str, str] = {
    "scan": "/scan",
    "fix": "/fix",
    "imu": "/imu/data",
    "goal": "/goal",
    "cmd_vel": "/cmd_vel",
}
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
    """The yaw (rad, in (-pi, pi]) of a quaternion, ZYX convention; it need not be normalised.

    Raises ``ValueError`` naming the field for anything but a :class:`Quaternion` of finite numbers.
    """
    if not isinstance(q, Quaternion):
        raise ValueError(f"orientation must be a Quaternion, got {type(q).__name__} {q!r}")
    for name in ("x", "y", "z", "w"):
        value = getattr(q, name)
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise ValueError(f"orientation.{name} must be a finite number, got {value!r}")
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z)


# --- scans --------------------------------------------------------------------------------------------


def _sector_width(angles: np.ndarray, sector_width: float | None) -> float:
    if sector_width is not None:
        if not (math.isfinite(sector_width) and sector_width > 0):
            raise ValueError(f"sector_width must be a finite number > 0 (rad), got {sector_width!r}")
        return float(sector_width)
    if len(angles) < 2:
        raise ValueError("sector_width must be given when angles holds a single beam")
    return float(np.median(np.diff(np.sort(angles))))


def scan_to_beams(
    scan: LaserScan,
    angles: Sequence[float] | np.ndarray = LASER_BEAM_ANGLES,
    *,
    mode: str = "min",
    max_range: float = MAX_RANGE,
    sector_width: float | None = None,
    allow_gaps: bool = True,
) -> np.ndarray:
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
        raise ValueError(
            f"angles must be a non-empty 1-D array of finite angles (rad), got shape {targets.shape}"
        )
    width = _sector_width(targets, sector_width)
    ranges = np.asarray(scan.ranges, dtype=np.float64)
    if ranges.ndim != 1 or len(ranges) == 0:
        raise ValueError(f"scan.ranges must be a non-empty 1-D array, got shape {list(ranges.shape)}")
    if not (
        math.isfinite(scan.angle_min) and math.isfinite(scan.angle_increment) and scan.angle_increment != 0
    ):
        raise ValueError(
            f"scan.angle_min and scan.angle_increment must be finite, the increment non-zero, "
            f"got {scan.angle_min!r} and {scan.angle_increment!r}"
        )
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
        raise ValueError(
            f"the scan ({math.degrees(theta.min()):.1f}..{math.degrees(theta.max()):.1f} deg) leaves "
            f"beam sectors {missing} empty; allow_gaps=True would read them as max range"
        )
    return out


def depth_row_to_scan(
    depth_row: Sequence[float] | np.ndarray,
    *,
    hfov_rad: float = math.pi / 2,
    range_min: float = 0.0,
    range_max: float = MAX_RANGE,
    stamp: float = 0.0,
    frame_id: str = "camera_depth_frame",
) -> LaserScan:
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
    rng = np.where(ok, depth * np.sqrt(1.0 + lateral**2), np.inf)
    lo, hi = float(theta.min()), float(theta.max())
    step = float(np.max(np.abs(np.diff(theta))))
    n_bins = int(math.floor((hi - lo) / step + 1e-9)) + 1
    increment = (hi - lo) / (n_bins - 1) if n_bins > 1 else hi - lo
    index = np.clip(np.rint((theta - lo) / increment).astype(int), 0, n_bins - 1)
    ranges = np.full(n_bins, np.inf)
    np.minimum.at(ranges, index, rng)
    return LaserScan(
        header=Header(stamp=stamp, frame_id=frame_id),
        angle_min=lo,
        angle_max=lo + increment * (n_bins - 1),
        angle_increment=increment,
        range_min=range_min,
        range_max=range_max,
        ranges=ranges,
    )


def build_observation(
    ranges_m: Sequence[float] | np.ndarray, d: float, heading: float, *, max_range: float = MAX_RANGE
) -> np.ndarray:
    """The 18-vector of spec sec. 3.2: ``[r_i / 5 clipped to [0, 1]] + [min(1 / max(d, 0.1), 10)] + [h /
    pi]``.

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
