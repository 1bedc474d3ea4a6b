"""The observer: output samples (one row of the time history, layout ``O_*``) and the summary
built from them (apogee and impact come from the located events, in ``loop``).

The summary tracks max q and max Mach on ascent and descent (Mach only where q >= 100 Pa), the
activation window (the longest contiguous part of the descent with Mach >= mach_min inside the
altitude band, its ends interpolated between samples), the Mach number descending through the
window's top altitude, the burnouts, the final state and the plausibility warnings. A new
summary quantity gets a ``Y_`` slot (with its JSON key) in the registry and is set here.
"""

from __future__ import annotations

import math

from numba import njit

from lhvts.core.aerodynamics import alpha_of
from lhvts.core.atmosphere import top_altitude_m
from lhvts.core.earth import G0_MPS2, downrange_m, earth_relative_velocity, wrap_angle
from lhvts.core.layout import (
    AERO_TABLES, B_ALT, B_DR, B_MACH, B_MASS, B_T, B_V, I_ATMOSPHERE, I_N_STAGES, M_BOTTOM,
    M_DYN, MS_BURN_END_T, O_ALPHA, O_ALT, O_DOWNRANGE, O_DRAG, O_ELEV, O_FPA_A, O_FPA_I,
    O_LIFT, O_LOAD_AXIAL, O_LOAD_NORMAL, O_MACH, O_MASS, O_PHASE, O_PRESSURE, O_Q, O_RHO,
    O_SOUND, O_SPEED_A, O_SPEED_I, O_STAGE, O_TEMP, O_THETA, O_THRUST, O_TIME, O_VEL_EAST,
    O_VEL_UP, O_VX, O_VY, O_X, O_Y, P_DIRECTION, P_EARTH_A_M, P_EARTH_OMEGA, P_WINDOW_ALT_MAX_M,
    P_WINDOW_ALT_MIN_M, P_WINDOW_MACH, R_X, R_Y, TAB_ALPHA, TAB_MACH, TAB_MACH_ALPHA, THETA,
    V_X, V_Y, W_ALT0, W_HAS_PREV, W_IN_RUN, W_PREV_ALT, W_PREV_MACH, W_PREV_MARGIN, W_PREV_T,
    W_T0, WARN_ALPHA, WARN_ATM_TOP, WARN_MACH, X_DRAG_N, X_F_AXIAL, X_F_NORMAL, X_LIFT_N,
    X_MACH, X_MASS_KG, X_PRESSURE_PA, X_Q_PA, X_RHO, X_SOUND_MPS, X_TEMP_K, X_THRUST_N,
    X_VA_MPS, X_VA_X, X_VA_Y, X_VR_MPS, Y_MA_ALT, Y_MA_T, Y_MA_V, Y_MD_ALT, Y_MD_T, Y_MD_V,
    Y_QA_ALT, Y_QA_T, Y_QA_V, Y_QD_ALT, Y_QD_T, Y_QD_V, Y_W_BOT, Y_W_MACH_AT, Y_W_T0, Y_W_T1,
    Y_W_TOP, Y_WARN, burnout_y, stage_i, stage_m,
)

RAD = math.pi / 180.0
NAN = math.nan
TIME_TOL = 1e-9          # two instants closer than this are the same instant (s)
MACH_Q_MIN_PA = 100.0    # Mach extremes count in the sensible atmosphere only (q >= 100 Pa)
V_MIN_MPS = 1e-9         # below this speed a direction (alpha, flight-path angle) is undefined


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def asin_clamped_deg(x):
    return math.asin(max(-1.0, min(1.0, x))) / RAD


