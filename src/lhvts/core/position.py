"""Where the vehicle is over the Earth: geodetic latitude and longitude, and the
downrange and crossrange on the launch azimuth's geodesic, for the history, the events and the
summary (not the right-hand side; docs/frames.md).

- downrange: the distance along the geodesic leaving the site at the launch azimuth to the foot
  of the perpendicular geodesic from the sub-vehicle point; crossrange: the length of that
  perpendicular, positive to the right of the azimuth (``geodesy.downrange_crossrange``, Vincenty,
  1 mm). The iteration starts from the spherical along-track distance of the unwrapped
  along-track angle (``earth.track_angle`` with the whole turns ``M_TURNS`` of the flight so far),
  so downrange keeps growing past half a circumference.
- on the equator at azimuth 90 or 270 (``equatorial``, the 2-D engine's flights) the geodesic is
  the equator: downrange is a times the unwrapped angle, crossrange the meridian arc to the point.
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.earth import track_angle, turns_now
from lhvts.core.geodesy import downrange_crossrange, geodesic_inverse, geodetic_frame
from lhvts.core.layout import (
    P_EARTH_A_M, P_EARTH_F, P_EARTH_OMEGA, P_START_AZ_DEG, P_START_LAT_DEG,
    P_START_LON_DEG, R_X, R_Y, R_Z,
)

RAD = math.pi / 180.0


@jit.kernel
def lat_lon(y, t, P):
    """Geodetic latitude and longitude (rad; longitude east positive in (-pi, pi]) of state y's
    position at time t."""
    ang = P[P_EARTH_OMEGA] * t
    c = math.cos(ang)
    s = math.sin(ang)
    x = c * y[R_X] + s * y[R_Y]
    yy = -s * y[R_X] + c * y[R_Y]
    h, sp, cp, so, co = geodetic_frame(x, yy, y[R_Z], P[P_EARTH_A_M], P[P_EARTH_F])
    lon = P[P_START_LON_DEG] * RAD + math.atan2(so, co)
    lon = (lon + math.pi) % (2.0 * math.pi) - math.pi
    if lon == -math.pi:
        lon = math.pi
    return math.atan2(sp, cp), lon


@jit.inline
def equatorial(P):
    """The launch azimuth's geodesic is the equator (site latitude 0, azimuth 90 or 270)."""
    return P[P_START_LAT_DEG] == 0.0 and (P[P_START_AZ_DEG] == 90.0 or P[P_START_AZ_DEG] == 270.0)


@jit.kernel
def range_of(y, t, P, I, M):
    """(downrange m, crossrange m) of state y at time t."""
    a = P[P_EARTH_A_M]
    f = P[P_EARTH_F]
    ang = track_angle(y[R_X], y[R_Y], y[R_Z], t, P, M)
    unwrapped = ang + 2.0 * math.pi * turns_now(ang, M)
    lat, lon = lat_lon(y, t, P)
    if equatorial(P):
        if lat == 0.0:
            return a * unwrapped, 0.0
        d = geodesic_inverse(0.0, lon, lat, lon, a, f)[0]        # the meridian arc
        east = math.sin(P[P_START_AZ_DEG] * RAD) > 0.0
        return a * unwrapped, -d if (lat > 0.0) == east else d
    lat0 = P[P_START_LAT_DEG] * RAD
    lon0 = P[P_START_LON_DEG] * RAD
    s, x, _ = downrange_crossrange(lat0, lon0, P[P_START_AZ_DEG] * RAD, lat, lon, a, f,
                                   a * (1.0 - f / 3.0) * unwrapped)
    return s, x
