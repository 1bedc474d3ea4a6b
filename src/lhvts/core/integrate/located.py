"""Quantities located inside one step (the step's own one-step map, no output samples), each by
the one locator (``locator.locate``) as the registry declares it (``registry_outputs.LOCATED``):
the maxima of the monitored quantities (``peak``, every one the registry marks ``watch`` in the
generic loop of ``watch``; the design figures' maxima, ``design_peak``), an event hidden under a
peak of q or Mach (``hidden_crossing``), the monitors' zeros over a taken step (the window edges
and the Mach number at the window top, ``window_edges``; the cut-off Mach, ``cutoff_mach``), a
minimum of q inside the window (``q_minimum``), and the stability extrema (``stability_peaks``). The flight loop (``loop.take_step``, ``loop.run``)
calls them."""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.integrate.design import may_exceed
from lhvts.core.integrate.events import ROOT_TOL
from lhvts.core.integrate.extrema import candidate, close_window, open_window
from lhvts.core.integrate.extrema import (
    flow_values, mach_candidate, track_point, track_window, window_margin,
)
from lhvts.core.integrate.locator import G_EVENT, G_MONITOR, G_TRIALS, MAX_ROOT_ITER
from lhvts.core.integrate.locator import locate, locate_state
from lhvts.core.integrate.extrema import (
    close_phase, open_phase, track_flow_point, track_phase, track_phase_values,
)
from lhvts.core.layout import MON_Q_RATE, MON_MACH_RATE, WP_IN_RUN, X_Q_PA
from lhvts.core.integrate.stability import (
    margin_between, may_beat, point_values, stability_candidate, stability_located,
)
from lhvts.core.layout import (
    COND_DYNAMIC_PRESSURE_ABOVE, EV_ARMED, IE_COND, I_N_EVENTS, LOCATE_MAX_ITER, LOCATE_TOL_S,
    MON_ALPHA_T_RATE, MON_HEAT_RATE, MON_LOAD_AXIAL_RATE, MON_LOAD_NORMAL_RATE, MON_MARGIN_FALL,
    MON_Q_CUT, MON_SPEED_RATE, MON_WINDOW, MON_WINDOW_TOP, MV_AT_END, MV_AT_T, MV_TRIAL, PE_VALUE,
    WATCHED_PEAKS, W_IN_RUN, X_ALT_M, X_MACH, Y_W_MACH_AT, event_i, event_p,
)

NAN = float("nan")


@jit.inline
def peak(kind, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c):
    """A local maximum of the quantity whose rate is monitor ``kind`` inside the step, if its rate
    goes from > 0 (at t) to <= 0 (at the step's end): (its step length c, RHS calls) with the
    state at c in yev and its aux values in aux_c; c = -1 if none."""
    g0 = mon[MV_AT_T, kind]
    g1 = mon[MV_AT_END, kind]
    if not (g0 > 0.0 and g1 <= 0.0):
        return -1.0, 0
    return locate_state(G_MONITOR, kind, 0.0, True, -g0, -g1, LOCATE_TOL_S[kind],
                        LOCATE_MAX_ITER[kind], t, y, hs, k1, P, I, T, M, S, K, yev, aux_c,
                        mon[MV_TRIAL])


@jit.inline
def design_peak(kind, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c):
    """A local maximum of max speed or |load factor| inside the step, if the rate ``kind`` goes
    from > 0 to <= 0: a G_TRIALS search on the rate (the value is flat at the maximum: its error
    is quadratic in the time's), each trial point, a state of the one-step map, a candidate of
    the summary. Returns RHS calls."""
    g0 = mon[MV_AT_T, kind]
    g1 = mon[MV_AT_END, kind]
    if not (g0 > 0.0 and g1 <= 0.0):
        return 0
    c, n = locate(G_TRIALS, kind, 0.0, True, -g0, -g1, LOCATE_TOL_S[kind], LOCATE_MAX_ITER[kind],
                  t, y, hs, k1, P, I, T, M, S, K, yev, aux_c, mon[MV_TRIAL])
    return n


@jit.inline
def edge(kind, down, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c):
    """The zero of monitor ``kind`` inside the step, crossing upward (or downward: ``down``):
    (its step length c, RHS calls) with the state at c in yev and its aux values in aux_c."""
    g0 = mon[MV_AT_T, kind]
    g1 = mon[MV_AT_END, kind]
    return locate_state(G_MONITOR, kind, 0.0, down, -g0 if down else g0, -g1 if down else g1,
                        LOCATE_TOL_S[kind], LOCATE_MAX_ITER[kind], t, y, hs, k1, P, I, T, M, S,
                        K, yev, aux_c, mon[MV_TRIAL])


