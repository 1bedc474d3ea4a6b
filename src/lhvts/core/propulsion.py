"""Stage 2 of the right-hand side: propulsion and mass of the attached stack.

Thrust is a table vs time since ignition (packed with its cumulative impulse), zero before its
first and after its last point, or constant; it is corrected for the ambient pressure by
(p_ref - p) A_exit (p_ref = 0 for a vacuum table, the table's reference pressure otherwise).
The mass is exact, from the burned impulse (no mass state): propellant burns in proportion to
the table's impulse, or by m_dot = F / (Isp g0), or follows an explicit table of propellant
left. The burn ends at the table's last point or when the propellant is gone, whichever comes
first (``burn_time``). The thrust-table points and the burn end are breakpoints the integrator
lands on (``next_breakpoint``).
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.layout import (
    IS_HAS_MOTOR, IS_MASS_MODE, IS_PROP_TAB, IS_THRUST_TAB, I_N_STAGES, MASS_ISP, MASS_TABLE,
    MS_BURNING, MS_BURN_END_T, MS_IGNITION_T, M_BOTTOM, M_T_MID, PS_CASE_KG, PS_CONST_THRUST_N,
    PS_EXIT_AREA_M2, PS_INERT_KG, PS_ISP_G0_MPS2, PS_ISP_S, PS_PROP_KG, PS_REF_PRESSURE_PA,
    PS_TABLE_IMPULSE_NS, PS_THRUST_SCALE, stage_i, stage_m, stage_p,
)
from lhvts.core.tables import integral1c, interp1, next_breakpoint1, slope1

TIME_TOL = 1e-9          # two instants closer than this are the same instant (s)


@jit.inline
def constant_mass_flow(P, pb):
    """Mass flow of a constant-thrust motor (kg/s): m_dot = F scale / (Isp g0)."""
    return P[pb + PS_CONST_THRUST_N] * P[pb + PS_THRUST_SCALE] / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])


@jit.inline
def propellant_left(k, t, P, I, T, M):
    """Propellant mass of stage k at time t (kg)."""
    pb = stage_p(k)
    ib = stage_i(k)
    prop = P[pb + PS_PROP_KG]
    if I[ib + IS_HAS_MOTOR] == 0:
        return 0.0
    t_ign = M[stage_m(k) + MS_IGNITION_T]
    if not (t_ign == t_ign) or t < t_ign:          # NaN: not ignited
        return prop
    tau = t - t_ign
    mode = I[ib + IS_MASS_MODE]
    scale = P[pb + PS_THRUST_SCALE]
    if mode == MASS_TABLE:                         # explicit table of propellant left
        return max(interp1(T, I[ib + IS_PROP_TAB], tau), 0.0)
    off = I[ib + IS_THRUST_TAB]
    if off < 0:                                    # constant thrust: m_dot = F/(Isp g0)
        return max(prop - constant_mass_flow(P, pb) * tau, 0.0)
    impulse = integral1c(T, off, min(tau, T[off + int(T[off])]))   # no thrust after the table
    if mode == MASS_ISP:                           # m_dot = F/(Isp g0), F scaled
        burned = scale * impulse / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])
    else:                                          # in proportion to impulse: the table burns prop
        burned = prop * impulse / P[pb + PS_TABLE_IMPULSE_NS]
    return max(prop - burned, 0.0)


@jit.inline
def thrust_of(k, t, p_atm, P, I, T, M):
    """Thrust of stage k's motor at time t (N): F = F_table scale + (p_ref - p) A_exit; a table's
    thrust is zero on the intervals (by their mid time, as the burning flag) before its first
    point, and after its last point the motor has burned out (``burn_time``)."""
    ib = stage_i(k)
    mb = stage_m(k)
    if I[ib + IS_HAS_MOTOR] == 0 or M[mb + MS_BURNING] == 0.0:
        return 0.0
    pb = stage_p(k)
    tau = t - M[mb + MS_IGNITION_T]
    off = I[ib + IS_THRUST_TAB]
    if off < 0:
        f = P[pb + PS_CONST_THRUST_N]
    else:
        if M[M_T_MID] - M[mb + MS_IGNITION_T] < T[off + 1]:
            return 0.0       # an interval before the first point (after the last: burned out)
        f = interp1(T, off, tau)
    f *= P[pb + PS_THRUST_SCALE]
    f += (P[pb + PS_REF_PRESSURE_PA] - p_atm) * P[pb + PS_EXIT_AREA_M2]
    return max(f, 0.0)


@jit.inline
def mass_flow(k, t, P, I, T, M):
    """Propellant mass flow of stage k's motor at time t (kg/s, >= 0): the rate at which
    ``propellant_left`` falls (0 unless burning with propellant left; the tables' one-sided
    slope by the interval's mid time)."""
    ib = stage_i(k)
    mb = stage_m(k)
    if I[ib + IS_HAS_MOTOR] == 0 or M[mb + MS_BURNING] == 0.0:
        return 0.0
    if propellant_left(k, t, P, I, T, M) <= 0.0:
        return 0.0
    pb = stage_p(k)
    t_ign = M[mb + MS_IGNITION_T]
    mode = I[ib + IS_MASS_MODE]
    if mode == MASS_TABLE:
        return max(-slope1(T, I[ib + IS_PROP_TAB], M[M_T_MID] - t_ign), 0.0)
    off = I[ib + IS_THRUST_TAB]
    if off < 0:
        return constant_mass_flow(P, pb)
    if M[M_T_MID] - t_ign < T[off + 1]:
        return 0.0                         # an interval before the table's first point
    f = interp1(T, off, t - t_ign)
    if mode == MASS_ISP:
        return P[pb + PS_THRUST_SCALE] * f / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])
    return P[pb + PS_PROP_KG] * f / P[pb + PS_TABLE_IMPULSE_NS]


