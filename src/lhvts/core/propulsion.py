"""Stage 2 of the right-hand side: propulsion and mass of the attached stack.

Thrust is a table vs time since ignition (packed with its cumulative impulse), zero before its
first and after its last point, or constant; it is corrected for the ambient pressure by
(p_ref - p) A_exit (p_ref = 0 for a vacuum table, the table's reference pressure otherwise).
Each stage's propellant mass is a state (slot ``I_PROP_Y + k`` of y, after the built-in slots
and a routine's extra states: docs/engine-layout.md), its derivative minus the motor's mass flow
(``motor``, the motor model: thrust and flow from the time since ignition and the air state):
propellant burns in proportion to the table's impulse, or by m_dot = F / (Isp g0), or follows
the slope of an explicit table of propellant left. The stack's mass is read from the state
(``stack_mass_thrust``). The burn ends at the table's last point or when the propellant is gone,
whichever comes first (``burn_time``: for a flow that depends on time only the exhaustion is
known at ignition, and RK4 and Dormand-Prince integrate the piecewise-linear flow exactly
between the landed breakpoints, so the state reaches 0 there). The thrust-table points and the
burn end are breakpoints the integrator lands on (``next_breakpoint``).
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.layout import (
    IS_AB_PHI_TAB, IS_HAS_MOTOR, IS_MASS_MODE, IS_PROP_TAB, IS_THRUST_TAB, I_N_STAGES, I_PROP_Y,
    MASS_AIR, MASS_ISP, MASS_TABLE,
    MS_BURNING, MS_BURN_END_T, MS_FLOW_RATE, MS_IGNITION_T, M_BOTTOM, M_T_MID, PS_CASE_KG, PS_CONST_THRUST_N,
    PS_EXIT_AREA_M2, PS_INERT_KG, PS_ISP_G0_MPS2, PS_ISP_S, PS_PROP_KG, PS_REF_PRESSURE_PA,
    PS_TABLE_IMPULSE_NS, PS_THRUST_SCALE, stage_i, stage_m, stage_p,
)
from lhvts.core import airbreathing
from lhvts.core.tables import (
    cum1, first_x1, integral1c, interp1, last_x1, next_breakpoint1, size1, slope1, total1c, x1, y1,
)

TIME_TOL = 1e-9          # two instants closer than this are the same instant (s)
EXHAUST_MARGIN = 1e-12   # the exhaustion event fires when the propellant state is this fraction
                         # of the load below 0 (roundoff of a state landing on 0 stays above)


@jit.inline
def constant_mass_flow(P, pb):
    """Mass flow of a constant-thrust motor (kg/s): m_dot = F scale / (Isp g0)."""
    return P[pb + PS_CONST_THRUST_N] * P[pb + PS_THRUST_SCALE] / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])


@jit.inline
def propellant_left(k, t, P, I, T, M):
    """Propellant mass of stage k at time t (kg) in closed form, for a motor whose flow depends
    on time only (every kind but one fed by the air): what the state ``propellant_of`` holds,
    for the Python-side replay of the event log (``stacklog``), which has no state."""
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
    if mode == MASS_AIR:                           # fed by the air: no closed form
        return math.nan
    if mode == MASS_TABLE:                         # explicit table of propellant left
        return max(interp1(T, I[ib + IS_PROP_TAB], tau), 0.0)
    off = I[ib + IS_THRUST_TAB]
    if off < 0:                                    # constant thrust: m_dot = F/(Isp g0)
        return max(prop - constant_mass_flow(P, pb) * tau, 0.0)
    impulse = integral1c(T, off, min(tau, last_x1(T, off)))   # no thrust after the table
    if mode == MASS_ISP:                           # m_dot = F/(Isp g0), F scaled
        burned = scale * impulse / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])
    else:                                          # in proportion to impulse: the table burns prop
        burned = prop * impulse / P[pb + PS_TABLE_IMPULSE_NS]
    return max(prop - burned, 0.0)


@jit.inline
def propellant_of(k, s, I):
    """Propellant mass of stage k in the state s (kg, >= 0): slot I_PROP_Y + k."""
    return max(s[I[I_PROP_Y] + k], 0.0)


@jit.inline
def motor(k, t, p_atm, rho, mach, v_a, alpha, P, I, T, M):
    """(thrust N, propellant mass flow kg/s >= 0) of stage k's motor at time t in the air state
    (pressure p_atm Pa, density rho kg/m^3, Mach, air speed v_a m/s, angle of attack alpha rad,
    NaN where not formed): the motor model, one branch per motor kind. Both are 0 unless the
    motor burns during the current interval (``set_burning_flags``).

    Rocket motors (their flow depends on time only): F = F_table scale + (p_ref - p) A_exit,
    or the constant thrust; zero on an interval (by its mid time) before the table's first
    point. The flow m_dot = F_table scale / (Isp g0), or F_table m_prop / I_table (burned in
    proportion to the table's impulse), or minus the slope of the propellant-left table (by
    the interval's mid time), or F scale / (Isp g0) at constant thrust. An air-breathing motor
    (MASS_AIR): ``airbreathing.engine``. A new motor kind is one more branch here, on a code of
    its own in IS_MASS_MODE, with its parameters as PS_/IS_ rows."""
    ib = stage_i(k)
    mb = stage_m(k)
    if I[ib + IS_HAS_MOTOR] == 0 or M[mb + MS_BURNING] == 0.0:
        return 0.0, 0.0
    pb = stage_p(k)
    t_ign = M[mb + MS_IGNITION_T]
    mode = I[ib + IS_MASS_MODE]
    if mode == MASS_AIR:                           # an air-breathing motor (core/airbreathing.py)
        f, fuel, _, _ = airbreathing.engine(k, t, rho, mach, v_a, alpha, P, I, T, M)
        return f, fuel
    off = I[ib + IS_THRUST_TAB]
    scale = P[pb + PS_THRUST_SCALE]
    if off < 0:
        f = P[pb + PS_CONST_THRUST_N]
    elif M[M_T_MID] - t_ign < first_x1(T, off):
        f = -1.0             # an interval before the first point (after the last: burned out)
    else:
        f = interp1(T, off, t - t_ign)
    if mode == MASS_TABLE:
        flow = max(-slope1(T, I[ib + IS_PROP_TAB], M[M_T_MID] - t_ign), 0.0)
    elif off < 0:
        flow = constant_mass_flow(P, pb)
    elif f < 0.0:
        flow = 0.0
    elif mode == MASS_ISP:
        flow = scale * f / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])
    else:
        flow = P[pb + PS_PROP_KG] * f / P[pb + PS_TABLE_IMPULSE_NS]
    if f < 0.0:
        return 0.0, flow
    thrust = f * scale + (P[pb + PS_REF_PRESSURE_PA] - p_atm) * P[pb + PS_EXIT_AREA_M2]
    return max(thrust, 0.0), flow


@jit.inline
def thrust_of(k, t, p_atm, P, I, T, M):
    """Thrust of stage k's motor at time t (N) for a motor fed by the ambient pressure only
    (``motor``; the rocket motors' thrust line and delivered impulse)."""
    return motor(k, t, p_atm, math.nan, math.nan, math.nan, math.nan, P, I, T, M)[0]


@jit.inline
def mass_flow(k, t, P, I, T, M):
    """Propellant mass flow of stage k's motor at time t (kg/s, >= 0) for a motor whose flow
    depends on time only (``motor``)."""
    return motor(k, t, 0.0, math.nan, math.nan, math.nan, math.nan, P, I, T, M)[1]


@jit.inline
def stack_mass_thrust(t, s, p_atm, rho, mach, v_a, alpha, P, I, T, M, dy, rates):
    """(mass_kg, thrust_N, any rocket motor burning: the power-on aerodynamics) of the attached
    stack at (t, s) in the air state
    (``motor``), the propellant from the state; with ``rates``, d(propellant)/dt = -m_dot of
    every stage into dy (0 for a stage jettisoned, not burning or without a motor)."""
    mass = 0.0
    thrust = 0.0
    burning = False
    p0 = I[I_PROP_Y]
    if rates:
        for k in range(I[I_N_STAGES]):
            dy[p0 + k] = 0.0
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        pb = stage_p(k)
        mass += P[pb + PS_INERT_KG] + P[pb + PS_CASE_KG] + propellant_of(k, s, I)
        if M[stage_m(k) + MS_BURNING] != 0.0:
            burning = burning or I[stage_i(k) + IS_MASS_MODE] != MASS_AIR   # a rocket's plume
            f, flow = motor(k, t, p_atm, rho, mach, v_a, alpha, P, I, T, M)
            thrust += f
            if rates:
                dy[p0 + k] = -flow
    return mass, thrust, burning


@jit.inline
def propellant_rates(t, p_atm, rho, mach, v_a, alpha, P, I, T, M, dy):
    """d(propellant)/dt = -m_dot of every stage into dy (0 for a stage jettisoned, not burning
    or without a motor), the motors in the air state (``motor``)."""
    p0 = I[I_PROP_Y]
    bottom = int(M[M_BOTTOM])
    for k in range(I[I_N_STAGES]):
        flow = 0.0
        if k >= bottom and M[stage_m(k) + MS_BURNING] != 0.0:
            flow = motor(k, t, p_atm, rho, mach, v_a, alpha, P, I, T, M)[1]
        dy[p0 + k] = -flow


@jit.kernel
def initial_propellant(k, P, I, T):
    """Stage k's propellant at ignition (kg): the propellant-left table's value at 0 (a table
    may start below the loaded mass), else the loaded mass."""
    ib = stage_i(k)
    if I[ib + IS_HAS_MOTOR] != 0 and I[ib + IS_MASS_MODE] == MASS_TABLE:
        return max(interp1(T, I[ib + IS_PROP_TAB], 0.0), 0.0)
    return P[stage_p(k) + PS_PROP_KG]


@jit.kernel
def _impulse_time(T, off, impulse):
    """Time (on the table's axis) at which the packed cumulative-impulse table ``off`` has
    delivered ``impulse`` (N s), inf if not before its last point: the segment by a search on
    the stored cumulative impulse, then the root of the trapezoid's quadratic on it."""
    n = size1(T, off)
    if impulse <= 0.0:
        return first_x1(T, off)
    if total1c(T, off) <= impulse:                 # not before the table's end
        return math.inf
    lo = 0
    hi = n - 1                                     # cum[lo] < impulse <= cum[hi]
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if cum1(T, off, mid) < impulse:
            lo = mid
        else:
            hi = mid
    xa = x1(T, off, lo)
    h = x1(T, off, lo + 1) - xa
    ya = y1(T, off, lo)
    s = (y1(T, off, lo + 1) - ya) / h
    r = impulse - cum1(T, off, lo)                 # ya d + s d^2 / 2 = r on the segment
    q = ya + math.sqrt(max(ya * ya + 2.0 * s * r, 0.0))
    d = 2.0 * r / q if q > 0.0 else 0.0
    return xa + min(max(d, 0.0), h)


@jit.kernel
def _empty_time(T, off):
    """First time at which the packed 1-D propellant-left table ``off`` reaches 0 (inf if never;
    linear between points, held before the first)."""
    n = size1(T, off)
    if y1(T, off, 0) <= 0.0:
        return 0.0
    for i in range(n - 1):
        yb = y1(T, off, i + 1)
        if yb <= 0.0:
            ya = y1(T, off, i)
            return x1(T, off, i) + (x1(T, off, i + 1) - x1(T, off, i)) * ya / (ya - yb)
    return math.inf


@jit.kernel
def burn_time(k, P, I, T):
    """Burn duration of stage k's motor (s): the thrust table's last point, or the instant the
    propellant is gone if that comes first (m_dot = F scale / (Isp g0), or an explicit table of
    propellant left); a constant thrust burns the propellant over its mass flow."""
    ib = stage_i(k)
    pb = stage_p(k)
    if I[ib + IS_MASS_MODE] == MASS_AIR:       # fed by the air: until exhausted or shut down
        return math.inf
    off = I[ib + IS_THRUST_TAB]
    if off < 0:
        return P[pb + PS_PROP_KG] / constant_mass_flow(P, pb)
    t_end = last_x1(T, off)      # last time breakpoint of the thrust table
    mode = I[ib + IS_MASS_MODE]
    if mode == MASS_ISP:         # exhausted when scale * impulse / (Isp g0) = propellant
        need = P[pb + PS_PROP_KG] * P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2] / P[pb + PS_THRUST_SCALE]
        t_end = min(t_end, _impulse_time(T, off, need))
    elif mode == MASS_TABLE:
        t_end = min(t_end, _empty_time(T, I[ib + IS_PROP_TAB]))
    return t_end


@jit.inline
def exhaustion_located(k, I):
    """Stage k's exhaustion is a located state event (its propellant state reaching 0): a
    motor whose flow is not the curve's own (an Isp, a constant thrust, later an engine fed by
    the air). Burned in proportion to the impulse or by a propellant-left table, the curve
    itself says when the propellant is gone (``burn_time``: a breakpoint)."""
    ib = stage_i(k)
    mode = I[ib + IS_MASS_MODE]
    return (I[ib + IS_HAS_MOTOR] != 0 and mode != MASS_TABLE
            and (mode == MASS_ISP or I[ib + IS_THRUST_TAB] < 0))


@jit.kernel
def burn_end(k, P, I, T):
    """The burn end of stage k's motor known at its ignition (s after it): ``burn_time``, or
    where the exhaustion is located (``exhaustion_located``) the thrust curve's last point (inf
    for a constant thrust), the exhaustion ending it earlier when it is found."""
    if not exhaustion_located(k, I):
        return burn_time(k, P, I, T)
    off = I[stage_i(k) + IS_THRUST_TAB]
    return last_x1(T, off) if off >= 0 else math.inf


@jit.kernel
def exhaustion_fraction(y, ynew, I, M):
    """The earliest fraction of a step (0, 1] at which an attached motor's propellant state,
    linear over the step, reaches 0 (1 if none does): where a stack of no inert mass runs out
    of mass (exact for a constant flow)."""
    frac = 1.0
    p0 = I[I_PROP_Y]
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        a = y[p0 + k]
        b = ynew[p0 + k]
        if a > 0.0 and b <= 0.0:
            frac = min(frac, a / (a - b))
    return frac


@jit.inline
def exhaustion_g(k, s, P, I):
    """Event function of stage k's exhaustion: its propellant state as a fraction of the load,
    plus EXHAUST_MARGIN (a state that lands on 0 at a breakpoint, to roundoff, never crosses)."""
    return s[I[I_PROP_Y] + k] / P[stage_p(k) + PS_PROP_KG] + EXHAUST_MARGIN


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
            if I[ib + IS_AB_PHI_TAB] >= 0:       # an air-breathing motor's phi schedule
                tb = min(tb, ti + next_breakpoint1(T, I[ib + IS_AB_PHI_TAB], tau))
            if M[mb + MS_BURN_END_T] > t + TIME_TOL:
                tb = min(tb, M[mb + MS_BURN_END_T])
    return tb


@jit.kernel
def set_burning_flags(tm, P, I, T, M):
    """The burning flag of every motor for the interval whose mid time is tm, and the rate of
    its mass flow there (``flow_rate``)."""
    for k in range(I[I_N_STAGES]):
        mb = stage_m(k)
        M[mb + MS_BURNING] = 1.0 if (M[mb + MS_IGNITION_T] <= tm and tm < M[mb + MS_BURN_END_T]) else 0.0
        M[mb + MS_FLOW_RATE] = flow_rate(k, tm, P, I, T, M) if M[mb + MS_BURNING] != 0.0 else 0.0


@jit.kernel
def flow_rate(k, tm, P, I, T, M):
    """d(m_dot)/dt of stage k's burning motor on the interval whose mid time is tm (kg/s^2): a
    thrust table's flow is linear between its points (F scale / (Isp g0), F m_p / I_table), the
    propellant-left table's and a constant thrust's flow constant; 0 for a flow that is not a
    function of time (an engine fed by the air)."""
    ib = stage_i(k)
    off = I[ib + IS_THRUST_TAB]
    mode = I[ib + IS_MASS_MODE]
    if off < 0 or mode == MASS_TABLE:
        return 0.0
    pb = stage_p(k)
    s = slope1(T, off, tm - M[stage_m(k) + MS_IGNITION_T])
    if mode == MASS_ISP:
        return P[pb + PS_THRUST_SCALE] * s / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])
    return P[pb + PS_PROP_KG] * s / P[pb + PS_TABLE_IMPULSE_NS]


