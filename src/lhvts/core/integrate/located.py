"""Quantities located inside one step (the step's own dense interpolant, no output samples):
the maxima of the monitored quantities (``peak``; the design figures' maxima, ``design_peak``),
an event hidden under a peak of q or Mach (``hidden_crossing``), the monitors' zeros over a
taken step (``watch``: the window edges, the window top, the cut-off Mach), and the stability
extrema (``stability_peaks``). The flight loop (``loop.take_step``, ``loop.run``) calls them."""

from __future__ import annotations

import math

from numba import njit

from lhvts.core.dynamics import evaluate
from lhvts.core.integrate.design import design_candidate, may_exceed
from lhvts.core.integrate.events import illinois, locate
from lhvts.core.integrate.extrema import candidate, close_window, monitor_value, open_window
from lhvts.core.integrate.extrema import (
    flow_values, heat_candidate, track_point, track_window, window_margin,
)
from lhvts.core.integrate.steppers import K_STAGE, step
from lhvts.core.layout import (
    COND_DYNAMIC_PRESSURE_ABOVE, EV_ARMED, IE_COND, I_METHOD, I_N_EVENTS, METHOD_RK4,
    MON_HEAT_RATE, MON_LOAD_AXIAL_RATE, MON_LOAD_NORMAL_RATE, MON_MACH_RATE, MON_Q_RATE,
    MON_SPEED_RATE, MON_WINDOW, MON_WINDOW_TOP, PE_VALUE, W_IN_RUN, X_ALT_M, X_MACH, Y_W_MACH_AT,
    event_i, event_p,
)
from lhvts.core.layout import MON_Q_CUT
from lhvts.core.integrate.extrema import mach_candidate
from lhvts.core.integrate.stability import (
    margin_between, may_beat, point_values, stability_candidate, stability_located,
)
from lhvts.core.layout import MON_ALPHA_T_RATE, MON_MARGIN_FALL