@jit.inline
def stack_mass_thrust(t, p_atm, P, I, T, M):
    """(mass_kg, thrust_N, any motor burning) of the attached stack."""
    mass = 0.0
    thrust = 0.0
    burning = False
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        pb = stage_p(k)
        mass += P[pb + PS_INERT_KG] + P[pb + PS_CASE_KG] + propellant_left(k, t, P, I, T, M)
        if M[stage_m(k) + MS_BURNING] != 0.0:
            burning = True
            thrust += thrust_of(k, t, p_atm, P, I, T, M)
    return mass, thrust, burning


@jit.kernel
def _impulse_time(T, off, impulse):
    """Time (on the table's axis) at which the packed cumulative-impulse table ``off`` has
    delivered ``impulse`` (N s), inf if not before its last point: the segment by a search on
    the stored cumulative impulse, then the root of the trapezoid's quadratic on it."""
    n = int(T[off])
    xs = off + 1
    ys = xs + n
    cs = ys + n
    if impulse <= 0.0:
        return T[xs]
    if T[cs + n - 1] <= impulse:                   # not before the table's end
        return math.inf
    lo = 0
    hi = n - 1                                     # cum[lo] < impulse <= cum[hi]
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if T[cs + mid] < impulse:
            lo = mid
        else:
            hi = mid
    xa = T[xs + lo]
    h = T[xs + lo + 1] - xa
    ya = T[ys + lo]
    s = (T[ys + lo + 1] - ya) / h
    r = impulse - T[cs + lo]                       # ya d + s d^2 / 2 = r on the segment
    q = ya + math.sqrt(max(ya * ya + 2.0 * s * r, 0.0))
    d = 2.0 * r / q if q > 0.0 else 0.0
    return xa + min(max(d, 0.0), h)


@jit.kernel
def _empty_time(T, off):
    """First time at which the packed 1-D propellant-left table ``off`` reaches 0 (inf if never;
    linear between points, held before the first)."""
    n = int(T[off])
    xs = off + 1
    ys = xs + n
    if T[ys] <= 0.0:
        return 0.0
    for i in range(n - 1):
        yb = T[ys + i + 1]
        if yb <= 0.0:
            ya = T[ys + i]
            return T[xs + i] + (T[xs + i + 1] - T[xs + i]) * ya / (ya - yb)
    return math.inf


