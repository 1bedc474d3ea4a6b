"""The summary's design figures: max Earth-relative speed, the lift-off state, the largest
axial and normal load factors (ascent and descent), and each motor's curve and delivered
impulse.

- max speed and the load factors are running maxima (the normal one: the whole specific force
  normal to the axis, pitch and side components, so a banked lift counts; its monitor is
  f_perp . d(f_perp)/dt) over every step end and every located maximum inside a step, like max q
  and Mach (``extrema``): the monitors MON_SPEED_RATE (d|u_E|/dt, exact from the full
  derivative) and MON_LOAD_*_RATE (f df/dt of each body component of the specific
  non-gravitational force, a forward difference along the flow) go from > 0 to <= 0 over a step
  that holds a local maximum of the speed or of |load factor|, found by a few Illinois trials on
  their zero on the integrator's own step (``located.design_peak``, a G_TRIALS search of
  ``locator.locate``: every trial state is a candidate; the registry's LOCATED table gives its
  tolerance and trials). The speed's rate is formed where q >= 1 Pa, like those of q and Mach;
  the load factors' where q >= LOAD_RATE_Q_MIN_PA (100 Pa, where Mach maxima count too): above,
  drag and lift are below about 0.001 g for a sounding rocket, and thrust over mass changes its
  trend at breakpoints only, which are step ends. A load factor's maximum is the largest
  magnitude, kept with its sign: axial positive is a forward acceleration (thrust wins),
  negative a deceleration (drag wins); normal signed like alpha (the history columns
  ``load_factor_axial`` / ``load_factor_normal``).
- lift-off: mass, thrust and thrust / (mass g) at the lift-off instant, g the model's
  gravitational acceleration at the vehicle (``earth.gravity_radial``: radial, with J2, without
  the centrifugal term).
- impulse: the curve's total impulse (thrust scale times the exact integral of the
  piecewise-linear table, or constant thrust times its burn time) is set at the start; the
  delivered impulse accumulates the stage's thrust (with the ambient-pressure correction) over
  every step on which its motor burns, by the trapezoidal rule: exact for the table's part (the
  steps land on the table's points, so it is linear on each step), second order in the step for
  the pressure term (A_exit times the integral of the ambient pressure).
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.dynamics import body_specific_force
from lhvts.core.earth import G0_MPS2, gravity_vector
from lhvts.core.layout import (
    B_DELIVERED_NS, B_IMPULSE_NS, B_PROP_KG, IS_HAS_MOTOR, IS_MASS_MODE, IS_THRUST_TAB, I_GRAVITY,
    I_N_STAGES, MASS_AIR,
    MON_LOAD_AXIAL_RATE, MON_LOAD_NORMAL_RATE, MON_SPEED_RATE, MS_BURNING, M_APOGEES, M_BOTTOM,
    M_SITE_RHO, M_SITE_Z, PS_CONST_THRUST_N, PS_PROP_KG, PS_TABLE_IMPULSE_NS, PS_THRUST_SCALE,
    P_EARTH_A_M, P_EARTH_GM, P_EARTH_J2, P_EARTH_OMEGA, P_G0_MPS2, R_X, R_Y, V_X, V_Y, V_Z,
    X_ALT_M, X_F_AXIAL, X_F_NORMAL, X_MASS_KG, X_PRESSURE_PA, X_Q_PA, X_SPEED_E_MPS, X_THRUST_N,
    X_TIME_S, Y_LO_G, Y_LO_MASS, Y_LO_T, Y_LO_THRUST, Y_LO_TW, Y_NNA_ALT, Y_NNA_T, Y_NNA_V,
    Y_NND_ALT, Y_NND_T, Y_NND_V, Y_NXA_ALT, Y_NXA_T, Y_NXA_V, Y_NXD_ALT, Y_NXD_T, Y_NXD_V,
    Y_VMAX_ALT, Y_VMAX_T, Y_VMAX_V, burnout_y, stage_i, stage_m, stage_p,
)
from lhvts.core.layout import MV_AT_END, MV_AT_T
from lhvts.core.layout import X_F_SIDE, Y_NNA_PITCH, Y_NNA_SIDE, Y_NND_PITCH, Y_NND_SIDE
from lhvts.core.propulsion import burn_time, thrust_of

NAN = float("nan")
LOAD_LOCATE_MIN_G = 1e-3  # load-factor maxima below this are not located (step ends bound them)
LOAD_RATE_Q_MIN_PA = 100.0  # the load factors' rates are formed where q is at least this


@jit.inline
def speed_rate(y, dy, P):
    """d|u_E|/dt of the Earth-relative velocity u_E = v_I - omega x r from the full derivative:
    du_E/dt = dv_I/dt - omega x v_I."""
    omega = P[P_EARTH_OMEGA]
    u_x = y[V_X] + omega * y[R_Y]
    u_y = y[V_Y] - omega * y[R_X]
    u_z = y[V_Z]
    u = (u_x * u_x + u_y * u_y + u_z * u_z) ** 0.5
    if u <= 0.0:
        return NAN
    return (u_x * (dy[V_X] + omega * y[V_Y]) + u_y * (dy[V_Y] - omega * y[V_X])
            + u_z * dy[V_Z]) / u


@jit.inline
def design_rates(y, dy, scratch, air, aux, eps, P, I, T, M, g, want):
    """The monitors MON_SPEED_RATE and MON_LOAD_*_RATE at y (full derivative dy); scratch is the
    state eps along the flow and air its environment. ``want`` = MON_SPEED_RATE: that one only."""
    g[MON_SPEED_RATE] = speed_rate(y, dy, P)
    if want == MON_SPEED_RATE or aux[X_Q_PA] < LOAD_RATE_Q_MIN_PA:
        g[MON_LOAD_AXIAL_RATE] = NAN
        g[MON_LOAD_NORMAL_RATE] = NAN
        return
    f_a, f_n, f_s = body_specific_force(aux[X_TIME_S] + eps, scratch, air, P, I, T, M)
    g[MON_LOAD_AXIAL_RATE] = aux[X_F_AXIAL] * (f_a - aux[X_F_AXIAL]) / eps
    g[MON_LOAD_NORMAL_RATE] = (aux[X_F_NORMAL] * (f_n - aux[X_F_NORMAL])
                               + aux[X_F_SIDE] * (f_s - aux[X_F_SIDE])) / eps


@jit.inline
def _rate(g, f):
    """d(f)/dt from the monitor g = f df/dt."""
    return g / f if f != 0.0 else 0.0


@jit.kernel
def may_exceed(kind, hs, aux, aux_end, mon, S):
    """Whether a maximum inside the step (t, t + hs] can exceed the running maximum, by the bound
    max(|x0|, |x1|) + hs max(|x0'|, |x1'|) on the quantity x (twice the rise of a parabola with
    those end slopes); locating a smaller one would not change the summary. Load factors below
    LOAD_LOCATE_MIN_G (the numerical noise of a vehicle flying at zero alpha) are not located."""
    if kind == MON_SPEED_RATE:
        x0 = aux[X_SPEED_E_MPS]
        x1 = aux_end[X_SPEED_E_MPS]
        r0 = mon[MV_AT_T, kind]
        r1 = mon[MV_AT_END, kind]
        best = S[Y_VMAX_V]
    elif kind == MON_LOAD_AXIAL_RATE:
        x0 = abs(aux[X_F_AXIAL])
        x1 = abs(aux_end[X_F_AXIAL])
        r0 = _rate(mon[MV_AT_T, kind], aux[X_F_AXIAL])
        r1 = _rate(mon[MV_AT_END, kind], aux_end[X_F_AXIAL])
        best = abs(S[Y_NXD_V]) * G0_MPS2
    else:
        x0 = normal_magnitude(aux)
        x1 = normal_magnitude(aux_end)
        r0 = _rate(mon[MV_AT_T, kind], x0)
        r1 = _rate(mon[MV_AT_END, kind], x1)
        best = abs(S[Y_NND_V]) * G0_MPS2
    bound = max(x0, x1) + hs * max(abs(r0), abs(r1))
    if kind != MON_SPEED_RATE and bound < LOAD_LOCATE_MIN_G * G0_MPS2:
        return False
    return not (bound <= best)


@jit.inline
def normal_magnitude(aux):
    """|specific force normal to the axis| (m/s^2): pitch and side components together."""
    return math.sqrt(aux[X_F_NORMAL] * aux[X_F_NORMAL] + aux[X_F_SIDE] * aux[X_F_SIDE])


@jit.inline
def keep_normal(S, i_value, i_pitch, i_side, value, pitch, side, t, alt_m):
    """The normal load factor's running maximum (``keep_max_abs``) with its two components."""
    if not (abs(value) <= abs(S[i_value])):
        S[i_value] = value
        S[i_value + 1] = t
        S[i_value + 2] = alt_m
        S[i_pitch] = pitch
        S[i_side] = side


