"""The summary's stability figures (the ``stability`` block, docs/model.md "The summary"): the
static margin of the attached stack at rail exit and its minimum over the powered flight, the
first pitch-oscillation frequency at rail exit, and the largest total angle of attack after rail
exit.

The static margin (x_cp(Mach) - x_cg(t)) / d is a property of the stack's data (its x_cp_m
table, mass properties and the propellant left), not of the dynamic model, so it is formed in
every model wherever the attached stack has cn_alpha_per_rad, x_cp_m and mass properties (NaN
otherwise; the rigid model's own ``X_MARGIN_CAL`` is the same number). The total angle of
attack is the angle from v_A to the axis in any model.

Both running extrema count after rail exit (outside the ramp model) where q >= 100 Pa (the
sensible atmosphere, as the Mach maxima), the margin's only while a motor of the attached stack
burns (the burning flags are constant over an interval: burn ends and ignitions are
breakpoints), the total alpha's on the ascent only, before the first apogee (what follows a
stable ascent, a payload re-entering tail first in free flight, is not the rail exit's
disturbance dying out). Each is located on the integrator's own step like the other extrema
(``extrema``): the monitors MON_MARGIN_FALL (-d(margin)/dt) and MON_ALPHA_T_RATE
(d(alpha_t)/dt), forward differences along the flow, go from > 0 to <= 0 over a step holding a
local minimum of the margin or maximum of alpha_t, located by the event locator (to 1e-7 s)
when the extremum can beat the running one by more than MARGIN_TOL_CAL or ALPHA_TOL_RAD (a
bound from the ends' values and slopes: a total alpha that is flat at numerical noise, the
point mass's, is not located over and over); both ends of every step and the located q = 100 Pa
crossings are candidates too. The margin is located so only in the rigid model; the point-mass
models, on which it does not act, search it over the step with the Mach number interpolated
(``margin_between``: no right-hand-side calls, so stability data cost them nothing).
Without stability data nothing is formed (the block is null). A minimum margin below
MARGIN_MIN_CAL is a warning (WARN_MARGIN_LOW), a negative one WARN_MARGIN_NEGATIVE.
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.attitude import axis, cross, dot
from lhvts.core.environment import AIR_MACH, AIR_VA, AIR_VA_X, AIR_VA_Y, AIR_VA_Z
from lhvts.core.layout import (
    DYN_RAMP, DYN_RIGID, IS_CNA_TAB, IS_HAS_AERO, IS_HAS_MOTOR, IS_XCP_TAB, I_N_STAGES, MON_ALPHA_T_RATE,
    MON_MACH_RATE, MON_MARGIN_FALL, MS_BURNING, M_APOGEES, M_BOTTOM, M_DYN, PS_SREF_M2,
    WARN_MARGIN_LOW, WARN_MARGIN_NEGATIVE, X_ALT_M, X_MACH, X_Q_PA, X_TIME_S, X_VA_MPS, X_VA_X, X_VA_Y, X_VA_Z,
    Y_ATM_ALT, Y_ATM_T, Y_ATM_V, Y_PF_RAIL, Y_SMP_ALT, Y_SMP_T, Y_SMP_V, Y_SM_RAIL, Y_SM_RAIL_Q,
    Y_SM_START, Y_WARN, X_VR_MPS, stage_i, stage_m, stage_p,
)
from lhvts.core.rigidbody import reference_length, stack_inertia
from lhvts.core.tables import interp1

NAN = float("nan")
RAD = math.pi / 180.0
Q_MIN_PA = 100.0         # the extrema count where q is at least this (as the Mach maxima)
V_MIN_MPS = 1e-9         # below this air speed there is no flow direction
MARGIN_MIN_CAL = 1.0     # below one calibre a rocket's stability is marginal (a warning)
MARGIN_TOL_CAL = 1e-6    # a minimum inside a step is located if it can beat the running one
ALPHA_TOL_RAD = 1e-4 * RAD   # by this (so the summary's value is within it of the located one)
GOLDEN_STEPS = 30        # the point-mass margin's search: 0.618^30 = 5e-7 of the step


@jit.inline
def has_stability(I, M):
    """The attached stack has aerodynamics with cn_alpha_per_rad and x_cp_m."""
    ib = stage_i(int(M[M_BOTTOM]))
    return I[ib + IS_HAS_AERO] != 0 and I[ib + IS_CNA_TAB] >= 0 and I[ib + IS_XCP_TAB] >= 0


@jit.kernel
def margin_at(t, mach, P, I, T, M):
    """(static margin in calibres, x_cg, I_t) of the attached stack at t and Mach; NaN without
    stability data (a stage without mass properties gives NaN through its cg)."""
    if not has_stability(I, M):
        return NAN, NAN, NAN
    bottom = int(M[M_BOTTOM])
    x_cg, i_t, _ = stack_inertia(t, P, I, T, M)
    x_cp = interp1(T, I[stage_i(bottom) + IS_XCP_TAB], mach)
    return (x_cp - x_cg) / reference_length(P, bottom), x_cg, i_t


@jit.inline
def total_alpha(y, va_x, va_y, va_z, v_A):
    """The total angle of attack (rad, 0 to pi): from v_A to the axis; NaN at rest in the air."""
    if not (v_A > V_MIN_MPS):
        return NAN
    b_x, b_y, b_z, _, _, _ = axis(y)
    c_x, c_y, c_z = cross(va_x, va_y, va_z, b_x, b_y, b_z)
    return math.atan2(math.sqrt(c_x * c_x + c_y * c_y + c_z * c_z),
                      dot(va_x, va_y, va_z, b_x, b_y, b_z))


@jit.inline
def powered(I, M):
    """A motor of the attached stack burns in the current interval."""
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        if I[stage_i(k) + IS_HAS_MOTOR] != 0 and M[stage_m(k) + MS_BURNING] != 0.0:
            return True
    return False


@jit.inline
def counts(aux, M):
    """The extrema count here: after rail exit, where q >= Q_MIN_PA."""
    return int(M[M_DYN]) != DYN_RAMP and aux[X_Q_PA] >= Q_MIN_PA


@jit.kernel
def stability_rates(y, aux, scratch, air, eps, P, I, T, M, g):
    """The monitors MON_MARGIN_FALL and MON_ALPHA_T_RATE at y; scratch is the state eps along
    the flow and air its environment (``extrema.monitor_values``)."""
    g[MON_MARGIN_FALL] = NAN
    g[MON_ALPHA_T_RATE] = NAN
    if not (counts(aux, M) and has_stability(I, M)):
        return
    if powered(I, M):
        t = aux[X_TIME_S]
        m0 = margin_at(t, aux[X_MACH], P, I, T, M)[0]
        m1 = margin_at(t + eps, air[AIR_MACH], P, I, T, M)[0]
        g[MON_MARGIN_FALL] = -(m1 - m0) / eps
    if M[M_APOGEES] == 0.0:
        a0 = total_alpha(y, aux[X_VA_X], aux[X_VA_Y], aux[X_VA_Z], aux[X_VA_MPS])
        a1 = total_alpha(scratch, air[AIR_VA_X], air[AIR_VA_Y], air[AIR_VA_Z], air[AIR_VA])
        g[MON_ALPHA_T_RATE] = (a1 - a0) / eps


@jit.kernel
def point_values(t, y, aux, P, I, T, M):
    """(margin or NaN, total alpha or NaN) of a point of the trajectory where it counts: both
    after rail exit where q >= Q_MIN_PA, the margin while a motor burns, alpha on the ascent
    (before the first apogee)."""
    if not (counts(aux, M) and has_stability(I, M)):
        return NAN, NAN
    m = NAN
    if powered(I, M):
        m = margin_at(t, aux[X_MACH], P, I, T, M)[0]
    if M[M_APOGEES] != 0.0:
        return m, NAN
    return m, total_alpha(y, aux[X_VA_X], aux[X_VA_Y], aux[X_VA_Z], aux[X_VA_MPS])


@jit.kernel
def stability_candidate(t, margin, alpha_t, aux, S):
    """A point of the trajectory: the running min margin and max total alpha (NaN: skipped)."""
    if margin == margin and not (margin >= S[Y_SMP_V]):
        S[Y_SMP_V] = margin
        S[Y_SMP_T] = t
        S[Y_SMP_ALT] = aux[X_ALT_M]
    if alpha_t == alpha_t and not (alpha_t / RAD <= S[Y_ATM_V]):
        S[Y_ATM_V] = alpha_t / RAD
        S[Y_ATM_T] = t
        S[Y_ATM_ALT] = aux[X_ALT_M]


@jit.inline
def may_beat(kind, hs, v0, v1, mon, S):
    """Whether an extremum inside the step (monitor ``kind``, end values v0, v1) can beat the
    running one, by the bound (the better end) + hs max(|slope|) (twice a parabola's rise)."""
    r = hs * max(abs(mon[0, kind]), abs(mon[1, kind]))
    if not (r == r):
        return False
    if kind == MON_MARGIN_FALL:
        bound = min(v0, v1) - r
        return not (bound >= S[Y_SMP_V] - MARGIN_TOL_CAL)
    bound = max(v0, v1) + r
    return not (bound / RAD <= S[Y_ATM_V] + ALPHA_TOL_RAD / RAD)


@jit.inline
def stability_located(M):
    """The margin's minimum inside a step is located (RHS calls) only in the rigid model, where
    the margin turns the body; the point-mass models, which it does not act on, interpolate it
    (``margin_between``) and cost what they cost without stability data."""
    return int(M[M_DYN]) == DYN_RIGID


@jit.inline
def hermite(u, h, v0, v1, s0, s1):
    """The cubic Hermite interpolant over a step of length h at u in [0, 1] of the end values v0,
    v1 and their time rates s0, s1."""
    c = 3.0 * (v1 - v0) - h * (2.0 * s0 + s1)
    d = 2.0 * (v0 - v1) + h * (s0 + s1)
    return v0 + u * (h * s0 + u * (c + u * d))


@jit.kernel
def margin_between(t, hs, mon, aux, aux_end, P, I, T, M, S):
    """The point-mass models' margin minimum inside a step, without RHS calls: a golden-section
    search over the step of margin_at(t + u hs, Mach(u)), Mach(u) the cubic Hermite interpolant
    of the ends' Mach numbers and rates (MON_MACH_RATE; the x_cg of t is exact), to
    GOLDEN_STEPS; its altitude the Hermite interpolant of the ends' altitudes and up
    velocities. A candidate like the ends (the search finds the step's minimum where the margin
    is unimodal over the step, as between table kinks and burn breakpoints)."""
    ma0, ma1 = aux[X_MACH], aux_end[X_MACH]
    r0, r1 = mon[0, MON_MACH_RATE], mon[1, MON_MACH_RATE]
    g = 0.6180339887498949
    lo, hi = 0.0, 1.0
    u1, u2 = hi - g, lo + g
    f1 = margin_at(t + u1 * hs, hermite(u1, hs, ma0, ma1, r0, r1), P, I, T, M)[0]
    f2 = margin_at(t + u2 * hs, hermite(u2, hs, ma0, ma1, r0, r1), P, I, T, M)[0]
    for _ in range(GOLDEN_STEPS):
        if f1 <= f2:
            hi, u2, f2 = u2, u1, f1
            u1 = hi - g * (hi - lo)
            f1 = margin_at(t + u1 * hs, hermite(u1, hs, ma0, ma1, r0, r1), P, I, T, M)[0]
        else:
            lo, u1, f1 = u1, u2, f2
            u2 = lo + g * (hi - lo)
            f2 = margin_at(t + u2 * hs, hermite(u2, hs, ma0, ma1, r0, r1), P, I, T, M)[0]
    u, v = (u1, f1) if f1 <= f2 else (u2, f2)
    if v == v and not (v >= S[Y_SMP_V]):
        S[Y_SMP_V] = v
        S[Y_SMP_T] = t + u * hs
        S[Y_SMP_ALT] = hermite(u, hs, aux[X_ALT_M], aux_end[X_ALT_M], aux[X_VR_MPS],
                               aux_end[X_VR_MPS])


@jit.kernel
def stability_start(P, I, T, M, S):
    """At the start: the margin at Mach 0 (NaN: no stability data; the summary's reason)."""
    S[Y_SM_START] = margin_at(0.0, 0.0, P, I, T, M)[0]


@jit.kernel
def stability_rail_exit(t, aux, P, I, T, M, S):
    """At the located rail exit (or the start of a flight from an initial state): the static
    margin and the first pitch-oscillation frequency sqrt(CN_alpha q S (x_cp - x_cg) / I_t) /
    (2 pi) (NaN unless the margin and q are positive)."""
    margin, x_cg, i_t = margin_at(t, aux[X_MACH], P, I, T, M)
    S[Y_SM_RAIL] = margin
    S[Y_SM_RAIL_Q] = aux[X_Q_PA]
    if margin > 0.0 and aux[X_Q_PA] > 0.0:
        bottom = int(M[M_BOTTOM])
        cn = interp1(T, I[stage_i(bottom) + IS_CNA_TAB], aux[X_MACH])
        arm = margin * reference_length(P, bottom)
        k = cn * aux[X_Q_PA] * P[stage_p(bottom) + PS_SREF_M2] * arm / i_t
        if k > 0.0:
            S[Y_PF_RAIL] = math.sqrt(k) / (2.0 * math.pi)


@jit.kernel
def stability_finish(S):
    """The end of the flight: a minimum margin below MARGIN_MIN_CAL is a warning, a negative
    one another."""
    if S[Y_SMP_V] < 0.0:
        S[Y_WARN] = int(S[Y_WARN]) | WARN_MARGIN_NEGATIVE
    elif S[Y_SMP_V] < MARGIN_MIN_CAL:
        S[Y_WARN] = int(S[Y_WARN]) | WARN_MARGIN_LOW