@njit(cache=True, error_model="numpy", _nrt=False)
def fill_row(t, y, aux, P, I, M, row):
    """One output sample (layout O_*) from the state and the aux values of f(t, y)."""
    r_x = y[R_X]
    r_y = y[R_Y]
    v_x = y[V_X]
    v_y = y[V_Y]
    th = y[THETA]
    omega = P[P_EARTH_OMEGA]
    phi = math.atan2(r_y, r_x)
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    u_E_x, u_E_y = earth_relative_velocity(y, omega)
    u_east = -u_E_x * sphi + u_E_y * cphi
    u_up = u_E_x * cphi + u_E_y * sphi
    speed_I = math.hypot(v_x, v_y)
    v_A = aux[X_VA_MPS]
    sign = -P[P_DIRECTION]                # angles and normal forces: + above, in the flight direction
    row[O_TIME] = t
    row[O_PHASE] = M[M_DYN]
    row[O_STAGE] = M[M_BOTTOM]
    row[O_X] = r_x
    row[O_Y] = r_y
    row[O_VX] = v_x
    row[O_VY] = v_y
    row[O_ALT] = math.hypot(r_x, r_y) - P[P_EARTH_A_M]
    row[O_DOWNRANGE] = downrange_m(r_x, r_y, t, P)
    row[O_SPEED_I] = speed_I
    row[O_SPEED_A] = v_A
    row[O_VEL_EAST] = u_east
    row[O_VEL_UP] = u_up
    row[O_FPA_I] = asin_clamped_deg(aux[X_VR_MPS] / speed_I) if speed_I > 0 else NAN
    u_E = math.hypot(u_E_x, u_E_y)
    row[O_FPA_A] = asin_clamped_deg(u_up / u_E) if u_E > V_MIN_MPS else NAN
    row[O_ELEV] = wrap_angle(0.5 * math.pi - P[P_DIRECTION] * (th - phi)) / RAD
    if v_A > V_MIN_MPS:
        c = math.cos(th)
        s = math.sin(th)
        row[O_ALPHA] = sign * alpha_of(aux[X_VA_X], aux[X_VA_Y], c, s) / RAD
    else:
        row[O_ALPHA] = NAN
    row[O_MACH] = aux[X_MACH] if aux[X_SOUND_MPS] > 0 else NAN
    row[O_Q] = aux[X_Q_PA]
    row[O_MASS] = aux[X_MASS_KG]
    row[O_THRUST] = aux[X_THRUST_N]
    row[O_DRAG] = aux[X_DRAG_N]
    row[O_LIFT] = sign * aux[X_LIFT_N]
    row[O_LOAD_AXIAL] = aux[X_F_AXIAL] / G0_MPS2
    row[O_LOAD_NORMAL] = sign * aux[X_F_NORMAL] / G0_MPS2
    row[O_RHO] = aux[X_RHO]
    row[O_PRESSURE] = aux[X_PRESSURE_PA]
    row[O_TEMP] = aux[X_TEMP_K]
    row[O_SOUND] = aux[X_SOUND_MPS] if aux[X_SOUND_MPS] > 0 else NAN
    row[O_THETA] = th


@njit(cache=True, error_model="numpy", _nrt=False)
def window_margin(alt_m, mach, P):
    """>= 0 inside the activation window (Mach above its minimum, altitude inside its band)."""
    return min(mach - P[P_WINDOW_MACH], P[P_WINDOW_ALT_MAX_M] - alt_m, alt_m - P[P_WINDOW_ALT_MIN_M])


@njit(cache=True, error_model="numpy", _nrt=False)
def plausibility(row, S, P, I, T, M):
    """Physical plausibility warnings (bits in S[Y_WARN]): Mach beyond the CD table, angle of
    attack beyond the alpha range of the aerodynamic tables (both where q >= 100 Pa), a flight
    above the atmosphere model's top."""
    w = int(S[Y_WARN])
    if row[O_ALT] > top_altitude_m(I[I_ATMOSPHERE]):
        w |= WARN_ATM_TOP
    if row[O_Q] >= MACH_Q_MIN_PA:
        ib = stage_i(int(M[M_BOTTOM]))
        mach = row[O_MACH]
        a = abs(row[O_ALPHA])
        for tab_slot, kind_slot in AERO_TABLES:
            off = I[ib + tab_slot]
            kind = I[ib + kind_slot]
            if kind == TAB_MACH or kind == TAB_MACH_ALPHA:
                n = int(T[off])
                if mach == mach and mach > T[off + (2 if kind == TAB_MACH_ALPHA else 1) + n - 1]:
                    w |= WARN_MACH
            if kind == TAB_ALPHA:
                n = int(T[off])
                if a == a and a > T[off + n]:
                    w |= WARN_ALPHA
            if kind == TAB_MACH_ALPHA:
                nx = int(T[off])
                ny = int(T[off + 1])
                if a == a and a > T[off + 2 + nx + ny - 1]:
                    w |= WARN_ALPHA
    S[Y_WARN] = w


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def keep_max(S, i_value, i_time, i_alt, value, t, alt_m):
    """S[i_value] = value (with its time and altitude) if value exceeds it (NaN: none yet)."""
    if not (value <= S[i_value]):
        S[i_value] = value
        S[i_time] = t
        S[i_alt] = alt_m