NAN = float("nan")
EXTREMUM_TOL_S = 1e-7    # location tolerance of a maximum (the value is flat there)
DESIGN_TOL_S = 1e-3      # of max speed and load factors: value error ~ x'' tol^2 / 2, negligible
DESIGN_ITER = 4          # at most this many trials locate one of their maxima


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def peak(kind, t, y, hs, k1, mon, P, I, T, M, K, yev, aux_c):
    """A local maximum of the quantity whose rate is monitor ``kind`` inside the step, if its rate
    goes from > 0 (mon[0]) to <= 0 (mon[1]): (its step length c, RHS calls) with the state at c
    in yev and its aux values in aux_c; c = -1 if none."""
    if not (mon[0, kind] > 0.0 and mon[1, kind] <= 0.0):
        return -1.0, 0
    c, n = locate(kind, 0.0, True, True, -mon[0, kind], -mon[1, kind], EXTREMUM_TOL_S, t, y, hs,
                  k1, P, I, T, M, K, yev, aux_c, mon[2])
    step(t, y, c, k1, P, I, T, M, K, yev, aux_c)
    evaluate(t + c, yev, P, I, T, M, False, K[K_STAGE], aux_c)
    return c, n + (4 if I[I_METHOD] == METHOD_RK4 else 7)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def design_peak(kind, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c):
    """A local maximum of max speed or |load factor| inside the step (issue 12 item 7), if the
    rate ``kind`` goes from > 0 to <= 0: at most DESIGN_ITER Illinois iterations on the rate (the
    value is flat at the maximum: its error is quadratic in the time's), each trial point, a
    state of the one-step map, a candidate of the summary. Returns RHS calls."""
    if not (mon[0, kind] > 0.0 and mon[1, kind] <= 0.0):
        return 0
    per_try = 4 if I[I_METHOD] == METHOD_RK4 else 7
    a_ = 0.0
    b_ = hs
    ga = -mon[0, kind]
    gb = -mon[1, kind]
    side = 0
    nrhs = 0
    for it in range(DESIGN_ITER):
        c_ = (a_ * gb - b_ * ga) / (gb - ga)
        if not (a_ < c_ < b_):
            c_ = 0.5 * (a_ + b_)
        step(t, y, c_, k1, P, I, T, M, K, yev, aux_c)
        evaluate(t + c_, yev, P, I, T, M, False, K[K_STAGE], aux_c)
        nrhs += per_try
        design_candidate(t + c_, aux_c, S)
        gc = -monitor_value(kind, yev, K[K_STAGE], aux_c, P, I, T, M, K, mon[2])
        a_, b_, ga, gb, side = illinois(a_, b_, ga, gb, side, c_, gc)
        if b_ - a_ <= DESIGN_TOL_S or not (gc == gc):
            break
    return nrhs


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def hidden_crossing(t, y, hs, k1, c_peak, q_peak, mach_peak, quantity, P, I, T, M, K, yev, aux_c,
                    ev_state, gprev, hloc, mon):
    """An armed dynamic_pressure_above / mach_above event whose quantity rises above its value
    inside the step and falls back before its end (a peak between two step ends below the value):
    its located crossing in hloc. Returns (the earliest such crossing or inf, RHS calls)."""
    cx = math.inf
    nrhs = 0
    for e in range(I[I_N_EVENTS]):
        kind = I[event_i(I, e) + IE_COND]
        if ev_state[e] != EV_ARMED or kind != quantity:
            continue
        val = P[event_p(I, e) + PE_VALUE]
        top = q_peak if kind == COND_DYNAMIC_PRESSURE_ABOVE else mach_peak
        if not (gprev[e] < 0.0 and top - val >= 0.0):
            continue
        c, n = locate(kind, val, False, False, gprev[e], top - val, 1e-10, t, y, c_peak, k1, P, I,
                      T, M, K, yev, aux_c, mon[2])
        nrhs += n
        hloc[e] = c
        cx = min(cx, c)
    return cx, nrhs


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def watch(t, hs, y, ynew, k1, f_end, aux, aux_end, mon, P, I, T, M, S, W, K, yev, aux_c):
    """The monitors over an accepted step (t, t + hs]: the maxima of q and Mach inside it and
    its end as candidates, the window's edges and the Mach number at its top, each located.
    Returns RHS calls."""
    nrhs = 0
    for kind in (MON_Q_RATE, MON_MACH_RATE):
        c, n = peak(kind, t, y, hs, k1, mon, P, I, T, M, K, yev, aux_c)
        nrhs += n
        if c > 0.0:
            candidate(t + c, aux_c, S)
    # issue 14 item 4: a max of the heat flux inside the step (NaN monitors without a nose
    # radius: none), a candidate of the flight's max and, inside the window, of its extremes
    ch, n = peak(MON_HEAT_RATE, t, y, hs, k1, mon, P, I, T, M, K, yev, aux_c)
    nrhs += n
    in_window = False
    ph_qh = NAN
    ph_qa = NAN
    ph_re = NAN
    if ch > 0.0:
        heat_candidate(t + ch, aux_c, S)
        ph_qh, ph_qa, ph_re = flow_values(yev, aux_c, P, I)
        in_window = window_margin(aux_c[X_ALT_M], aux_c[X_MACH], P) >= 0.0
        if in_window and W[W_IN_RUN] != 0.0:
            track_window(W, ph_qh, ph_qa, ph_re)
            in_window = False
    for kind in (MON_SPEED_RATE, MON_LOAD_AXIAL_RATE, MON_LOAD_NORMAL_RATE):   # issue 12 item 7
        if may_exceed(kind, hs, aux, aux_end, mon, S):
            nrhs += design_peak(kind, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
    g0 = mon[0, MON_WINDOW]
    g1 = mon[1, MON_WINDOW]
    if (g0 < 0.0 <= g1) or (g0 > 0.0 > g1 and W[W_IN_RUN] != 0.0):
        down = g0 > 0.0
        a = -g0 if down else g0
        b = -g1 if down else g1
        c, n = locate(MON_WINDOW, 0.0, True, down, a, b, 1e-10, t, y, hs, k1, P, I, T, M, K, yev,
                      aux_c, mon[2])
        step(t, y, c, k1, P, I, T, M, K, yev, aux_c)
        evaluate(t + c, yev, P, I, T, M, False, K[K_STAGE], aux_c)
        nrhs += n + 7
        if down:
            track_point(W, yev, aux_c, P, I)
            close_window(S, W, t + c, aux_c[X_ALT_M])
        else:
            open_window(S, W, t + c, aux_c[X_ALT_M])
            track_point(W, yev, aux_c, P, I)
            if in_window and ch > c:          # the heat-flux max after the window opened
                track_window(W, ph_qh, ph_qa, ph_re)
    elif g0 == 0.0 and g1 < 0.0:
        close_window(S, W, t, aux[X_ALT_M])
    g0 = mon[0, MON_WINDOW_TOP]
    g1 = mon[1, MON_WINDOW_TOP]
    if g0 > 0.0 >= g1 and not (S[Y_W_MACH_AT] == S[Y_W_MACH_AT]):
        c, n = locate(MON_WINDOW_TOP, 0.0, True, True, -g0, -g1, 1e-10, t, y, hs, k1, P, I, T, M, K,
                      yev, aux_c, mon[2])
        step(t, y, c, k1, P, I, T, M, K, yev, aux_c)
        evaluate(t + c, yev, P, I, T, M, False, K[K_STAGE], aux_c)
        nrhs += n + 7
        S[Y_W_MACH_AT] = aux_c[X_MACH]
    nrhs += cutoff_mach(t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
    nrhs += stability_peaks(t, hs, y, ynew, k1, aux, aux_end, mon, P, I, T, M, S, K, yev, aux_c)
    candidate(t + hs, aux_end, S)
    if W[W_IN_RUN] != 0.0:
        track_point(W, ynew, aux_end, P, I)
    return nrhs


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def cutoff_mach(t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c):
    """Max Mach counts where q >= 100 Pa: a crossing of that threshold inside the step is located
    (on the one-step map) and its Mach number is a candidate marked as the cut-off, so a maximum
    cut by the threshold does not depend on where the steps end. Returns RHS calls."""
    g0 = mon[0, MON_Q_CUT]
    g1 = mon[1, MON_Q_CUT]
    if not ((g0 < 0.0 <= g1) or (g0 > 0.0 >= g1)):
        return 0
    down = g0 > 0.0
    a = -g0 if down else g0
    b = -g1 if down else g1
    c, n = locate(MON_Q_CUT, 0.0, True, down, a, b, 1e-10, t, y, hs, k1, P, I, T, M, K, yev,
                  aux_c, mon[2])
    step(t, y, c, k1, P, I, T, M, K, yev, aux_c)
    evaluate(t + c, yev, P, I, T, M, False, K[K_STAGE], aux_c)
    mach_candidate(t + c, aux_c, S, 1.0)
    sm, at = point_values(t + c, yev, aux_c, P, I, T, M)      # the stability extrema's cut-off
    stability_candidate(t + c, sm, at, aux_c, S)
    return n + (4 if I[I_METHOD] == METHOD_RK4 else 7)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def stability_peaks(t, hs, y, ynew, k1, aux, aux_end, mon, P, I, T, M, S, K, yev, aux_c):
    """The stability block's extrema over an accepted step (``stability``): both ends are
    candidates; a minimum of the static margin or a maximum of the total angle of attack inside
    the step is located when it can beat the running one (the margin's only in the rigid model,
    the point-mass models interpolate it: ``stability.margin_between``). Returns RHS calls."""
    m0, a0 = point_values(t, y, aux, P, I, T, M)
    m1, a1 = point_values(t + hs, ynew, aux_end, P, I, T, M)
    stability_candidate(t, m0, a0, aux, S)
    stability_candidate(t + hs, m1, a1, aux_end, S)
    nrhs = 0
    for kind in (MON_MARGIN_FALL, MON_ALPHA_T_RATE):
        v0, v1 = (m0, m1) if kind == MON_MARGIN_FALL else (a0, a1)
        if not may_beat(kind, hs, v0, v1, mon, S):
            continue
        if kind == MON_MARGIN_FALL and not stability_located(M):
            margin_between(t, hs, mon, aux, aux_end, P, I, T, M, S)     # no RHS calls
            continue
        c, n = peak(kind, t, y, hs, k1, mon, P, I, T, M, K, yev, aux_c)
        nrhs += n
        if c > 0.0:
            sm, at = point_values(t + c, yev, aux_c, P, I, T, M)
            stability_candidate(t + c, sm, at, aux_c, S)
    return nrhs