@jit.inline
def second_order_propellant(d, s, I, M):
    """The propellant of the burning attached motors in a stage state s taken a time d after
    the step's start by one Euler step (the adaptive step's second stage): the term
    -d(m_dot)/dt d^2 / 2 that the Euler step misses (exact for a flow linear in time; the other
    stages of Dormand-Prince integrate such a flow exactly)."""
    p0 = I[I_PROP_Y]
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        s[p0 + k] -= 0.5 * M[stage_m(k) + MS_FLOW_RATE] * d * d


@jit.kernel
def ideal_delta_v(P, I, T):
    """An upper bound of the speed the motors can add (m/s): per stage, c ln(m0 / (m0 - m_p)),
    c = impulse / m_p (the curve's scaled impulse plus p_ref A_exit over the burn: its vacuum
    impulse), m0 the stage with every stage above it full. (The ideal rocket equation; a motor
    that burns less propellant than m_p adds less, and gravity, drag and lower stages carried
    along only reduce it. An air-breathing motor adds nothing here: with a thrust coefficient its
    thrust is not bounded by its fuel; the speed guard's other bound, 3 times the escape speed,
    still holds.)"""
    dv = 0.0
    above = 0.0
    for k in range(I[I_N_STAGES] - 1, -1, -1):
        pb = stage_p(k)
        prop = P[pb + PS_PROP_KG]
        m0 = above + P[pb + PS_INERT_KG] + P[pb + PS_CASE_KG] + prop
        above = m0
        if I[stage_i(k) + IS_HAS_MOTOR] == 0 or I[stage_i(k) + IS_MASS_MODE] == MASS_AIR:
            continue             # (an air-breathing motor's thrust is not bounded by its fuel)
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