@jit.inline
def hidden_crossing(t, y, hs, k1, c_peak, q_peak, mach_peak, quantity, P, I, T, M, S, K, yev,
                    aux_c, ev_state, gprev, hloc, mon):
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
        c, n = locate(G_EVENT, kind, val, False, gprev[e], top - val, ROOT_TOL, MAX_ROOT_ITER, t,
                      y, c_peak, k1, P, I, T, M, S, K, yev, aux_c, mon[MV_TRIAL])
        nrhs += n
        hloc[e] = c
        cx = min(cx, c)
    return cx, nrhs


@jit.inline
def watch(t, hs, y, ynew, k1, f_end, aux, aux_end, mon, P, I, T, M, S, W, K, yev, aux_c):
    """The monitors over an accepted step (t, t + hs]: the maxima the registry marks ``watch``
    (q, Mach, heat flux) and the design maxima inside it, each located point and the step's end
    candidates of the running maxima; the window's edges, the Mach number at its top, the cut-off
    Mach and the stability extrema, each located. A located maximum of q or Mach, and a located
    minimum of q (``q_minimum``), that lies in the window joins its q and Mach extremes (the
    parts open at the step's start before the edges, a part opening in the step after them).
    Returns RHS calls."""
    nrhs = 0
    ch = -1.0                            # the heat-flux maximum inside the step (-1: none)
    ph_qh = NAN
    ph_qa = NAN
    ph_re = NAN
    in_window = False                    # it lies in the window, not yet tracked
    open0 = W[W_IN_RUN] != 0.0           # the window's parts open at the step's start
    popen0 = W[WP_IN_RUN] != 0.0
    p_in = False                         # the heat-flux maximum: in the window, phase not open
    fq = NAN                             # q and Mach at the located maxima of q (f) and Mach
    fm = NAN                             # (g) inside the window, for a part opening in the step
    gq = NAN
    gm = NAN
    for kind in WATCHED_PEAKS:
        c, n = peak(kind, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
        nrhs += n
        if c > 0.0:
            candidate(t + c, aux_c, S)
            if kind == MON_HEAT_RATE:    # inside the window: a point of its heating extremes
                ch = c
                ph_qh, ph_qa, ph_re = flow_values(yev, aux_c, P, I)
                in_window = window_margin(aux_c[X_ALT_M], aux_c[X_MACH], P) >= 0.0
                if in_window and popen0:
                    track_phase_values(W, ph_qh, ph_qa, ph_re)
                p_in = in_window and not popen0
                if in_window and W[W_IN_RUN] != 0.0:
                    track_window(W, ph_qh, ph_qa, ph_re)
                    in_window = False
            elif ((kind == MON_Q_RATE or kind == MON_MACH_RATE)
                  and window_margin(aux_c[X_ALT_M], aux_c[X_MACH], P) >= 0.0):
                track_flow_point(W, open0, popen0, aux_c[X_Q_PA], aux_c[X_MACH])
                if kind == MON_Q_RATE:
                    fq, fm = aux_c[X_Q_PA], aux_c[X_MACH]
                else:
                    gq, gm = aux_c[X_Q_PA], aux_c[X_MACH]
    hq, hm, n = q_minimum(t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c, open0 or popen0)
    nrhs += n
    track_flow_point(W, open0, popen0, hq, hm)
    for kind in (MON_SPEED_RATE, MON_LOAD_AXIAL_RATE, MON_LOAD_NORMAL_RATE):
        if may_exceed(kind, hs, aux, aux_end, mon, S):
            nrhs += design_peak(kind, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
    nrhs += window_edges(t, y, hs, k1, aux, mon, P, I, T, M, S, W, K, yev, aux_c, in_window, ch,
                         ph_qh, ph_qa, ph_re, p_in)
    track_flow_point(W, not open0, not popen0, fq, fm)     # inside a part opened in the step
    track_flow_point(W, not open0, not popen0, gq, gm)
    track_flow_point(W, not open0, not popen0, hq, hm)
    nrhs += cutoff_mach(t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
    nrhs += stability_peaks(t, hs, y, ynew, k1, aux, aux_end, mon, P, I, T, M, S, K, yev, aux_c)
    candidate(t + hs, aux_end, S)
    if W[W_IN_RUN] != 0.0:
        track_point(W, ynew, aux_end, P, I)
    track_phase(W, ynew, aux_end, P, I)
    return nrhs


@jit.inline
def q_minimum(t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c, open0):
    """A local minimum of q inside the step (the rate of q from < 0 to >= 0), located where a
    window part is open at the step's start or its end lies in the window: (q, Mach) there if
    the point lies in the window, else NaN; and RHS calls."""
    g0 = mon[MV_AT_T, MON_Q_RATE]
    g1 = mon[MV_AT_END, MON_Q_RATE]
    if not (g0 < 0.0 <= g1) or not (open0 or mon[MV_AT_END, MON_WINDOW] >= 0.0):
        return NAN, NAN, 0
    c, n = edge(MON_Q_RATE, False, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
    if window_margin(aux_c[X_ALT_M], aux_c[X_MACH], P) >= 0.0:
        return aux_c[X_Q_PA], aux_c[X_MACH], n
    return NAN, NAN, n


@jit.inline
def window_edges(t, y, hs, k1, aux, mon, P, I, T, M, S, W, K, yev, aux_c, in_window, ch, ph_qh,
                 ph_qa, ph_re, p_in):
    """The activation window over the step: an edge (the margin's zero) located, the window
    opened or closed there; a heat-flux maximum at ch after an opening edge joins the window's
    extremes; the Mach number where the altitude first descends through the window's top,
    located. The window of window.phase opens and closes at the same edges (``p_in``: the
    heat-flux maximum lies in the window, that window not open at the step's start). Returns
    RHS calls."""
    nrhs = 0
    g0 = mon[MV_AT_T, MON_WINDOW]
    g1 = mon[MV_AT_END, MON_WINDOW]
    if (g0 < 0.0 <= g1) or (g0 > 0.0 > g1 and (W[W_IN_RUN] != 0.0 or W[WP_IN_RUN] != 0.0)):
        down = g0 > 0.0
        c, n = edge(MON_WINDOW, down, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
        nrhs += n
        if down:
            track_point(W, yev, aux_c, P, I)
            close_window(S, W, t + c, aux_c[X_ALT_M])
            track_phase(W, yev, aux_c, P, I)
            close_phase(S, W, t + c, aux_c[X_ALT_M])
        else:
            open_window(S, W, t + c, aux_c[X_ALT_M])
            track_point(W, yev, aux_c, P, I)
            if in_window and ch > c:          # the heat-flux max after the window opened
                track_window(W, ph_qh, ph_qa, ph_re)
            open_phase(W, t + c, aux_c[X_ALT_M], I, M)
            track_phase(W, yev, aux_c, P, I)
            if p_in and ch > c and W[WP_IN_RUN] != 0.0:
                track_phase_values(W, ph_qh, ph_qa, ph_re)
    elif g0 == 0.0 and g1 < 0.0:
        close_window(S, W, t, aux[X_ALT_M])
        close_phase(S, W, t, aux[X_ALT_M])
    g0 = mon[MV_AT_T, MON_WINDOW_TOP]
    g1 = mon[MV_AT_END, MON_WINDOW_TOP]
    if g0 > 0.0 >= g1 and not (S[Y_W_MACH_AT] == S[Y_W_MACH_AT]):
        c, n = edge(MON_WINDOW_TOP, True, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
        nrhs += n
        S[Y_W_MACH_AT] = aux_c[X_MACH]
    return nrhs


@jit.inline
def cutoff_mach(t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c):
    """Max Mach counts where q >= 100 Pa: a crossing of that threshold inside the step is located
    (on the one-step map) and its Mach number is a candidate marked as the cut-off, so a maximum
    cut by the threshold does not depend on where the steps end. Returns RHS calls."""
    g0 = mon[MV_AT_T, MON_Q_CUT]
    g1 = mon[MV_AT_END, MON_Q_CUT]
    if not ((g0 < 0.0 <= g1) or (g0 > 0.0 >= g1)):
        return 0
    c, n = edge(MON_Q_CUT, g0 > 0.0, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
    mach_candidate(t + c, aux_c, S, 1.0)
    sm, at = point_values(t + c, yev, aux_c, P, I, T, M)      # the stability extrema's cut-off
    stability_candidate(t + c, sm, at, aux_c, S)
    return n


@jit.inline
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
        c, n = peak(kind, t, y, hs, k1, mon, P, I, T, M, S, K, yev, aux_c)
        nrhs += n
        if c > 0.0:
            sm, at = point_values(t + c, yev, aux_c, P, I, T, M)
            stability_candidate(t + c, sm, at, aux_c, S)
    return nrhs
