"""The compiled flight: fixed-step RK4 (the paper's method) or an adaptive Dormand-Prince 5(4),
both with exact breakpoints and located state events, through the one right-hand side
``lhvts.core.dynamics.evaluate``.

- Breakpoints (thrust / propellant table points, ignition, burnout, timed events, pitch-program
  points, max time and, for RK4, the output grid): a step never crosses one; it lands on it.
  Piecewise quantities are evaluated with the interval of the step (its mid time), so the
  one-sided limits at a breakpoint are right.
- State events (rail exit, apogee, impact, altitude / Mach / dynamic-pressure crossings): a sign
  change of the event function over a step is located by an Illinois root search on the
  integrator's own one-step map (the step is re-taken with the shorter length), to 1e-10 s.
- Events fire their actions (ignite, jettison, switch dynamics, pitch rate, axis elevation,
  stop) at once or after their delay (a timed breakpoint).
- The summary (apogee, impact, max q and Mach on ascent and descent, activation window,
  burnouts, final state) is built from samples at the output grid and at every event instant.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from lhvts.core.dynamics import evaluate, sample_air
from lhvts.core.layout import (
    A_DYNAMICS, A_ELEV, A_FRAME, A_IGNITE, A_JETTISON, A_PITCH, A_STOP, A_VALUE, AI_DYN, AI_KIND,
    AI_STAGE, B_ALT, B_DR, B_MACH, B_MASS, B_T, B_V, BS, C_ALT_ABOVE, C_ALT_BELOW, C_APOGEE,
    C_BURNOUT, C_IGNITION, C_IMPACT, C_LIFTOFF, C_MACH_ABOVE, C_MACH_BELOW, C_Q_ABOVE, C_Q_BELOW, C_RAIL,
    C_TIME, D_PROGRAM, D_RAMP, D_TURNING, E_DELAY, E_VALUE, EI_A0, EI_KIND, EI_NA, EI_STAGE,
    I_DYN0, I_FRAME, I_HASWIN, I_MAXSTEPS, I_METHOD, I_NA, I_NE, I_NG, I_NS, I_PROG, I_SCHEME,
    I_ATM, I_START, I_WIND, IA, IE, IS, M_BOTTOM, M_FRAME, M_HELD, M_BURN, M_DYN, M_IGN, M_NG, M_PITCH, M_STOP,
    M_TEND, M_TMID, MS, NCOL, NX, NY_G, O_ALPHA, O_ALT, O_DR, O_DRAG, O_ELEV, O_FPAA, O_FPAI,
    O_LIFT, O_MACH, O_MASS, O_NAX, O_NNO, O_PHASE, O_PRES, O_Q, O_RHO, O_SOUND, O_STAGE, O_T,
    O_TEMP, O_THETA, O_THRUST, O_VA, O_VE, O_VI, O_VU, O_VX, O_VY, O_X, O_Y, P_A, P_ALT0,
    P_ATOL, P_DIR, P_ELEV0, P_NG, P_OMEGA, P_OUTSTEP, P_PITCH0, P_RAIL, P_RTOL, P_STEP,
    P_TMAX, P_VE0, P_VU0, P_WALTMAX, P_WALTMIN, P_WMACH, PA, PE, PS, S_CTHRUST, S_ISP,
    S_ISPG0, S_PROP, S_TSCALE, SI_CD, SI_CDKIND, SI_MOTOR, SI_PROPTAB, SI_THRUST, ST_EMPTY, ST_MAXSTEPS,
    ST_NONFINITE, ST_MASS, ST_OK, ST_RAIL, ST_STEP, X_ALPHA, X_ALT, X_DRAG, X_FAX, X_FNO,
    X_LIFT, X_MACH, X_MASS, X_PRES, X_Q, X_RAILS, X_RELX, X_RELY, X_RHO, X_SDD, X_SOUND, X_TEMP, X_THRUST, X_VR,
    X_VREL, Y_APO_ALT, Y_APO_DR, Y_APO_T, Y_F_ALT, Y_F_DR, Y_F_MASS, Y_F_T, Y_F_VE, Y_F_VU,
    Y_FAIL_CODE, Y_FAIL_PHASE, Y_FAIL_T, Y_IMP_DR, Y_IMP_T, Y_MA_ALT, Y_MA_T, Y_MA_V,
    Y_MD_ALT, Y_MD_T, Y_MD_V, Y_QA_ALT, Y_QA_T, Y_QA_V, Y_QD_ALT, Y_QD_T, Y_QD_V, Y_RAIL_T,
    Y_RAIL_V, Y_RHS, Y_STEPS, Y_W_BOT, Y_W_MACH_AT, Y_W_T0, Y_W_T1, Y_W_TOP, Y_WARN,
)
from lhvts.core.tables import interp1, next_breakpoint1

RAD = math.pi / 180.0
NAN = math.nan
TIME_TOL = 1e-9          # two instants closer than this are the same instant (s)
ROOT_TOL = 1e-10         # state-event location tolerance (s)
RAIL_SPEED_MIN_MPS = 15.0  # a rail exit slower than this is a plausibility warning
WARN_RAIL = 1
WARN_ALPHA = 2
WARN_MACH = 4
WARN_ATM_TOP = 8
MACH_Q_MIN_PA = 100.0    # Mach extremes count in the sensible atmosphere only (q >= 100 Pa)
SAMPLE_CEILING_M = 120e3  # summary-only adaptive runs sample the output grid below this
EVENT_ARM = 1e-9         # an event function must be this far from 0 before a crossing counts

# Dormand & Prince (1980) RK5(4)7M coefficients (Hairer, Norsett, Wanner, Solving ODE I, Table 5.2)
A21 = 1 / 5
A31, A32 = 3 / 40, 9 / 40
A41, A42, A43 = 44 / 45, -56 / 15, 32 / 9
A51, A52, A53, A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
A61, A62, A63, A64, A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
B1, B3, B4, B5, B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
E1, E3, E4, E5, E6, E7 = (71 / 57600, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, error_model="numpy", _nrt=False)
def _turning_split(I, M):
    return (int(M[M_DYN]) == D_TURNING and I[I_SCHEME] == 0 and I[I_METHOD] == 0
            and int(M[M_FRAME]) != 2)


@njit(cache=True, error_model="numpy", _nrt=False)
def _eq10(y_old, y_new, P, M):
    """Paper Eq. 10: rotate the tangential (axial) velocity by the step's delta-theta, in the
    frame whose normal component the turning model freezes (air-relative or inertial)."""
    omega = P[P_OMEGA] if int(M[M_FRAME]) == 0 else 0.0
    th0 = y_old[4]
    dth = y_new[4] - th0
    c = math.cos(th0)
    s = math.sin(th0)
    sx = -omega * y_new[1]           # omega x r
    sy = omega * y_new[0]
    ux = y_new[2] - sx
    uy = y_new[3] - sy
    vxb = ux * c + uy * s
    vyb = -ux * s + uy * c
    bx = vxb * math.cos(dth)
    by = vyb + vxb * math.sin(dth)
    y_new[2] = bx * c - by * s + sx
    y_new[3] = bx * s + by * c + sy


@njit(cache=True, error_model="numpy", _nrt=False)
def _step(t, y, h, k1, P, I, T, M, K, ynew, aux):
    """One integrator step from (t, y) of length h with k1 = f(t, y) given. Fills ynew; returns
    the scaled error norm (adaptive) or 0 (RK4). K is a (8, 5) work array; K[6] ends as f(t+h)
    for the adaptive method (FSAL)."""
    split = _turning_split(I, M)
    if I[I_METHOD] == 0:
        for i in range(5):
            K[7, i] = y[i] + 0.5 * h * k1[i]
        evaluate(t + 0.5 * h, K[7], P, I, T, M, split, K[1], aux)
        for i in range(5):
            K[7, i] = y[i] + 0.5 * h * K[1, i]
        evaluate(t + 0.5 * h, K[7], P, I, T, M, split, K[2], aux)
        for i in range(5):
            K[7, i] = y[i] + h * K[2, i]
        evaluate(t + h, K[7], P, I, T, M, split, K[3], aux)
        for i in range(5):
            ynew[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * K[1, i] + 2.0 * K[2, i] + K[3, i])
        if split:
            _eq10(y, ynew, P, M)
        return 0.0
    # Dormand-Prince 5(4)
    for i in range(5):
        K[7, i] = y[i] + h * A21 * k1[i]
    evaluate(t + h / 5, K[7], P, I, T, M, False, K[1], aux)
    for i in range(5):
        K[7, i] = y[i] + h * (A31 * k1[i] + A32 * K[1, i])
    evaluate(t + 3 * h / 10, K[7], P, I, T, M, False, K[2], aux)
    for i in range(5):
        K[7, i] = y[i] + h * (A41 * k1[i] + A42 * K[1, i] + A43 * K[2, i])
    evaluate(t + 4 * h / 5, K[7], P, I, T, M, False, K[3], aux)
    for i in range(5):
        K[7, i] = y[i] + h * (A51 * k1[i] + A52 * K[1, i] + A53 * K[2, i] + A54 * K[3, i])
    evaluate(t + 8 * h / 9, K[7], P, I, T, M, False, K[4], aux)
    for i in range(5):
        K[7, i] = y[i] + h * (A61 * k1[i] + A62 * K[1, i] + A63 * K[2, i] + A64 * K[3, i]
                              + A65 * K[4, i])
    evaluate(t + h, K[7], P, I, T, M, False, K[5], aux)
    for i in range(5):
        ynew[i] = y[i] + h * (B1 * k1[i] + B3 * K[2, i] + B4 * K[3, i] + B5 * K[4, i]
                              + B6 * K[5, i])
    evaluate(t + h, ynew, P, I, T, M, False, K[6], aux)
    rtol = P[P_RTOL]
    atol = P[P_ATOL]
    acc = 0.0
    for i in range(5):
        e = h * (E1 * k1[i] + E3 * K[2, i] + E4 * K[3, i] + E5 * K[4, i] + E6 * K[5, i]
                 + E7 * K[6, i])
        sc = (atol if i < 4 else atol * 1e-6) + rtol * max(abs(y[i]), abs(ynew[i]))
        acc += (e / sc) ** 2
    return math.sqrt(acc / 5.0)


@njit(cache=True, error_model="numpy", _nrt=False)
def _event_g(kind, value, t, y, aux, P):
    """Event function; its sign change marks the condition."""
    if kind == C_RAIL:
        return aux[X_RAILS] - P[P_RAIL]
    if kind == C_LIFTOFF:
        return aux[X_SDD]
    if kind == C_APOGEE:
        return aux[X_VR]
    if kind == C_IMPACT:
        return aux[X_ALT]
    if kind == C_ALT_BELOW or kind == C_ALT_ABOVE:
        return aux[X_ALT] - value
    if kind == C_MACH_BELOW or kind == C_MACH_ABOVE:
        return aux[X_MACH] - value
    if kind == C_Q_BELOW or kind == C_Q_ABOVE:
        return aux[X_Q] - value
    return 0.0


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def _is_state_event(kind):
    return kind == C_RAIL or kind >= C_APOGEE


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def _downward(kind):
    return (kind == C_APOGEE or kind == C_IMPACT or kind == C_ALT_BELOW or kind == C_MACH_BELOW
            or kind == C_Q_BELOW)


@njit(cache=True, error_model="numpy", _nrt=False)
def _burn_time(k, P, I, T):
    pb = P_NG + k * PS
    ib = I_NG + k * IS
    off = I[ib + SI_THRUST]
    if off < 0:
        mdot = P[pb + S_CTHRUST] * P[pb + S_TSCALE] / (P[pb + S_ISP] * P[pb + S_ISPG0])
        return P[pb + S_PROP] / mdot
    n = int(T[off])
    return T[off + n]            # last time breakpoint of the thrust table


@njit(cache=True, error_model="numpy", _nrt=False)
def _set_theta_elevation(y, elev_deg, P):
    phi = math.atan2(y[1], y[0])
    y[4] = phi + P[P_DIR] * (0.5 * math.pi - elev_deg * RAD)


@njit(cache=True, error_model="numpy", _nrt=False)
def _row(t, y, aux, P, I, M, row):
    """One output sample (layout.COLUMNS) from the state and the aux values of f(t, y)."""
    x = y[0]
    yy = y[1]
    vx = y[2]
    vy = y[3]
    th = y[4]
    omega = P[P_OMEGA]
    r = math.hypot(x, yy)
    phi = math.atan2(yy, x)
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    ux = vx + omega * yy
    uy = vy - omega * x
    ve = -ux * sphi + uy * cphi
    vu = ux * cphi + uy * sphi
    vi = math.hypot(vx, vy)
    va = aux[X_VREL]
    row[O_T] = t
    row[O_PHASE] = M[M_DYN]
    row[O_STAGE] = M[M_BOTTOM]
    row[O_X] = x
    row[O_Y] = yy
    row[O_VX] = vx
    row[O_VY] = vy
    row[O_ALT] = r - P[P_A]
    row[O_DR] = P[P_DIR] * P[P_A] * _wrap(phi - omega * t)
    row[O_VI] = vi
    row[O_VA] = va
    row[O_VE] = ve
    row[O_VU] = vu
    row[O_FPAI] = math.asin(max(-1.0, min(1.0, aux[X_VR] / vi))) / RAD if vi > 0 else NAN
    u = math.hypot(ux, uy)
    row[O_FPAA] = math.asin(max(-1.0, min(1.0, vu / u))) / RAD if u > 1e-9 else NAN
    row[O_ELEV] = _wrap(0.5 * math.pi - P[P_DIR] * (th - phi)) / RAD
    if va > 1e-9:      # + nose above v_rel in the direction of flight
        relx = aux[X_RELX]
        rely = aux[X_RELY]
        c = math.cos(th)
        s = math.sin(th)
        row[O_ALPHA] = -P[P_DIR] * math.atan2(relx * s - rely * c, relx * c + rely * s) / RAD
    else:
        row[O_ALPHA] = NAN
    row[O_MACH] = aux[X_MACH] if aux[X_SOUND] > 0 else NAN
    row[O_Q] = aux[X_Q]
    row[O_MASS] = aux[X_MASS]
    row[O_THRUST] = aux[X_THRUST]
    row[O_DRAG] = aux[X_DRAG]
    # signed like alpha: positive toward the side above the velocity / the axis (flight direction)
    row[O_LIFT] = -P[P_DIR] * aux[X_LIFT]
    row[O_NAX] = aux[X_FAX] / 9.80665
    row[O_NNO] = -P[P_DIR] * aux[X_FNO] / 9.80665
    row[O_RHO] = aux[X_RHO]
    row[O_PRES] = aux[X_PRES]
    row[O_TEMP] = aux[X_TEMP]
    row[O_SOUND] = aux[X_SOUND] if aux[X_SOUND] > 0 else NAN
    row[O_THETA] = th


@njit(cache=True, error_model="numpy", _nrt=False)
def _window_margin(alt, mach, P):
    return min(mach - P[P_WMACH], P[P_WALTMAX] - alt, alt - P[P_WALTMIN])


@njit(cache=True, error_model="numpy", _nrt=False)
def _plausibility(row, S, P, I, T, M):
    """Physical plausibility warnings (flags in S[Y_WARN]): Mach beyond the CD table, angle of
    attack beyond the alpha range of the aerodynamic tables (both where q >= 100 Pa), a flight
    above the atmosphere model's top."""
    w = int(S[Y_WARN])
    atm = I[I_ATM]
    if (atm == 1 and row[O_ALT] > 700e3) or (atm == 2 and row[O_ALT] > 1000e3):
        w |= WARN_ATM_TOP
    if row[O_Q] >= MACH_Q_MIN_PA:
        ib = I_NG + int(M[M_BOTTOM]) * IS
        mach = row[O_MACH]
        a = abs(row[O_ALPHA])
        for kk in range(3):
            off = I[ib + SI_CD + 2 * kk]
            kind = I[ib + SI_CDKIND + 2 * kk]
            if kind == 1 or kind == 3:
                n = int(T[off])
                if mach == mach and mach > T[off + (2 if kind == 3 else 1) + n - 1]:
                    w |= WARN_MACH
            if kind == 2:
                n = int(T[off])
                if a == a and a > T[off + n]:
                    w |= WARN_ALPHA
            if kind == 3:
                nx = int(T[off])
                ny = int(T[off + 1])
                if a == a and a > T[off + 2 + nx + ny - 1]:
                    w |= WARN_ALPHA
    S[Y_WARN] = w