@njit(cache=True, error_model="numpy", _nrt=False)
def track(row, S, W, descent, I, P, T, M):
    """Update the summary with one sample (W: the window tracker, layout W_*)."""
    plausibility(row, S, P, I, T, M)
    q = row[O_Q]
    mach = row[O_MACH]
    alt = row[O_ALT]
    t = row[O_TIME]
    if q > 0.0:
        if descent:
            keep_max(S, Y_QD_V, Y_QD_T, Y_QD_ALT, q, t, alt)
        else:
            keep_max(S, Y_QA_V, Y_QA_T, Y_QA_ALT, q, t, alt)
    if mach == mach and q >= MACH_Q_MIN_PA:
        if descent:
            keep_max(S, Y_MD_V, Y_MD_T, Y_MD_ALT, mach, t, alt)
        else:
            keep_max(S, Y_MA_V, Y_MA_T, Y_MA_ALT, mach, t, alt)
    # Mach when descending through the window's top altitude (payload sizing)
    top = P[P_WINDOW_ALT_MAX_M]
    if (descent and W[W_HAS_PREV] != 0.0 and W[W_PREV_ALT] > top >= alt
            and not (S[Y_W_MACH_AT] == S[Y_W_MACH_AT])):
        f = (W[W_PREV_ALT] - top) / (W[W_PREV_ALT] - alt)
        S[Y_W_MACH_AT] = W[W_PREV_MACH] + f * (mach - W[W_PREV_MACH])
    m = window_margin(alt, mach, P) if (descent and mach == mach) else -1.0
    if W[W_HAS_PREV] != 0.0:
        pm = W[W_PREV_MARGIN]
        if m >= 0.0 and pm < 0.0:                     # enters the window between the samples
            f = pm / (pm - m)
            W[W_IN_RUN] = 1.0
            W[W_T0] = W[W_PREV_T] + f * (t - W[W_PREV_T])
            W[W_ALT0] = W[W_PREV_ALT] + f * (alt - W[W_PREV_ALT])
        elif m < 0.0 and pm >= 0.0 and W[W_IN_RUN] != 0.0:   # leaves it
            f = pm / (pm - m)
            te = W[W_PREV_T] + f * (t - W[W_PREV_T])
            ae = W[W_PREV_ALT] + f * (alt - W[W_PREV_ALT])
            close_window(S, W, te, ae)
    elif m >= 0.0:
        W[W_IN_RUN] = 1.0
        W[W_T0] = t
        W[W_ALT0] = alt
    W[W_PREV_T] = t
    W[W_PREV_ALT] = alt
    W[W_PREV_MARGIN] = m
    W[W_HAS_PREV] = 1.0
    W[W_PREV_MACH] = mach


@njit(cache=True, error_model="numpy", _nrt=False)
def close_window(S, W, te, ae):
    """Close the open part of the window at (te, ae); keep it if it is the longest so far."""
    if W[W_IN_RUN] == 0.0:
        return
    if not (te - W[W_T0] <= S[Y_W_T1] - S[Y_W_T0]):      # longest contiguous part (NaN: first)
        S[Y_W_T0] = W[W_T0]
        S[Y_W_T1] = te
        S[Y_W_TOP] = max(W[W_ALT0], ae)
        S[Y_W_BOT] = min(W[W_ALT0], ae)
    W[W_IN_RUN] = 0.0


@njit(cache=True, error_model="numpy", _nrt=False)
def record_burnouts(t, y, aux, P, I, M, S, row):
    """Burnout states (time, altitude, air speed, Mach, downrange, mass) of the motors whose
    burn ended by t and are not recorded yet."""
    for k in range(I[I_N_STAGES]):
        bb = burnout_y(k)
        if M[stage_m(k) + MS_BURN_END_T] <= t + TIME_TOL and not (S[bb + B_T] == S[bb + B_T]):
            fill_row(t, y, aux, P, I, M, row)
            S[bb + B_T] = t
            S[bb + B_ALT] = row[O_ALT]
            S[bb + B_V] = row[O_SPEED_A]
            S[bb + B_MACH] = row[O_MACH]
            S[bb + B_DR] = row[O_DOWNRANGE]
            S[bb + B_MASS] = row[O_MASS]
