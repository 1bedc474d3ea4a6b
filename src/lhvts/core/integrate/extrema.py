"""Located extrema and window edges: the monitors watched at every step and the summary's
running maxima.

Every headline figure is located on the integrator's own step, never read from output samples:

- max q and max Mach: at every step end where q >= 1 Pa the rates dq/dt and dMach/dt along the
  flow (a forward difference of the air data along f(t, y), FLOW_EPS_S) are monitored; a step
  over which a rate goes from > 0 to <= 0 holds a local maximum, located as the zero of the rate
  by the locator (``locator.locate``) on the one-step map; every step boundary is a candidate
  too (maxima at breakpoints, e.g. at burnout, sit on one). The registry declares each monitor's
  search and the plain maxima ``candidate`` keeps (``registry_outputs.LOCATED``).
- the activation window: each edge is a zero of the window margin min(Mach - mach_min,
  alt_max - alt, alt - alt_min), located; the Mach number descending through alt_max is taken at
  the located crossing.
- inside the window also the min and max of q and the max Mach (at the step ends, the edges and
  the located extrema of q and Mach that lie inside it); the window of ``window.phase``
  (I_WINDOW_PHASE: "ascent" before the first apogee, "any" the whole flight) is tracked beside
  the descent's, with the same edges, in the WP_ slots of the tracker (``open_phase`` ...).
- ascent and descent: everything after the highest apogee is the descent, before it the ascent
  (a flight starting downwards starts with an apogee; one that never has one is all ascent). The
  running maxima since the highest apogee so far sit in the descent slots; a higher apogee moves
  them into the ascent slots and restarts the descent (and its window).
"""

from __future__ import annotations

from lhvts.core import jit
from lhvts.core.environment import AIR_MACH, AIR_Q, AIR_RHO, AIR_VA, air_state
from lhvts.core.heating import has_nose, stagnation_heat_flux, unit_reynolds
from lhvts.core.integrate.design import design_candidate, design_rates, design_restart
from lhvts.core.integrate.steppers import turning_split
from lhvts.core.phases import true_rates
from lhvts.core.layout import (
    MON_HEAT_RATE, MON_MACH_RATE, MON_Q_RATE, MON_SPEED_RATE, MON_WINDOW, MON_WINDOW_TOP,
    M_APOGEES, P_WINDOW_ALT_MAX_M, P_WINDOW_ALT_MIN_M, P_WINDOW_MACH, W_ALT0, W_IN_RUN,
    W_QA_MAX, W_QA_MIN, W_QH_MAX, W_QH_MIN, W_RE_MAX, W_RE_MIN, W_T0, X_ALT_M, X_HEAT_FLUX,
    X_MACH, X_Q_PA, X_RHO, X_SOUND_MPS, X_TEMP_K, X_VA_MPS, Y_MA_ALT, Y_MA_T, Y_MA_V, Y_MD_ALT,
    Y_MD_T, Y_MD_V, Y_QA_ALT, Y_QA_T, Y_QA_V, Y_QD_ALT, Y_QD_T, Y_QD_V, Y_WQA_MAX, Y_WQA_MIN,
    Y_WQH_MAX, Y_WQH_MIN, Y_WRE_MAX, Y_WRE_MIN, Y_W_BOT, Y_W_MACH_AT, Y_W_T0, Y_W_T1, Y_W_TOP,
)
from lhvts.core.integrate.observer import alpha_deg
from lhvts.core.layout import MON_Q_CUT, Y_MA_CUT, Y_MD_CUT
from lhvts.core.layout import K_F2, K_SCRATCH, NMON, PLAIN_MAXIMA
from lhvts.core.layout import MON_ALPHA_T_RATE, MON_LOAD_NORMAL_RATE, MON_MARGIN_FALL
from lhvts.core.integrate.stability import stability_rates
from lhvts.core.layout import (
    I_WINDOW_PHASE, WPHASE_ASCENT, WPHASE_DESCENT, WP_ALT0, WP_IN_RUN, WP_M_MAX, WP_QA_MAX,
    WP_QA_MIN, WP_QH_MAX, WP_QH_MIN, WP_Q_MAX, WP_Q_MIN, WP_RE_MAX, WP_RE_MIN, WP_T0, W_M_MAX,
    W_Q_MAX, W_Q_MIN, Y_WM_MAX, Y_WPM_MAX, Y_WPQA_MAX, Y_WPQA_MIN, Y_WPQH_MAX,
    Y_WPQH_MIN, Y_WPQ_MAX, Y_WPQ_MIN, Y_WPRE_MAX, Y_WPRE_MIN, Y_WP_BOT, Y_WP_T0, Y_WP_T1,
    Y_WP_TOP, Y_WQ_MAX, Y_WQ_MIN,
)

