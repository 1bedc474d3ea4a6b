"""The flight-path hold of ``flight_path_deg:<g>`` (docs/model.md, "Guidance"):
the angle of attack alpha* at which the flight-path angle gamma does not change, d(gamma)/dt = 0,
solved from the force balance of the right-hand side at (t, y).

gamma is the flight-path angle of the Earth-relative velocity u_E = v_I - omega x r above the
local horizontal (the history's ``flight_path_angle_air_deg``; equal to the air-relative one in
still air). The Earth-relative angle is the one a trajectory is specified in (a glide, a climb
angle over the ground) and it does not jump with a wind gust; its rate comes from the inertial
acceleration a(alpha) of the point mass alone, without the wind's rate:

    d(u_E)/dt = a - omega x v_I,      d(up)/dt = (v_I - (v_I . up) up) / r,
    N = u_E . up, H = |u_E - N up|,   d(gamma)/dt = (H N' - N H') / (H^2 + N^2),

with up the geocentric radial direction (the hold's gamma is measured from the geocentric
horizontal: it differs from the geodetic flight-path angle of the history by less than the
difference of the two latitudes, 0.19 deg at most, and not at all on the equator), and
a(alpha) = thrust, drag and lift of the axis alpha above v_A in the plane normal to the pitch
axis n (``axis_at``), recovery drag and gravity, from the same functions as ``dynamics.evaluate`` (the
centrifugal and Coriolis terms are in the kinematics above). alpha* is found by the Illinois
method (as ``events.illinois``) in [-max_alpha_deg, +max_alpha_deg]; where d(gamma)/dt has one
sign over the whole range (the hold needs more alpha than allowed, or nothing in the force
balance depends on alpha: vacuum without thrust) the axis flies at the limit that turns gamma
toward holding it, flagged (``X_GUIDE_SAT``, warning WARN_GUIDANCE_FPA).

A during-routine's extra force (``userfn.extra_force``) is not part of the solve: the hold is
exact for the engine's own forces only (docs/model.md).
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.aerodynamics import forces
from lhvts.core.attitude import axis, cross, unit
from lhvts.core.earth import gravity_vector
from lhvts.core.environment import (
    AIR_UP_X, AIR_UP_Y, AIR_UP_Z, AIR_VA, AIR_VA_X, AIR_VA_Y, AIR_VA_Z, air_state,
)
from lhvts.core.roots import illinois
from lhvts.core.layout import (
    I_GRAVITY, P_EARTH_A_M, P_EARTH_GM, P_EARTH_J2, P_EARTH_OMEGA, P_G0_MPS2, P_MAX_ALPHA_DEG, R_X,
    R_Y, R_Z, V_X, V_Y, V_Z,
)

RAD = math.pi / 180.0
SOLVE_TOL_RAD = 1e-13     # the bracket of alpha* is closed to this width (rad)
SOLVE_MAX_IT = 100


@jit.inline
def axis_at(alpha, air, n_x, n_y, n_z):
    """The attitude (b, n) with the axis alpha (rad, nose up positive) above v_A in the vertical
    plane of v_A (``air``: the environment, ``environment.air_state``): b = cos alpha e + sin
    alpha w, e = v_A/|v_A|, w the unit normal of e in that plane on the side of n x e (the top
    the pitch axis n gives: up for a vehicle flying upright); n = e x w, horizontal. For a flow
    within 1e-6 rad of the vertical, w is n x e (the pitch axis' plane). Bank angles turn the
    lift about v_A from this plane (``aerodynamics.flow_angles``)."""
    v_A = air[AIR_VA]
    e_x = air[AIR_VA_X] / v_A
    e_y = air[AIR_VA_Y] / v_A
    e_z = air[AIR_VA_Z] / v_A
    c_x, c_y, c_z = cross(n_x, n_y, n_z, e_x, e_y, e_z)
    u_x, u_y, u_z = air[AIR_UP_X], air[AIR_UP_Y], air[AIR_UP_Z]
    k = u_x * e_x + u_y * e_y + u_z * e_z
    v_x = u_x - k * e_x
    v_y = u_y - k * e_y
    v_z = u_z - k * e_z
    if v_x * v_x + v_y * v_y + v_z * v_z > 1e-12:
        if v_x * c_x + v_y * c_y + v_z * c_z < 0.0:       # flying inverted: the top is down
            v_x, v_y, v_z = -v_x, -v_y, -v_z
        w_x, w_y, w_z = unit(v_x, v_y, v_z)
    else:
        w_x, w_y, w_z = unit(c_x, c_y, c_z)
    c = math.cos(alpha)
    s = math.sin(alpha)
    b_x = c * e_x + s * w_x
    b_y = c * e_y + s * w_y
    b_z = c * e_z + s * w_z
    m_x, m_y, m_z = cross(e_x, e_y, e_z, w_x, w_y, w_z)    # normal to e and b, unit
    return b_x, b_y, b_z, m_x, m_y, m_z


@jit.kernel
def _nh(s, P):
    om = P[P_EARTH_OMEGA]
    r = math.sqrt(s[R_X] * s[R_X] + s[R_Y] * s[R_Y] + s[R_Z] * s[R_Z])
    up_x = s[R_X] / r
    up_y = s[R_Y] / r
    up_z = s[R_Z] / r
    u_x = s[V_X] + om * s[R_Y]
    u_y = s[V_Y] - om * s[R_X]
    u_z = s[V_Z]
    n = u_x * up_x + u_y * up_y + u_z * up_z
    h_x = u_x - n * up_x
    h_y = u_y - n * up_y
    h_z = u_z - n * up_z
    return r, up_x, up_y, up_z, u_x, u_y, u_z, n, h_x, h_y, h_z


@jit.kernel
def gamma(s, P):
    """The Earth-relative flight-path angle at state s (rad), from the geocentric horizontal."""
    r, up_x, up_y, up_z, u_x, u_y, u_z, n, h_x, h_y, h_z = _nh(s, P)
    return math.atan2(n, math.sqrt(h_x * h_x + h_y * h_y + h_z * h_z))


@jit.kernel
def gamma_rate(s, a_x, a_y, a_z, P):
    """d(gamma)/dt (rad/s) at state s with inertial acceleration a."""
    om = P[P_EARTH_OMEGA]
    r, up_x, up_y, up_z, u_x, u_y, u_z, n, h_x, h_y, h_z = _nh(s, P)
    vr = s[V_X] * up_x + s[V_Y] * up_y + s[V_Z] * up_z
    dup_x = (s[V_X] - vr * up_x) / r
    dup_y = (s[V_Y] - vr * up_y) / r
    dup_z = (s[V_Z] - vr * up_z) / r
    du_x = a_x + om * s[V_Y]
    du_y = a_y - om * s[V_X]
    du_z = a_z
    dn = du_x * up_x + du_y * up_y + du_z * up_z + u_x * dup_x + u_y * dup_y + u_z * dup_z
    hh = math.sqrt(h_x * h_x + h_y * h_y + h_z * h_z)
    u2 = hh * hh + n * n
    if u2 <= 0.0 or hh <= 0.0:
        return 0.0
    dh = ((du_x - dn * up_x - n * dup_x) * h_x + (du_y - dn * up_y - n * dup_y) * h_y
          + (du_z - dn * up_z - n * dup_z) * h_z) / hh
    return (hh * dn - n * dh) / u2


@jit.kernel
def rate_at(alpha, t, s, air, g_x, g_y, g_z, n_x, n_y, n_z, P, I, T, M):
    """d(gamma)/dt with the axis at alpha (rad, flight direction positive) above v_A."""
    b_x, b_y, b_z, m_x, m_y, m_z = axis_at(alpha, air, n_x, n_y, n_z)
    f = forces(t, s, air, b_x, b_y, b_z, m_x, m_y, m_z, P, I, T, M, s, False)
    return gamma_rate(s, f[5] + g_x, f[6] + g_y, f[7] + g_z, P)


@jit.kernel
def solve(t, s, P, I, T, M):
    """(alpha*, saturated): the alpha (rad, flight direction positive) in +-max_alpha_deg with
    d(gamma)/dt = 0 at (t, s), and 1.0 where no alpha in the range gives it (alpha* is then the
    limit with the d(gamma)/dt nearest 0 of the right sign), else 0.0."""
    air = air_state(s, P, I, T)
    g_x, g_y, g_z = gravity_vector(s[R_X], s[R_Y], s[R_Z], air[AIR_UP_X], air[AIR_UP_Y],
                                   air[AIR_UP_Z], I[I_GRAVITY], P[P_EARTH_GM], P[P_EARTH_A_M],
                                   P[P_EARTH_J2], P[P_G0_MPS2])
    _, _, _, n_x, n_y, n_z = axis(s)
    amax = P[P_MAX_ALPHA_DEG] * RAD
    f_lo = rate_at(-amax, t, s, air, g_x, g_y, g_z, n_x, n_y, n_z, P, I, T, M)
    f_hi = rate_at(amax, t, s, air, g_x, g_y, g_z, n_x, n_y, n_z, P, I, T, M)
    if f_lo == 0.0:
        return -amax, 0.0
    if f_hi == 0.0:
        return amax, 0.0
    if (f_lo > 0.0) == (f_hi > 0.0):            # one sign over the range: fly at a limit
        if f_lo < 0.0:                           # gamma falls everywhere: the least fall
            return (amax if f_hi >= f_lo else -amax), 1.0
        return (-amax if f_lo <= f_hi else amax), 1.0
    # the bracket oriented as events.illinois wants it: g(a_) < 0 <= g(b_)
    sg = 1.0 if f_hi > 0.0 else -1.0
    a_ = -amax
    b_ = amax
    ga = sg * f_lo
    gb = sg * f_hi
    side = 0
    c_ = b_
    for _ in range(SOLVE_MAX_IT):
        c_ = b_ - gb * (b_ - a_) / (gb - ga)
        if not (a_ < c_ < b_):
            c_ = 0.5 * (a_ + b_)
        gc = sg * rate_at(c_, t, s, air, g_x, g_y, g_z, n_x, n_y, n_z, P, I, T, M)
        if gc == 0.0:
            return c_, 0.0
        a_, b_, ga, gb, side = illinois(a_, b_, ga, gb, side, c_, gc)
        if b_ - a_ <= SOLVE_TOL_RAD:
            break
    return (a_ if -ga < gb else b_), 0.0
