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

from lhvts.core.layout import (
    I_START, M_LAST_ANGLE, M_TURNS, P_DIRECTION, P_EARTH_A_M, P_EARTH_OMEGA, P_GROUND_ALT_M,
    P_START_ALT_M, R_X, R_Y, START_RAIL, V_X, V_Y,
)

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

    In the equatorial plane the J2 gravitation stays radial (docs/model.md):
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


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def wrap_angle(a):
    """An angle in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def earth_relative_velocity(s, omega):
    """u_E = v_I - omega x r of state s (the rotation axis is z): (u_x, u_y)."""
    return s[V_X] + omega * s[R_Y], s[V_Y] - omega * s[R_X]


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def ground_altitude_m(P, I):
    """Where flights end: P_GROUND_ALT_M, or by default the launch site's altitude on a rail and
    sea level from an initial state."""
    g = P[P_GROUND_ALT_M]
    if g == g:
        return g
    return P[P_START_ALT_M] if I[I_START] == START_RAIL else 0.0


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def downrange_m(r_x, r_y, t, P, M):
    """Arc length on the surface from the launch site to the sub-vehicle point, measured in the
    rotating Earth, positive in the launch direction (the launch site is on +x at t = 0), and
    continuous: the whole turns so far (M_TURNS, from the angle at the last step) are added."""
    ang = wrap_angle(math.atan2(r_y, r_x) - P[P_EARTH_OMEGA] * t)
    turns = M[M_TURNS]
    if ang - M[M_LAST_ANGLE] > math.pi:
        turns -= 1.0
    elif ang - M[M_LAST_ANGLE] < -math.pi:
        turns += 1.0
    return P[P_DIRECTION] * P[P_EARTH_A_M] * (ang + 2.0 * math.pi * turns)


__all__ = ["WGS84_A_M", "WGS84_INV_F", "WGS84_GM_M3PS2", "WGS84_OMEGA_RADPS", "WGS84_J2", "G0_MPS2",
           "GRAVITY_CODES", "gravity_radial", "gravity", "wrap_angle", "downrange_m",
           "earth_relative_velocity"]