NAN = float("nan")
FLOW_EPS_S = 1e-5        # forward-difference step of the rates along the flow (s)
MACH_Q_MIN_PA = 100.0    # Mach extremes count in the sensible atmosphere only (q >= 100 Pa)
Q_MONITOR_MIN_PA = 1.0   # the rates of q and Mach are monitored where q is at least this


@jit.kernel
def window_margin(alt_m, mach, P):
    """>= 0 inside the activation window (Mach above its minimum, altitude inside its band)."""
    return min(mach - P[P_WINDOW_MACH], P[P_WINDOW_ALT_MAX_M] - alt_m, alt_m - P[P_WINDOW_ALT_MIN_M])


@jit.kernel
def monitor_values(y, dy, aux, P, I, T, M, scratch, g, want):
    """Every monitor (layout MON_*) at state y with its full derivative dy and aux values, into
    g; scratch receives the state a FLOW_EPS_S along the flow. ``want``: -1 all, else the one
    needed (the design monitors are formed only for all or for one of them)."""
    for i in range(y.shape[0]):
        scratch[i] = y[i] + FLOW_EPS_S * dy[i]
    air = air_state(scratch, P, I, T)
    g[MON_Q_RATE] = (air[AIR_Q] - aux[X_Q_PA]) / FLOW_EPS_S
    g[MON_MACH_RATE] = (air[AIR_MACH] - aux[X_MACH]) / FLOW_EPS_S
    g[MON_WINDOW] = window_margin(aux[X_ALT_M], aux[X_MACH], P)
    g[MON_WINDOW_TOP] = aux[X_ALT_M] - P[P_WINDOW_ALT_MAX_M]
    g[MON_Q_CUT] = aux[X_Q_PA] - MACH_Q_MIN_PA
    if has_nose(P, I):               # the heat flux's rate (a nose radius is given)
        g[MON_HEAT_RATE] = (stagnation_heat_flux(air[AIR_RHO], air[AIR_VA], P, I) - aux[X_HEAT_FLUX]) / FLOW_EPS_S
    else:
        g[MON_HEAT_RATE] = NAN
    if want < 0 or MON_SPEED_RATE <= want <= MON_LOAD_NORMAL_RATE:      # the design maxima
        design_rates(y, dy, scratch, air, aux, FLOW_EPS_S, P, I, T, M, g, want)
    if want < 0 or want == MON_MARGIN_FALL or want == MON_ALPHA_T_RATE:
        stability_rates(y, aux, scratch, air, FLOW_EPS_S, P, I, T, M, g)