@njit(cache=True, error_model="numpy", _nrt=False)
def _track(row, S, W, descent, I, P, T, M):
    """Update the summary with one sample. W: window tracker [in_run, t0, alt0, prev_t,
    prev_alt, prev_margin, has_prev, prev_mach]."""
    _plausibility(row, S, P, I, T, M)
    q = row[O_Q]
    mach = row[O_MACH]
    alt = row[O_ALT]
    t = row[O_T]
    if descent:
        iq, im = Y_QD_V, Y_MD_V
    else:
        iq, im = Y_QA_V, Y_MA_V
    if q > 0.0 and not (q <= S[iq]):
        S[iq] = q
        S[iq + 1] = t
        S[iq + 2] = alt
    if mach == mach and q >= MACH_Q_MIN_PA and not (mach <= S[im]):
        S[im] = mach
        S[im + 1] = t
        S[im + 2] = alt
    # Mach when descending through the window's top altitude (payload sizing)
    if descent and W[6] != 0.0 and W[4] > P[P_WALTMAX] >= alt and not (S[Y_W_MACH_AT] == S[Y_W_MACH_AT]):
        f = (W[4] - P[P_WALTMAX]) / (W[4] - alt)
        S[Y_W_MACH_AT] = W[7] + f * (mach - W[7])
    m = _window_margin(alt, mach, P) if (descent and mach == mach) else -1.0
    if W[6] != 0.0:
        pm = W[5]
        if m >= 0.0 and pm < 0.0:                     # enters the window between the samples
            f = pm / (pm - m)
            W[0] = 1.0
            W[1] = W[3] + f * (t - W[3])
            W[2] = W[4] + f * (alt - W[4])
        elif m < 0.0 and pm >= 0.0 and W[0] != 0.0:   # leaves it
            f = pm / (pm - m)
            te = W[3] + f * (t - W[3])
            ae = W[4] + f * (alt - W[4])
            _close_window(S, W, te, ae)
    elif m >= 0.0:
        W[0] = 1.0
        W[1] = t
        W[2] = alt
    W[3] = t
    W[4] = alt
    W[5] = m
    W[6] = 1.0
    W[7] = mach


