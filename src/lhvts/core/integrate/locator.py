"""The locator: one bracketed Illinois search on the integrator's own one-step map, for every
quantity located inside a step: the state events (``detect``: a crossing of an event function),
the extrema and edges of the monitors (``located``: a zero of a monitor, oriented), and the
design maxima (every trial point a candidate of the summary).

A search starts from a bracket of the step fraction [0, hs] with g(0) < 0 <= g(hs) (a function
that crosses downward is negated: ``down``). Each trial c re-takes the step from (t, y) with the
length c (``steppers.step``) and evaluates f there, so the trial state is the integrator's own
state at t + c, not an interpolant; g at the trial narrows the bracket (``roots.illinois``). The
search ends when the bracket is narrower than ``tol`` or after ``max_iter`` trials; the right
end (g >= 0, the crossing's side) is the result. A G_TRIALS search makes one trial even in a
step shorter than its tolerance (that trial's point is a candidate). What g is:

- G_EVENT: the event function of condition ``kind`` with its ``value`` (``events.event_g``);
- G_MONITOR: monitor ``kind`` (``extrema.monitor_value``);
- G_TRIALS: monitor ``kind``, each trial point also a candidate of the design maxima
  (``design.design_candidate``); a NaN monitor ends the search (the point left the region where
  the monitor is formed).

The registry declares each monitor's search (``registry_outputs.LOCATED``: how, tolerance,
trials at most: ``layout.LOCATE_*``).
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.dynamics import evaluate
from lhvts.core.integrate.design import design_candidate
from lhvts.core.integrate.events import EVENT_ARM, ROOT_TOL, downward, event_g, g_value
from lhvts.core.integrate.events import is_state_event
from lhvts.core.integrate.extrema import monitor_value
from lhvts.core.integrate.steppers import step, trial_rhs
from lhvts.core.layout import (
    COND_LIFTOFF, COND_RAIL_EXIT, DYN_RAMP, EV_ARMED, IE_COND, I_N_EVENTS, K_STAGE, M_DYN,
    event_i,
)
from lhvts.core.roots import illinois

G_EVENT = 0              # g: an event function
G_MONITOR = 1            # g: a monitor
G_TRIALS = 2             # g: a monitor; every trial point a candidate of the design maxima
MAX_ROOT_ITER = 200      # trials of a search to its tolerance at most (a safeguard)
NAN = math.nan


@jit.inline
def state_at(t, y, c, k1, P, I, T, M, K, yev, aux):
    """The state of the one-step map at t + c into yev, f there into K[K_STAGE] and its aux
    values into aux. Returns RHS calls."""
    step(t, y, c, k1, P, I, T, M, K, yev, aux)
    evaluate(t + c, yev, P, I, T, M, False, K[K_STAGE], aux)
    return trial_rhs(I)


@jit.inline
def trial_g(what, kind, value, tc, yev, aux, P, I, T, M, S, K, gmon):
    """g at the trial point (tc, yev) with its aux values (``what``: G_*)."""
    if what == G_EVENT:
        return event_g(kind, value, tc, yev, aux, P, I)
    if what == G_TRIALS:
        design_candidate(tc, aux, S)
    return monitor_value(kind, yev, K[K_STAGE], aux, P, I, T, M, K, gmon)


@jit.inline
def end_probe(c_, a_, b_, tol, probed):
    """The trial when the secant point c_ is not inside (a_, b_): an end whose g is 0 to
    roundoff puts it on that end, so the root lies within roundoff of it; the first time, a trial
    half a tolerance inside that end closes the bracket if so (else the bisection would take
    log2(width / tol) trials to reach it); otherwise (or a NaN c_) the midpoint. Returns (trial,
    probed)."""
    if not probed and b_ - a_ > tol:
        if c_ >= b_:
            return b_ - 0.5 * tol, True
        if c_ <= a_:
            return a_ + 0.5 * tol, True
    return 0.5 * (a_ + b_), probed


@jit.kernel
def locate(what, kind, value, down, g0, g1, tol, max_iter, t, y, hs, k1, P, I, T, M, S, K, yev,
           aux, gmon):
    """The step length in (0, hs] at which g (``what``, of ``kind`` and ``value``) reaches 0;
    g0 < 0 <= g1 are its values at the ends, oriented (``down``: g negated). The last trial's
    state is left in yev and aux (not necessarily the result's). Returns (length, RHS calls)."""
    a_ = 0.0
    b_ = hs
    ga = g0
    gb = g1
    side = 0
    nrhs = 0
    probed = False
    for it in range(max_iter):
        if b_ - a_ <= tol and (it > 0 or what != G_TRIALS):   # G_TRIALS: one trial at least
            break
        c_ = (a_ * gb - b_ * ga) / (gb - ga)
        if not (a_ < c_ < b_):
            c_, probed = end_probe(c_, a_, b_, tol, probed)
        nrhs += state_at(t, y, c_, k1, P, I, T, M, K, yev, aux)
        gc = trial_g(what, kind, value, t + c_, yev, aux, P, I, T, M, S, K, gmon)
        if down:
            gc = -gc
        a_, b_, ga, gb, side = illinois(a_, b_, ga, gb, side, c_, gc)
        if what == G_TRIALS and not (gc == gc):
            break
    return b_, nrhs


@jit.inline
def locate_state(what, kind, value, down, g0, g1, tol, max_iter, t, y, hs, k1, P, I, T, M, S, K,
                 yev, aux, gmon):
    """``locate``, then the state at the located length (``state_at``). Returns (length, RHS
    calls)."""
    c, n = locate(what, kind, value, down, g0, g1, tol, max_iter, t, y, hs, k1, P, I, T, M, S, K,
                  yev, aux, gmon)
    return c, n + state_at(t, y, c, k1, P, I, T, M, K, yev, aux)


@jit.inline
def detect(t, y, hs, ynew, k1, P, I, T, M, S, K, yev, aux, aux_end, ev_state, gprev, gnew, hloc,
           gmon):
    """State events over the step (t, t + hs]: for each armed state event whose g changes sign
    (from a definite sign, EVENT_ARM), its located crossing in hloc (else NaN); g at the step's
    end in gnew. Returns (the earliest crossing or inf, RHS calls)."""
    hmin = math.inf
    nrhs = 0
    on_ramp = int(M[M_DYN]) == DYN_RAMP
    for e in range(I[I_N_EVENTS]):
        kind = I[event_i(I, e) + IE_COND]
        hloc[e] = NAN
        gnew[e] = NAN
        if ev_state[e] != EV_ARMED or not is_state_event(kind):
            continue
        if (kind == COND_RAIL_EXIT or kind == COND_LIFTOFF) and not on_ramp:
            continue
        val = g_value(P, I, e)
        g1 = event_g(kind, val, t + hs, ynew, aux_end, P, I)
        gnew[e] = g1
        g0 = gprev[e]
        if downward(kind):
            g0 = -g0
            g1 = -g1
        if not (g0 < -EVENT_ARM and g1 >= 0.0):   # armed only by a definite sign
            continue
        hloc[e], n = locate(G_EVENT, kind, val, downward(kind), g0, g1, ROOT_TOL, MAX_ROOT_ITER,
                            t, y, hs, k1, P, I, T, M, S, K, yev, aux, gmon)
        nrhs += n
        if hloc[e] < hmin:
            hmin = hloc[e]
    return hmin, nrhs