@jit.kernel
def monitors(y, dy, aux, P, I, T, M, K, g):
    """The monitors at a step's end from the integrator's derivative dy. With the paper's split
    turning scheme dy lacks the normal acceleration: it is put back first (into K[K_F2], free
    between steps). Where q is below Q_MONITOR_MIN_PA (the thin upper atmosphere) the rates are
    not formed (NaN): maxima below 1 Pa are not located, the step boundaries bound them; the
    crossings (window edges, window top, cut-off) are monitored everywhere."""
    if aux[X_Q_PA] < Q_MONITOR_MIN_PA:
        for k in range(NMON):
            g[k] = NAN
        g[MON_WINDOW] = window_margin(aux[X_ALT_M], aux[X_MACH], P)
        g[MON_WINDOW_TOP] = aux[X_ALT_M] - P[P_WINDOW_ALT_MAX_M]
        g[MON_Q_CUT] = aux[X_Q_PA] - MACH_Q_MIN_PA
        return
    if turning_split(I, M):
        true_rates(y, dy, P, I, T, M, K[K_F2])
        dy = K[K_F2]
    monitor_values(y, dy, aux, P, I, T, M, K[K_SCRATCH], g, -1)


@jit.kernel
def monitor_value(kind, y, dy, aux, P, I, T, M, K, g):
    """One monitor's value (for the locator; dy the full derivative)."""
    monitor_values(y, dy, aux, P, I, T, M, K[K_SCRATCH], g, kind)
    return g[kind]


@jit.inline
def keep_max(S, i_value, i_time, i_alt, value, t, alt_m):
    """S[i_value] = value (with its time and altitude) if value exceeds it (NaN: none yet)."""
    if not (value <= S[i_value]):
        S[i_value] = value
        S[i_time] = t
        S[i_alt] = alt_m


@jit.kernel
def candidate(t, aux, S):
    """A point of the trajectory: the running maxima (the plain maxima of the registry's
    LOCATED table, layout.PLAIN_MAXIMA: max q since the highest apogee, max heat flux; max Mach
    since the highest apogee; the design figures)."""
    alt = aux[X_ALT_M]
    for x, yv in PLAIN_MAXIMA:       # its value where > 0, then its time and altitude
        if aux[x] > 0.0:
            keep_max(S, yv, yv + 1, yv + 2, aux[x], t, alt)
    if aux[X_SOUND_MPS] > 0.0 and aux[X_Q_PA] >= MACH_Q_MIN_PA:
        mach_candidate(t, aux, S, 0.0)
    design_candidate(t, aux, S)


@jit.inline
def mach_candidate(t, aux, S, cut):
    """A point of the running max Mach since the highest apogee; ``cut`` 1 at a located crossing
    of the q = MACH_Q_MIN_PA threshold (a maximum there is the cut-off, not a peak)."""
    if aux[X_SOUND_MPS] > 0.0 and not (aux[X_MACH] <= S[Y_MD_V]):
        S[Y_MD_V] = aux[X_MACH]
        S[Y_MD_T] = t
        S[Y_MD_ALT] = aux[X_ALT_M]
        S[Y_MD_CUT] = cut


# ---- heating and flow quantities in the activation window

@jit.inline
def keep_range(W, i_min, i_max, value):
    """W[i_min], W[i_max]: the running min and max (NaN: none yet; a NaN value is skipped)."""
    if value == value:
        if not (value >= W[i_min]):
            W[i_min] = value
        if not (value <= W[i_max]):
            W[i_max] = value


@jit.kernel
def flow_values(y, aux, P, I):
    """(heat flux or NaN without a nose radius, q alpha in Pa deg, unit Reynolds number) at a
    point of the trajectory."""
    qh = aux[X_HEAT_FLUX] if has_nose(P, I) else NAN
    return (qh, aux[X_Q_PA] * alpha_deg(y, aux, P),
            unit_reynolds(aux[X_RHO], aux[X_VA_MPS], aux[X_TEMP_K]))


@jit.kernel
def track_window(W, qh, qa, re):
    """A point inside the open part of the window: its heat flux, q alpha and Reynolds number
    join the part's running extremes."""
    keep_range(W, W_QH_MIN, W_QH_MAX, qh)
    keep_range(W, W_QA_MIN, W_QA_MAX, qa)
    keep_range(W, W_RE_MIN, W_RE_MAX, re)


