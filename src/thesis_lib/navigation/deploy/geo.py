"""GPS <-> local ENU coordinates by the equirectangular approximation (spec sec. 8.3 (2)), for the node's
target input: the thesis took the target from GPS + IMU (sec. 5.1).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

EARTH_RADIUS: float = 6_378_137.0
"""WGS-84 equatorial radius, m, the sphere of the equirectangular approximation."""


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
        for name in ("latitude", "longitude", "altitude", "radius"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise ValueError(f"GeoDatum.{name} must be a number, got {type(value).__name__} {value!r}")
        if not (math.isfinite(self.latitude) and -89.0 <= self.latitude <= 89.0):
            raise ValueError(
                f"GeoDatum.latitude must be a finite number in [-89, 89] deg, got {self.latitude!r}"
            )
        if not (math.isfinite(self.longitude) and -180.0 <= self.longitude <= 180.0):
            raise ValueError(
                f"GeoDatum.longitude must be a finite number in [-180, 180] deg, got {self.longitude!r}"
            )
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
        longitude = self.longitude + math.degrees(
            east / (self.radius * math.cos(math.radians(self.latitude)))
        )
        return latitude, (longitude + 180.0) % 360.0 - 180.0, self.altitude + up


DEFAULT_DATUM = GeoDatum(latitude=43.7167, longitude=10.4000)
"""An arbitrary datum near Pisa (the thesis's university); the robot's real site is unknown (spec A16)."""