@jit.inline
def keep_max_abs(S, i_value, i_time, i_alt, value, t, alt_m):
    """S[i_value] = value (signed; with its time and altitude) if |value| exceeds |S[i_value]|
    (NaN: none yet)."""
    if not (abs(value) <= abs(S[i_value])):
        S[i_value] = value
        S[i_time] = t
        S[i_alt] = alt_m


@jit.kernel
def design_candidate(t, aux, S):
    """A point of the trajectory: the running max speed, and the largest load factors since the
    highest apogee (the normal one in the engine's orientation; ``design_finish`` signs it like
    alpha)."""
    alt = aux[X_ALT_M]
    if not (aux[X_SPEED_E_MPS] <= S[Y_VMAX_V]):
        S[Y_VMAX_V] = aux[X_SPEED_E_MPS]
        S[Y_VMAX_T] = t
        S[Y_VMAX_ALT] = alt
    keep_max_abs(S, Y_NXD_V, Y_NXD_T, Y_NXD_ALT, aux[X_F_AXIAL] / G0_MPS2, t, alt)
    f_n = normal_magnitude(aux)
    keep_normal(S, Y_NND_V, Y_NND_PITCH, Y_NND_SIDE,
                (f_n if aux[X_F_NORMAL] >= 0.0 else -f_n) / G0_MPS2, aux[X_F_NORMAL] / G0_MPS2,
                aux[X_F_SIDE] / G0_MPS2, t, alt)


