"""Earth in the equatorial plane: WGS84 constants or a sphere, gravity, rotation, geometry.

Frame: inertial, origin at the Earth's centre, z along the rotation axis (north), so the Earth
turns counter-clockwise in the (x, y) plane at ``omega``. The launch site is at (R + h0, 0) at
t = 0: local up is +x and local east is +y there. In the equatorial plane the WGS84 ellipsoid is
the circle of radius a, so altitude = |r| - a exactly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# WGS84 (NIMA TR8350.2, 3rd ed., Table 3.1 and 3.2; J2 = -sqrt(5) * C20bar, C20bar = -4.84166774985e-4)
WGS84_A_M = 6378137.0
WGS84_INV_F = 298.257223563
WGS84_GM_M3PS2 = 3.986004418e14
WGS84_OMEGA_RADPS = 7.292115e-5
WGS84_J2 = 1.08262982e-3
G0_MPS2 = 9.80665  # standard gravity (CGPM 1901)

GRAVITY_CODES = {"j2": 0, "point_mass": 1, "constant": 2}
GRAVITY_J2 = 0
GRAVITY_POINT_MASS = 1
GRAVITY_CONSTANT = 2


@njit(cache=True, inline="always", error_model="numpy")
def gravity_radial(r_m, model, gm, a_m, j2, g0):
    """Magnitude of the (radial, inward) gravitational acceleration at distance r_m.

    In the equatorial plane the J2 gravitation stays radial (model.md 2):
    g = GM/r^2 (1 + 1.5 J2 (a/r)^2)  (from U = GM/r [1 - J2 (a/r)^2 P2(sin phi)], phi = 0).
    """
    if model == GRAVITY_CONSTANT:
        return g0
    g = gm / (r_m * r_m)
    if model == GRAVITY_J2:
        ar = a_m / r_m
        g *= 1.0 + 1.5 * j2 * ar * ar
    return g


def gravity(r_m, model: str = "j2", gm: float = WGS84_GM_M3PS2, a_m: float = WGS84_A_M,
            j2: float = WGS84_J2, g0: float = G0_MPS2):
    """Vectorised gravity magnitude (m/s^2) at distance r_m from the centre, equatorial plane."""
    code = GRAVITY_CODES[model]
    r = np.asarray(r_m, dtype=float)
    out = np.vectorize(lambda x: gravity_radial(x, code, gm, a_m, j2, g0))(r)
    return out


def polar_angle(x, y):
    return np.arctan2(y, x)


def altitude(x, y, radius_m: float = WGS84_A_M):
    """Altitude above the equatorial circle of the ellipsoid (or the sphere)."""
    return np.hypot(x, y) - radius_m


def downrange(x, y, t, omega: float, radius_m: float = WGS84_A_M, direction: float = 1.0):
    """Arc length on the surface from the launch site, measured in the rotating Earth, positive
    in the launch direction (direction +1 east, -1 west)."""
    ang = np.arctan2(y, x) - omega * np.asarray(t)
    ang = (ang + np.pi) % (2 * np.pi) - np.pi
    return direction * radius_m * ang


def position(altitude_m, downrange_m, t, omega: float, radius_m: float = WGS84_A_M,
             direction: float = 1.0):
    """Inverse of (altitude, downrange): inertial (x, y) at time t."""
    ang = direction * np.asarray(downrange_m) / radius_m + omega * np.asarray(t)
    r = radius_m + np.asarray(altitude_m)
    return r * np.cos(ang), r * np.sin(ang)


def surface_velocity(x, y, omega: float):
    """Velocity of the rotating Earth (and still air) at (x, y): omega x r."""
    return -omega * np.asarray(y), omega * np.asarray(x)


def air_relative_velocity(x, y, vx, vy, omega: float, wind_east_mps=0.0):
    """v_rel = v - omega x r - wind (wind: east component, east = (-sin phi, cos phi))."""
    phi = np.arctan2(y, x)
    wx = -np.sin(phi) * wind_east_mps
    wy = np.cos(phi) * wind_east_mps
    sx, sy = surface_velocity(x, y, omega)
    return np.asarray(vx) - sx - wx, np.asarray(vy) - sy - wy


__all__ = [name for name in dir() if not name.startswith("_") and name not in ("math", "np", "njit")]