@jit.kernel
def track_point(W, y, aux, P, I):
    """track_window at the trajectory point (y, aux)."""
    qh, qa, re = flow_values(y, aux, P, I)
    track_window(W, qh, qa, re)
    keep_flow(W, W_Q_MIN, aux[X_Q_PA], aux[X_MACH])


@jit.kernel
def close_window(S, W, te, ae):
    """Close the open part of the window at (te, ae); keep it if it is the longest so far."""
    if W[W_IN_RUN] == 0.0:
        return
    if not (te - W[W_T0] <= S[Y_W_T1] - S[Y_W_T0]):      # longest contiguous part (NaN: first)
        S[Y_W_T0] = W[W_T0]
        S[Y_W_T1] = te
        S[Y_W_TOP] = max(W[W_ALT0], ae)
        S[Y_W_BOT] = min(W[W_ALT0], ae)
        S[Y_WQH_MIN] = W[W_QH_MIN]
        S[Y_WQH_MAX] = W[W_QH_MAX]
        S[Y_WQA_MIN] = W[W_QA_MIN]
        S[Y_WQA_MAX] = W[W_QA_MAX]
        S[Y_WRE_MIN] = W[W_RE_MIN]
        S[Y_WRE_MAX] = W[W_RE_MAX]
        S[Y_WQ_MIN] = W[W_Q_MIN]
        S[Y_WQ_MAX] = W[W_Q_MAX]
        S[Y_WM_MAX] = W[W_M_MAX]
    W[W_IN_RUN] = 0.0


@jit.kernel
def open_window(S, W, t, alt_m):
    W[W_IN_RUN] = 1.0
    W[W_T0] = t
    W[W_ALT0] = alt_m
    for i in (W_QH_MIN, W_QH_MAX, W_QA_MIN, W_QA_MAX, W_RE_MIN, W_RE_MAX, W_Q_MIN, W_Q_MAX,
              W_M_MAX):
        W[i] = NAN                   # the caller tracks the opening point where it has it


@jit.kernel
def restart_descent(t, aux, S, W, margin):
    """A new highest apogee at t: the maxima so far are the ascent's; the descent (its maxima,
    its window, the Mach at the window top) starts again here."""
    keep_max(S, Y_QA_V, Y_QA_T, Y_QA_ALT, S[Y_QD_V], S[Y_QD_T], S[Y_QD_ALT])
    if not (S[Y_MD_V] <= S[Y_MA_V]):
        for i in (Y_MA_V, Y_MA_T, Y_MA_ALT):
            S[i] = S[i - Y_MA_V + Y_MD_V]
        S[Y_MA_CUT] = S[Y_MD_CUT]
    for i in (Y_QD_V, Y_QD_T, Y_QD_ALT, Y_MD_V, Y_MD_T, Y_MD_ALT, Y_MD_CUT, Y_W_TOP, Y_W_BOT,
              Y_W_T0, Y_W_T1, Y_W_MACH_AT, Y_WQH_MIN, Y_WQH_MAX, Y_WQA_MIN, Y_WQA_MAX, Y_WRE_MIN,
              Y_WRE_MAX, Y_WQ_MIN, Y_WQ_MAX, Y_WM_MAX):
        S[i] = NAN
    design_restart(S)                              # the load factors' ascent and descent
    W[W_IN_RUN] = 0.0
    candidate(t, aux, S)
    if margin >= 0.0:
        open_window(S, W, t, aux[X_ALT_M])


@jit.kernel
def finish_extrema(t, aux, M, S, W):
    """The end of the flight: the open window part closes; without any apogee the whole flight
    was an ascent."""
    close_window(S, W, t, aux[X_ALT_M])
    close_phase(S, W, t, aux[X_ALT_M])
    if M[M_APOGEES] == 0.0:
        restart_descent(t, aux, S, W, -1.0)
        for i in (Y_QD_V, Y_QD_T, Y_QD_ALT, Y_MD_V, Y_MD_T, Y_MD_ALT, Y_MD_CUT):
            S[i] = NAN