@njit(cache=True, error_model="numpy", _nrt=False)
def _close_window(S, W, te, ae):
    if W[0] == 0.0:
        return
    if not (te - W[1] <= S[Y_W_T1] - S[Y_W_T0]):      # longest contiguous part (NaN: first)
        S[Y_W_T0] = W[1]
        S[Y_W_T1] = te
        S[Y_W_TOP] = max(W[2], ae)
        S[Y_W_BOT] = min(W[2], ae)
    W[0] = 0.0


@njit(cache=True, error_model="numpy")
def _append(rows, nrows, row):
    """Append a sample to the time history, doubling its capacity when full."""
    if nrows >= rows.shape[0]:
        grown = np.empty((2 * rows.shape[0], NCOL))
        grown[:nrows] = rows[:nrows]
        rows = grown
    rows[nrows] = row
    return rows, nrows + 1


@njit(cache=True, error_model="numpy")
def fly(P, I, T, record):
    """Fly one mission. Returns (status, summary S, rows[:n] if record, event log (t, index))."""
    ns = I[I_NS]
    ne = I[I_NE]
    M = np.zeros(M_NG + ns * MS)
    S = np.full(NY_G + ns * BS, NAN)
    S[Y_WARN] = 0.0
    W = np.zeros(8)
    y = np.zeros(5)
    ynew = np.zeros(5)
    yev = np.zeros(5)
    k1 = np.zeros(5)
    f_end = np.zeros(5)
    K = np.zeros((8, 5))
    aux = np.zeros(NX)
    aux_end = np.zeros(NX)
    row = np.zeros(NCOL)
    ycap = 16
    if record:
        ycap = int(P[P_TMAX] / P[P_OUTSTEP]) + 8 * (ne + ns) + 64
        if ycap > 2_000_000:
            ycap = 2_000_000
    rows = np.empty((ycap, NCOL))
    nrows = 0
    log_t = np.full(ne + 1, NAN)
    log_e = np.full(ne + 1, -1)
    nlog = 0
    ev_state = np.zeros(ne, dtype=np.int64)      # 0 armed, 1 pending, 2 done
    ev_t = np.full(ne, NAN)
    gprev = np.zeros(ne)
    hloc = np.full(ne, NAN)
    gnew = np.full(ne, NAN)
    ev_base_p = P_NG + ns * PS
    act_base_p = ev_base_p + ne * PE
    ev_base_i = I_NG + ns * IS
    act_base_i = ev_base_i + ne * IE
    direction = P[P_DIR]
    omega = P[P_OMEGA]
    rk4 = I[I_METHOD] == 0
    outstep = P[P_OUTSTEP]
    tmax = P[P_TMAX]
    nsteps = 0
    nrhs = 0
    status = ST_OK

    # ---- initial mode and state (launch site at (a + h0, 0): up = +x, east = +y)
    M[M_BOTTOM] = 0.0
    M[M_DYN] = I[I_DYN0]
    M[M_FRAME] = I[I_FRAME]
    M[M_PITCH] = -direction * P[P_PITCH0] * RAD
    for k in range(ns):
        M[M_NG + k * MS + M_IGN] = NAN
        M[M_NG + k * MS + M_TEND] = NAN
    r0 = P[P_A] + P[P_ALT0]
    y[0] = r0
    y[1] = 0.0
    if I[I_START] == 0:
        y[2] = 0.0
        y[3] = omega * r0
        _set_theta_elevation(y, P[P_ELEV0], P)
        M[M_HELD] = 1.0
    else:
        y[2] = P[P_VU0]
        y[3] = P[P_VE0] + omega * r0
        if P[P_ELEV0] == P[P_ELEV0]:
            _set_theta_elevation(y, P[P_ELEV0], P)
        else:
            rx = P[P_VU0]
            ry = P[P_VE0]
            if I[I_WIND] >= 0:
                ry -= interp1(T, I[I_WIND], P[P_ALT0])
            if math.hypot(rx, ry) > 0.0:
                y[4] = math.atan2(ry, rx)
            else:
                y[4] = 0.0
        if int(M[M_DYN]) == D_PROGRAM:
            _set_theta_elevation(y, interp1(T, I[I_PROG], 0.0), P)
    t = 0.0
    descent = I[I_START] != 0 and P[P_VU0] < 0.0
    # timed events become pending
    for e in range(ne):
        if I[ev_base_i + e * IE + EI_KIND] == C_TIME:
            ev_state[e] = 1
            ev_t[e] = P[ev_base_p + e * PE + E_VALUE] + P[ev_base_p + e * PE + E_DELAY]
        if I[ev_base_i + e * IE + EI_KIND] == C_RAIL:
            if I[I_START] != 0:
                ev_state[e] = 2                   # no rail: never happens
            elif P[P_RAIL] <= 0.0:                # a zero-length rail is left at once
                ev_state[e] = 1
                ev_t[e] = P[ev_base_p + e * PE + E_DELAY]
    h = P[P_STEP]
    tb = tmax
    jout = 0                                      # next output index: t_out = jout * outstep
    k1_valid = False
    fired_any = True
    first = True
    while True:
        # ---- before the instant's events fire: burnout states and a pre-event sample
        if not first:
            due = False
            for e in range(ne):
                if ev_state[e] == 1 and ev_t[e] <= t + TIME_TOL:
                    due = True
            for k in range(ns):
                mb = M_NG + k * MS
                if M[mb + M_TEND] <= t + TIME_TOL and not (S[NY_G + k * BS + B_T] == S[NY_G + k * BS + B_T]):
                    bb = NY_G + k * BS
                    _row(t, y, aux, P, I, M, row)
                    S[bb + B_T] = t
                    S[bb + B_ALT] = row[O_ALT]
                    S[bb + B_V] = row[O_VA]
                    S[bb + B_MACH] = row[O_MACH]
                    S[bb + B_DR] = row[O_DR]
                    S[bb + B_MASS] = row[O_MASS]
            if due:
                _row(t, y, aux, P, I, M, row)
                _track(row, S, W, descent, I, P, T, M)
                if record:
                    rows, nrows = _append(rows, nrows, row)
        # ---- process the instant t: pending timed events, then the implied ones
        while fired_any:
            fired_any = False
            for e in range(ne):
                if ev_state[e] == 1 and ev_t[e] <= t + TIME_TOL:
                    ev_state[e] = 2
                    log_t[nlog] = t
                    log_e[nlog] = e
                    nlog += 1
                    fired_any = True
                    # ---- actions
                    ib = ev_base_i + e * IE
                    for a in range(I[ib + EI_A0], I[ib + EI_A0] + I[ib + EI_NA]):
                        kind = I[act_base_i + a * IA + AI_KIND]
                        st = I[act_base_i + a * IA + AI_STAGE]
                        val = P[act_base_p + a * PA + A_VALUE]
                        if kind == A_IGNITE:
                            mb = M_NG + st * MS
                            if (st >= int(M[M_BOTTOM]) and I[I_NG + st * IS + SI_MOTOR] != 0
                                    and not (M[mb + M_IGN] == M[mb + M_IGN])):
                                M[mb + M_IGN] = t
                                M[mb + M_TEND] = t + _burn_time(st, P, I, T)
                                for e2 in range(ne):
                                    i2 = ev_base_i + e2 * IE
                                    if ev_state[e2] == 0 and I[i2 + EI_STAGE] == st:
                                        d2 = P[ev_base_p + e2 * PE + E_DELAY]
                                        if I[i2 + EI_KIND] == C_IGNITION:
                                            ev_state[e2] = 1
                                            ev_t[e2] = t + d2
                                        elif I[i2 + EI_KIND] == C_BURNOUT:
                                            ev_state[e2] = 1
                                            ev_t[e2] = M[mb + M_TEND] + d2
                        elif kind == A_JETTISON:
                            if st >= int(M[M_BOTTOM]):
                                M[M_BOTTOM] = st + 1.0
                                if st + 1 >= ns:
                                    status = ST_EMPTY
                        elif kind == A_DYNAMICS:
                            M[M_DYN] = I[act_base_i + a * IA + AI_DYN]
                            if I[act_base_i + a * IA + AI_DYN] == D_PROGRAM:
                                _set_theta_elevation(y, interp1(T, I[I_PROG], t), P)
                        elif kind == A_PITCH:
                            M[M_PITCH] = -direction * val * RAD
                        elif kind == A_ELEV:
                            _set_theta_elevation(y, val, P)
                        elif kind == A_STOP:
                            M[M_STOP] = 1.0
                        elif kind == A_FRAME:
                            M[M_FRAME] = I[act_base_i + a * IA + AI_DYN]
                    k1_valid = False
        fired_any = False
        # ---- f(t, y) with the flags of the coming interval, summary, recording
        # the next breakpoint changes only at breakpoints and events (k1_valid False then)
        if not k1_valid:
            tb = tmax
            for e in range(ne):
                if ev_state[e] == 1 and ev_t[e] < tb:
                    tb = ev_t[e]
            for k in range(int(M[M_BOTTOM]), ns):
                mb = M_NG + k * MS
                ti = M[mb + M_IGN]
                if ti == ti:
                    ib = I_NG + k * IS
                    tau = t - ti + TIME_TOL
                    if I[ib + SI_THRUST] >= 0:
                        tb = min(tb, ti + next_breakpoint1(T, I[ib + SI_THRUST], tau))
                    if I[ib + SI_PROPTAB] >= 0:
                        tb = min(tb, ti + next_breakpoint1(T, I[ib + SI_PROPTAB], tau))
                    if M[mb + M_TEND] > t + TIME_TOL:
                        tb = min(tb, M[mb + M_TEND])
            if int(M[M_DYN]) == D_PROGRAM:
                tb = min(tb, next_breakpoint1(T, I[I_PROG], t + TIME_TOL))
            if rk4:
                while jout * outstep <= t + TIME_TOL:
                    jout += 1
                tb = min(tb, jout * outstep)
        if not k1_valid:
            # flags for the interval (t, tb): burning motors, interval mid time
            tm = 0.5 * (t + min(tb, t + h))
            M[M_TMID] = tm
            for k in range(ns):
                mb = M_NG + k * MS
                M[mb + M_BURN] = 1.0 if (M[mb + M_IGN] <= tm and tm < M[mb + M_TEND]) else 0.0
            evaluate(t, y, P, I, T, M, _turning_split(I, M), k1, aux)
            nrhs += 1
            k1_valid = True
            if M[M_HELD] != 0.0 and aux[X_SDD] > 0.0:     # thrust exceeds the axial weight now
                M[M_HELD] = 0.0
                for e in range(ne):
                    if I[ev_base_i + e * IE + EI_KIND] == C_LIFTOFF:
                        ev_state[e] = 2
            if first:
                for e in range(ne):
                    gprev[e] = _event_g(I[ev_base_i + e * IE + EI_KIND],
                                        P[ev_base_p + e * PE + E_VALUE], t, y, aux, P)
        # samples: on the output grid (RK4 lands on it) and at every event instant
        on_grid = rk4 and abs(t - (jout - 1) * outstep) <= TIME_TOL
        if first or on_grid or nlog > 0 and log_t[nlog - 1] == t:
            _row(t, y, aux, P, I, M, row)
            _track(row, S, W, descent, I, P, T, M)
            if record:
                rows, nrows = _append(rows, nrows, row)
        first = False
        if status != ST_OK or M[M_STOP] != 0.0 or t >= tmax - TIME_TOL:
            break
        if aux[X_MASS] <= 0.0:
            status = ST_MASS
            break
        if int(M[M_DYN]) == D_RAMP:
            idle = aux[X_VREL] <= 1e-9
            for k in range(ns):
                if M[M_NG + k * MS + M_TEND] > t + TIME_TOL or M[M_NG + k * MS + M_BURN] != 0.0:
                    idle = False
            for e in range(ne):
                if ev_state[e] == 1:
                    idle = False
            if idle:
                status = ST_RAIL
                break
        if nsteps >= I[I_MAXSTEPS]:
            status = ST_MAXSTEPS
            break
        # ---- one step, not past the next breakpoint
        landing = False
        while True:
            hs = h
            if t + hs >= tb - TIME_TOL:
                hs = tb - t
                landing = True
            err = _step(t, y, hs, k1, P, I, T, M, K, ynew, aux_end)
            nrhs += 3 if rk4 else 6
            if rk4 or err <= 1.0:
                break
            fac = max(0.2, 0.9 * err ** -0.2)
            h = hs * fac
            landing = False
            if h < 1e-12 * max(1.0, abs(t)):
                status = ST_STEP
                break
        if status != ST_OK:
            break
        if rk4:
            evaluate(t + hs, ynew, P, I, T, M, _turning_split(I, M), f_end, aux_end)
            nrhs += 1
        else:
            f_end[:] = K[6]
            if err == 0.0:
                h = hs * 5.0
            else:
                h = hs * min(5.0, max(0.2, 0.9 * err ** -0.2))
        if aux_end[X_MASS] <= 0.0:
            t = t + hs
            status = ST_MASS
            break
        finite = True
        for i in range(5):
            if not math.isfinite(ynew[i]):
                finite = False
        if not finite:
            status = ST_NONFINITE
            break
        # ---- state events: sign changes over the step
        hmin = math.inf
        for e in range(ne):
            kind = I[ev_base_i + e * IE + EI_KIND]
            hloc[e] = NAN
            gnew[e] = NAN
            if ev_state[e] != 0 or not _is_state_event(kind):
                continue
            if (kind == C_RAIL or kind == C_LIFTOFF) and int(M[M_DYN]) != D_RAMP:
                continue
            val = P[ev_base_p + e * PE + E_VALUE]
            g1 = _event_g(kind, val, t + hs, ynew, aux_end, P)
            gnew[e] = g1
            g0 = gprev[e]
            if _downward(kind):
                g0 = -g0
                g1 = -g1
            if not (g0 < -EVENT_ARM and g1 >= 0.0):   # armed only by a definite sign
                continue
            # Illinois search for the crossing on the one-step map
            a_ = 0.0
            b_ = hs
            ga = g0
            gb = g1
            side = 0
            for it in range(200):
                if b_ - a_ <= ROOT_TOL:
                    break
                c_ = (a_ * gb - b_ * ga) / (gb - ga)
                if not (a_ < c_ < b_):
                    c_ = 0.5 * (a_ + b_)
                _step(t, y, c_, k1, P, I, T, M, K, yev, aux)
                evaluate(t + c_, yev, P, I, T, M, False, K[7], aux)
                nrhs += 4 if rk4 else 7
                gc = _event_g(kind, val, t + c_, yev, aux, P)
                if _downward(kind):
                    gc = -gc
                if gc >= 0.0:
                    b_ = c_
                    gb = gc
                    if side == 1:
                        ga *= 0.5
                    side = 1
                else:
                    a_ = c_
                    ga = gc
                    if side == -1:
                        gb *= 0.5
                    side = -1
            hloc[e] = b_
            if b_ < hmin:
                hmin = b_
        told = t
        truncated = hmin < math.inf and hmin < hs - ROOT_TOL
        if truncated:
            _step(t, y, hmin, k1, P, I, T, M, K, yev, aux)
            ynew[:] = yev
            hs = hmin
            evaluate(t + hs, ynew, P, I, T, M, _turning_split(I, M), f_end, aux_end)
            nrhs += 4 if rk4 else 7
            landing = False
        # adaptive: samples on the output grid inside (t, t + hs], cubic Hermite (y, f at ends).
        # Summary-only runs skip them where the whole step is above the sensible atmosphere
        # (SAMPLE_CEILING_M, or the window top if higher): q and Mach extremes are below it.
        if not rk4:
            while (jout * outstep <= told + TIME_TOL):
                jout += 1
            alt_lo = min(math.hypot(y[0], y[1]), math.hypot(ynew[0], ynew[1])) - P[P_A]
            if not record and alt_lo > max(SAMPLE_CEILING_M, P[P_WALTMAX]):
                while jout * outstep < told + hs - TIME_TOL:
                    jout += 1
            while jout * outstep < told + hs - TIME_TOL:
                to = jout * outstep
                sfrac = (to - told) / hs
                h00 = (1 + 2 * sfrac) * (1 - sfrac) ** 2
                h10 = sfrac * (1 - sfrac) ** 2
                h01 = sfrac * sfrac * (3 - 2 * sfrac)
                h11 = sfrac * sfrac * (sfrac - 1)
                for i in range(5):
                    K[7, i] = (h00 * y[i] + h10 * hs * k1[i] + h01 * ynew[i]
                               + h11 * hs * f_end[i])
                if record:
                    evaluate(to, K[7], P, I, T, M, False, K[6], aux)
                    nrhs += 1
                else:                    # the summary needs the air data only
                    sample_air(K[7], P, I, T, aux)
                _row(to, K[7], aux, P, I, M, row)
                _track(row, S, W, descent, I, P, T, M)
                if record:
                    rows, nrows = _append(rows, nrows, row)
                jout += 1
        # ---- accept
        t = tb if landing else told + hs
        y[:] = ynew
        k1[:] = f_end
        aux[:] = aux_end
        nsteps += 1
        if landing:
            k1_valid = False             # flags or tables change at a breakpoint
        # fire the located state events (all that cross at this instant), in file order
        for e in range(ne):
            kind = I[ev_base_i + e * IE + EI_KIND]
            if ev_state[e] == 0 and _is_state_event(kind):
                if hloc[e] == hloc[e] and hloc[e] <= hs + ROOT_TOL:
                    if kind == C_APOGEE and not (S[Y_APO_T] == S[Y_APO_T]):
                        S[Y_APO_T] = t
                        S[Y_APO_ALT] = aux[X_ALT]
                        S[Y_APO_DR] = direction * P[P_A] * _wrap(math.atan2(y[1], y[0]) - omega * t)
                        descent = True
                    if kind == C_IMPACT and not (S[Y_IMP_T] == S[Y_IMP_T]):
                        S[Y_IMP_T] = t
                        S[Y_IMP_DR] = direction * P[P_A] * _wrap(math.atan2(y[1], y[0]) - omega * t)
                    if kind == C_LIFTOFF:
                        M[M_HELD] = 0.0
                    if kind == C_RAIL and not (S[Y_RAIL_T] == S[Y_RAIL_T]):
                        S[Y_RAIL_T] = t
                        S[Y_RAIL_V] = aux[X_VREL]
                        if aux[X_VREL] < RAIL_SPEED_MIN_MPS:
                            S[Y_WARN] = int(S[Y_WARN]) | WARN_RAIL
                    ev_state[e] = 1
                    ev_t[e] = t + P[ev_base_p + e * PE + E_DELAY]
                    fired_any = True
                    k1_valid = False
                elif gnew[e] == gnew[e] and not truncated:
                    gprev[e] = gnew[e]          # computed at this very state in the detection
                else:
                    gprev[e] = _event_g(kind, P[ev_base_p + e * PE + E_VALUE], t, y, aux, P)
        if landing or fired_any:
            fired_any = True
    # ---- the end
    if W[0] != 0.0:
        _close_window(S, W, W[3], W[4])
    _row(t, y, aux, P, I, M, row)
    S[Y_F_T] = t
    S[Y_F_ALT] = row[O_ALT]
    S[Y_F_DR] = row[O_DR]
    S[Y_F_VE] = row[O_VE]
    S[Y_F_VU] = row[O_VU]
    S[Y_F_MASS] = row[O_MASS]
    S[Y_STEPS] = nsteps
    S[Y_RHS] = nrhs
    if status == ST_OK and int(M[M_DYN]) == D_RAMP and I[I_START] == 0:
        status = ST_RAIL
    if status != ST_OK:
        S[Y_FAIL_T] = t
        S[Y_FAIL_CODE] = status
        S[Y_FAIL_PHASE] = M[M_DYN]
    if record and (nrows == 0 or rows[nrows - 1, O_T] != t):
        rows, nrows = _append(rows, nrows, row)
    return status, S, rows[:nrows], log_t[:nlog], log_e[:nlog]


@njit(cache=True, parallel=True, error_model="numpy")
def fly_batch(Pmat, I, T):
    """Many flights of one mission structure, one row of P each (Monte Carlo, sweeps, sizing)."""
    n = Pmat.shape[0]
    ns = I[I_NS]
    S_all = np.empty((n, NY_G + ns * BS))
    status = np.empty(n, dtype=np.int64)
    for i in prange(n):
        st, S, rows, lt, le = fly(Pmat[i], I, T, False)
        S_all[i] = S
        status[i] = st
    return status, S_all