@jit.kernel
def design_restart(S):
    """A new highest apogee: the load-factor maxima so far are the ascent's, the descent's start
    again (``extrema.restart_descent``)."""
    keep_max_abs(S, Y_NXA_V, Y_NXA_T, Y_NXA_ALT, S[Y_NXD_V], S[Y_NXD_T], S[Y_NXD_ALT])
    if not (abs(S[Y_NND_V]) <= abs(S[Y_NNA_V])):
        for i in range(3):
            S[Y_NNA_V + i] = S[Y_NND_V + i]
        S[Y_NNA_PITCH] = S[Y_NND_PITCH]
        S[Y_NNA_SIDE] = S[Y_NND_SIDE]
    for i in (Y_NXD_V, Y_NXD_T, Y_NXD_ALT, Y_NND_V, Y_NND_T, Y_NND_ALT, Y_NND_PITCH, Y_NND_SIDE):
        S[i] = NAN


@jit.kernel
def design_finish(P, M, S):
    """The end of the flight (after ``extrema.finish_extrema``): without an apogee there is no
    descent (the normal load factors are signed like alpha: + toward the body's top)."""
    if M[M_APOGEES] == 0.0:
        for i in (Y_NXD_V, Y_NXD_T, Y_NXD_ALT, Y_NND_V, Y_NND_T, Y_NND_ALT, Y_NND_PITCH,
                  Y_NND_SIDE):
            S[i] = NAN


@jit.kernel
def record_lift_off(t, aux, P, I, M, S):
    """The state at lift-off: time, mass, thrust, the gravitational acceleration at the site and
    the thrust-to-weight ratio."""
    rho = M[M_SITE_RHO]
    z = M[M_SITE_Z]
    g_x, _, g_z = gravity_vector(rho, 0.0, z, 0.0, 0.0, 1.0, I[I_GRAVITY], P[P_EARTH_GM],
                                 P[P_EARTH_A_M], P[P_EARTH_J2], P[P_G0_MPS2])
    g = math.sqrt(g_x * g_x + g_z * g_z)
    S[Y_LO_T] = t
    S[Y_LO_MASS] = aux[X_MASS_KG]
    S[Y_LO_THRUST] = aux[X_THRUST_N]
    S[Y_LO_G] = g
    S[Y_LO_TW] = aux[X_THRUST_N] / (aux[X_MASS_KG] * g)


@jit.kernel
def design_start(P, I, T, S):
    """Each motor's curve impulse and propellant mass (NaN for a stage without a motor)."""
    for k in range(I[I_N_STAGES]):
        ib = stage_i(k)
        if I[ib + IS_HAS_MOTOR] == 0:
            continue
        pb = stage_p(k)
        bb = burnout_y(k)
        scale = P[pb + PS_THRUST_SCALE]
        if I[ib + IS_THRUST_TAB] >= 0:
            S[bb + B_IMPULSE_NS] = scale * P[pb + PS_TABLE_IMPULSE_NS]
        else:
            S[bb + B_IMPULSE_NS] = scale * P[pb + PS_CONST_THRUST_N] * burn_time(k, P, I, T)
        S[bb + B_PROP_KG] = P[pb + PS_PROP_KG]


@jit.inline
def burn_impulse(t, hs, aux, aux_end, P, I, T, M, S):
    """The impulse each attached burning motor delivered over the step (t, t + hs], by the
    trapezoidal rule on its thrust at the step's ends."""
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        if (M[stage_m(k) + MS_BURNING] == 0.0 or I[stage_i(k) + IS_HAS_MOTOR] == 0
                or I[stage_i(k) + IS_MASS_MODE] == MASS_AIR):     # (its own summary block)
            continue
        f0 = thrust_of(k, t, aux[X_PRESSURE_PA], P, I, T, M)
        f1 = thrust_of(k, t + hs, aux_end[X_PRESSURE_PA], P, I, T, M)
        bb = burnout_y(k)
        if not (S[bb + B_DELIVERED_NS] == S[bb + B_DELIVERED_NS]):
            S[bb + B_DELIVERED_NS] = 0.0
        S[bb + B_DELIVERED_NS] += 0.5 * hs * (f0 + f1)