# ---- the dynamic pressure and Mach extremes in the window, and the window of window.phase
# (I_WINDOW_PHASE: "ascent", before the first apogee, or "any", the whole flight) tracked
# beside the descent's with the same edges; "descent" tracks none (the descent's is the one)

@jit.inline
def keep_flow(W, o, q, mach):
    """W[o], W[o + 1]: the running min and max of q; W[o + 2]: the running max Mach (NaN
    values are skipped)."""
    keep_range(W, o, o + 1, q)
    if mach == mach and not (mach <= W[o + 2]):
        W[o + 2] = mach


@jit.inline
def phase_allowed(I, M):
    """The phase window may be open now: phase "any", or "ascent" before the first apogee."""
    ph = I[I_WINDOW_PHASE]
    return ph != WPHASE_DESCENT and (ph != WPHASE_ASCENT or M[M_APOGEES] == 0.0)


@jit.kernel
def open_phase(W, t, alt_m, I, M):
    """The phase window opens at (t, alt_m) where its phase allows it."""
    if not phase_allowed(I, M):
        return
    W[WP_IN_RUN] = 1.0
    W[WP_T0] = t
    W[WP_ALT0] = alt_m
    for i in range(WP_QH_MIN, WP_M_MAX + 1):
        W[i] = NAN


@jit.kernel
def close_phase(S, W, te, ae):
    """The phase window's open part closes at (te, ae); kept if it is the longest so far."""
    if W[WP_IN_RUN] == 0.0:
        return
    if not (te - W[WP_T0] <= S[Y_WP_T1] - S[Y_WP_T0]):
        S[Y_WP_T0] = W[WP_T0]
        S[Y_WP_T1] = te
        S[Y_WP_TOP] = max(W[WP_ALT0], ae)
        S[Y_WP_BOT] = min(W[WP_ALT0], ae)
        for k in range(WP_M_MAX - WP_QH_MIN + 1):      # the same order in W and S
            S[Y_WPQH_MIN + k] = W[WP_QH_MIN + k]
    W[WP_IN_RUN] = 0.0


@jit.kernel
def track_phase(W, y, aux, P, I):
    """A point inside the phase window's open part joins its running extremes."""
    if W[WP_IN_RUN] == 0.0:
        return
    qh, qa, re = flow_values(y, aux, P, I)
    keep_range(W, WP_QH_MIN, WP_QH_MAX, qh)
    keep_range(W, WP_QA_MIN, WP_QA_MAX, qa)
    keep_range(W, WP_RE_MIN, WP_RE_MAX, re)
    keep_flow(W, WP_Q_MIN, aux[X_Q_PA], aux[X_MACH])


@jit.kernel
def track_phase_values(W, qh, qa, re):
    """A located heat-flux maximum inside the phase window's open part (as track_window)."""
    keep_range(W, WP_QH_MIN, WP_QH_MAX, qh)
    keep_range(W, WP_QA_MIN, WP_QA_MAX, qa)
    keep_range(W, WP_RE_MIN, WP_RE_MAX, re)


@jit.kernel
def track_flow_point(W, in_descent, in_phase, q, mach):
    """A located extremum of q or Mach inside the window, (q, mach) there (NaN: none): they
    join the open parts' extremes (the descent's if ``in_descent``, the phase window's if
    ``in_phase``)."""
    if in_descent and W[W_IN_RUN] != 0.0:
        keep_flow(W, W_Q_MIN, q, mach)
    if in_phase and W[WP_IN_RUN] != 0.0:
        keep_flow(W, WP_Q_MIN, q, mach)


@jit.kernel
def phase_apogee(t, y, aux, P, I, M, S, W):
    """The first apogee at t: an "ascent" window's open part closes here for good."""
    if I[I_WINDOW_PHASE] == WPHASE_ASCENT and M[M_APOGEES] == 1.0:
        track_phase(W, y, aux, P, I)
        close_phase(S, W, t, aux[X_ALT_M])
