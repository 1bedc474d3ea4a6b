"""Stage 2 of the right-hand side: propulsion and mass of the attached stack.

Thrust is a table vs time since ignition (packed with its cumulative impulse) or constant; a
vacuum table is corrected by -p A_exit. The mass is exact, from the burned impulse (no mass
state): propellant burns in proportion to the table's impulse, or by m_dot = F / (Isp g0), or
follows an explicit table of propellant left. The thrust-table points and the burn end are
breakpoints the integrator lands on (``next_breakpoint``).
"""

from __future__ import annotations

from numba import njit

from lhvts.core.layout import (
    IS_HAS_MOTOR, IS_MASS_MODE, IS_PROP_TAB, IS_THRUST_TAB, IS_VACUUM, I_N_STAGES, MASS_ISP,
    MASS_TABLE, MS_BURNING, MS_BURN_END_T, MS_IGNITION_T, M_BOTTOM, PS_CONST_THRUST_N,
    PS_EXIT_AREA_M2, PS_INERT_KG, PS_ISP_G0_MPS2, PS_ISP_S, PS_PROP_KG, PS_TABLE_IMPULSE_NS,
    PS_THRUST_SCALE, stage_i, stage_m, stage_p,
)
from lhvts.core.tables import integral1c, interp1, next_breakpoint1

TIME_TOL = 1e-9          # two instants closer than this are the same instant (s)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def constant_mass_flow(P, pb):
    """Mass flow of a constant-thrust motor (kg/s): m_dot = F scale / (Isp g0)."""
    return P[pb + PS_CONST_THRUST_N] * P[pb + PS_THRUST_SCALE] / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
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
    impulse = integral1c(T, off, tau)
    if mode == MASS_ISP:                           # m_dot = F/(Isp g0), F scaled
        burned = scale * impulse / (P[pb + PS_ISP_S] * P[pb + PS_ISP_G0_MPS2])
    else:                                          # in proportion to impulse: the table burns prop
        burned = prop * impulse / P[pb + PS_TABLE_IMPULSE_NS]
    return max(prop - burned, 0.0)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def thrust_of(k, t, p_atm, P, I, T, M):
    """Thrust of stage k's motor at time t (N): F = F_vac - p A_exit for a vacuum table."""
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
        f = interp1(T, off, tau)
    f *= P[pb + PS_THRUST_SCALE]
    if I[ib + IS_VACUUM] != 0:
        f -= p_atm * P[pb + PS_EXIT_AREA_M2]
    return max(f, 0.0)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def stack_mass_thrust(t, p_atm, P, I, T, M):
    """(mass_kg, thrust_N, any motor burning) of the attached stack."""
    mass = 0.0
    thrust = 0.0
    burning = False
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        mass += P[stage_p(k) + PS_INERT_KG] + propellant_left(k, t, P, I, T, M)
        if M[stage_m(k) + MS_BURNING] != 0.0:
            burning = True
            thrust += thrust_of(k, t, p_atm, P, I, T, M)
    return mass, thrust, burning


@njit(cache=True, error_model="numpy", _nrt=False)
def burn_time(k, P, I, T):
    """Burn duration of stage k's motor (s): the thrust table's last point, or the propellant
    over the constant mass flow."""
    off = I[stage_i(k) + IS_THRUST_TAB]
    if off < 0:
        pb = stage_p(k)
        return P[pb + PS_PROP_KG] / constant_mass_flow(P, pb)
    n = int(T[off])
    return T[off + n]            # last time breakpoint of the thrust table


@njit(cache=True, error_model="numpy", _nrt=False)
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


@njit(cache=True, error_model="numpy", _nrt=False)
def set_burning_flags(tm, I, M):
    """The burning flag of every motor for the interval whose mid time is tm."""
    for k in range(I[I_N_STAGES]):
        mb = stage_m(k)
        M[mb + MS_BURNING] = 1.0 if (M[mb + MS_IGNITION_T] <= tm and tm < M[mb + MS_BURN_END_T]) else 0.0