@jit.kernel
def burn_time(k, P, I, T):
    """Burn duration of stage k's motor (s): the thrust table's last point, or the instant the
    propellant is gone if that comes first (m_dot = F scale / (Isp g0), or an explicit table of
    propellant left); a constant thrust burns the propellant over its mass flow."""
    ib = stage_i(k)
    pb = stage_p(k)
    off = I[ib + IS_THRUST_TAB]
    if off < 0:
        return P[pb + PS_PROP_KG] / constant_mass_flow(P, pb)
    n = int(T[off])
    t_end = T[off + n]           # last time breakpoint of the thrust table
    mode = I[ib + IS_MASS_MODE]
    if mode == MASS_ISP:         # exhausted when scale * impulse / (Isp g0) = propellant
        need = P[pb + PS_PROP_KG] * P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2] / P[pb + PS_THRUST_SCALE]
        t_end = min(t_end, _impulse_time(T, off, need))
    elif mode == MASS_TABLE:
        t_end = min(t_end, _empty_time(T, I[ib + IS_PROP_TAB]))
    return t_end


@jit.kernel
def next_breakpoint(t, tb, P, I, T, M):
    """The earliest propulsion breakpoint after t, or tb: thrust and propellant table points and
    burn ends of the ignited motors of the attached stack."""
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        mb = stage_m(k)
        ti = M[mb + MS_IGNITION_T]
        if ti == ti:
            ib = stage_i(k)
            tau = t - ti + TIME_TOL
            if I[ib + IS_THRUST_TAB] >= 0:
                tb = min(tb, ti + next_breakpoint1(T, I[ib + IS_THRUST_TAB], tau))
            if I[ib + IS_PROP_TAB] >= 0:
                tb = min(tb, ti + next_breakpoint1(T, I[ib + IS_PROP_TAB], tau))
            if M[mb + MS_BURN_END_T] > t + TIME_TOL:
                tb = min(tb, M[mb + MS_BURN_END_T])
    return tb


@jit.kernel
def set_burning_flags(tm, I, M):
    """The burning flag of every motor for the interval whose mid time is tm."""
    for k in range(I[I_N_STAGES]):
        mb = stage_m(k)
        M[mb + MS_BURNING] = 1.0 if (M[mb + MS_IGNITION_T] <= tm and tm < M[mb + MS_BURN_END_T]) else 0.0


@jit.kernel
def ideal_delta_v(P, I, T):
    """An upper bound of the speed the motors can add (m/s): per stage, c ln(m0 / (m0 - m_p)),
    c = impulse / m_p (the curve's scaled impulse plus p_ref A_exit over the burn: its vacuum
    impulse), m0 the stage with every stage above it full. (The ideal rocket equation; a motor
    that burns less propellant than m_p adds less, and gravity, drag and lower stages carried
    along only reduce it.)"""
    dv = 0.0
    above = 0.0
    for k in range(I[I_N_STAGES] - 1, -1, -1):
        pb = stage_p(k)
        prop = P[pb + PS_PROP_KG]
        m0 = above + P[pb + PS_INERT_KG] + P[pb + PS_CASE_KG] + prop
        above = m0
        if I[stage_i(k) + IS_HAS_MOTOR] == 0:
            continue
        burn = burn_time(k, P, I, T)
        if I[stage_i(k) + IS_THRUST_TAB] >= 0:
            impulse = P[pb + PS_TABLE_IMPULSE_NS] * P[pb + PS_THRUST_SCALE]
        else:
            impulse = P[pb + PS_CONST_THRUST_N] * P[pb + PS_THRUST_SCALE] * burn
        impulse += P[pb + PS_REF_PRESSURE_PA] * P[pb + PS_EXIT_AREA_M2] * burn
        if prop > 0.0 and m0 > prop:
            dv += impulse / prop * math.log(m0 / (m0 - prop))
        else:
            dv += impulse / m0
    return dv
