"""The flight loop: ``fly`` (one flight) and ``fly_batch`` (many, in parallel).

Each pass of the loop handles one instant t, then takes one step:

1. the instant: burnout states, a sample before the events if some are due, then the pending
   timed events fire (``actions.do_actions``), repeatedly, until none is due;
2. a new interval (after a breakpoint or an event): its end ``tb``, the earliest breakpoint
   (``next_breakpoint``: timed events, thrust tables and burn ends, pitch-program points, the
   RK4 output grid, max time), the motors' burning flags at its mid time, f(t, y), lift-off;
3. samples on the output grid and at every event instant (``observer``);
4. the end conditions (stop, max time, zero mass, never leaving the rail, step budget);
5. one step not past ``tb`` (``steppers``; adaptive steps retried until accepted), the state
   events over it located and the step truncated to the first (``events.detect``), dense
   samples inside it (adaptive), acceptance, and the located state events fire.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from lhvts.core.dynamics import evaluate, sample_air
from lhvts.core.integrate.actions import do_actions, set_axis_elevation
from lhvts.core.integrate.events import ROOT_TOL, arm_events, detect, event_g, is_state_event
from lhvts.core.integrate.observer import (
    TIME_TOL, close_window, fill_row, record_burnouts, track,
)
from lhvts.core.integrate.steppers import K_STAGE, step, turning_split
from lhvts.core.layout import (
    B_N, COND_APOGEE, COND_IMPACT, COND_LIFTOFF, COND_RAIL_EXIT, DYN_PROGRAM, DYN_RAMP, EV_ARMED,
    EV_DONE, EV_PENDING, I_DYN0, I_FRAME, I_MAX_STEPS, I_METHOD, I_N_EVENTS, I_N_STAGES,
    I_PROGRAM_TAB, I_START, I_WIND_TAB, IE_COND, M_BOTTOM, M_DYN, M_FRAME, M_HELD, M_NG,
    M_PITCH_RATE, M_STOP, M_T_MID, METHOD_RK4, MS_BURN_END_T, MS_BURNING, MS_IGNITION_T,
    MS_N, NCOL, NSTATE, NW, NX, NY_G, O_DOWNRANGE, O_MASS, O_ALT, O_TIME, O_VEL_EAST, O_VEL_UP,
    P_EARTH_A_M, P_EARTH_OMEGA, P_MAX_TIME_S, P_OUTPUT_STEP_S, P_START_ALT_M,
    P_START_ELEV_DEG, P_START_PITCH_DPS, P_START_VE_MPS, P_START_VU_MPS, P_STEP_S,
    P_WINDOW_ALT_MAX_M, P_DIRECTION, PE_DELAY_S, PE_VALUE, R_X, R_Y, ST_MASS, ST_MAXSTEPS,
    ST_HISTORY_FULL, ST_NONFINITE, ST_OK, ST_RAIL, ST_STEP, START_RAIL, THETA, V_X, V_Y, W_IN_RUN, W_PREV_ALT, W_PREV_T, WARN_RAIL, X_ALT_M,
    X_MASS_KG, X_RAIL_ACC, X_VA_MPS, Y_APO_ALT, Y_APO_DR, Y_APO_T, Y_F_ALT, Y_F_DR, Y_F_MASS,
    Y_F_T, Y_F_VE, Y_F_VU, Y_FAIL_CODE, Y_FAIL_PHASE, Y_FAIL_T, Y_IMP_DR, Y_IMP_T, Y_RAIL_T,
    Y_RAIL_V, Y_RHS, Y_STEPS, Y_WARN, event_i, event_p, stage_m,
)
from lhvts.core.earth import downrange_m
from lhvts.core.propulsion import next_breakpoint as propulsion_breakpoint
from lhvts.core.propulsion import set_burning_flags
from lhvts.core.tables import interp1, next_breakpoint1

RAD = math.pi / 180.0
NAN = math.nan
RAIL_SPEED_MIN_MPS = 15.0  # a rail exit slower than this is a plausibility warning
SAMPLE_CEILING_M = 120e3  # summary-only adaptive runs sample the output grid below this
HISTORY_ROWS_MAX = 2_000_000  # initial capacity cap of the history (it grows if needed)
STEP_GROWTH_MAX = 5.0    # adaptive step control: bounds of the step-size factor, safety factor
STEP_SHRINK_MIN = 0.2
STEP_SAFETY = 0.9
STEP_UNDERFLOW = 1e-12   # relative step below which the adaptive step cannot advance
V_REST_MPS = 1e-9        # on the rail, slower than this is at rest



@njit(cache=True, error_model="numpy", _nrt=False)
def start(P, I, T, M, y):
    """The initial mode and state (the launch site at (a + h0, 0): up = +x, east = +y). Returns
    whether the flight starts descending (an initial state going down)."""
    M[M_BOTTOM] = 0.0
    M[M_DYN] = I[I_DYN0]
    M[M_FRAME] = I[I_FRAME]
    M[M_PITCH_RATE] = -P[P_DIRECTION] * P[P_START_PITCH_DPS] * RAD
    for k in range(I[I_N_STAGES]):
        M[stage_m(k) + MS_IGNITION_T] = NAN
        M[stage_m(k) + MS_BURN_END_T] = NAN
    omega = P[P_EARTH_OMEGA]
    r0 = P[P_EARTH_A_M] + P[P_START_ALT_M]
    y[R_X] = r0
    y[R_Y] = 0.0
    if I[I_START] == START_RAIL:
        y[V_X] = 0.0
        y[V_Y] = omega * r0
        set_axis_elevation(y, P[P_START_ELEV_DEG], P)
        M[M_HELD] = 1.0
        return False
    y[V_X] = P[P_START_VU_MPS]
    y[V_Y] = P[P_START_VE_MPS] + omega * r0
    if P[P_START_ELEV_DEG] == P[P_START_ELEV_DEG]:
        set_axis_elevation(y, P[P_START_ELEV_DEG], P)
    else:                                         # along the air-relative velocity
        va_up = P[P_START_VU_MPS]
        va_east = P[P_START_VE_MPS]
        if I[I_WIND_TAB] >= 0:
            va_east -= interp1(T, I[I_WIND_TAB], P[P_START_ALT_M])
        if math.hypot(va_up, va_east) > 0.0:
            y[THETA] = math.atan2(va_east, va_up)
        else:
            y[THETA] = 0.0
    if int(M[M_DYN]) == DYN_PROGRAM:
        set_axis_elevation(y, interp1(T, I[I_PROGRAM_TAB], 0.0), P)
    return P[P_START_VU_MPS] < 0.0


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def fire_pending(t, y, P, I, T, M, ev_state, ev_t, log_t, log_e, nlog):
    """Fire every pending timed event due at t (and those their actions make due), in file
    order. Returns (events logged, status, whether any fired)."""
    status = ST_OK
    any_fired = False
    again = True
    while again:
        again = False
        for e in range(I[I_N_EVENTS]):
            if ev_state[e] == EV_PENDING and ev_t[e] <= t + TIME_TOL:
                ev_state[e] = EV_DONE
                log_t[nlog] = t
                log_e[nlog] = e
                nlog += 1
                again = True
                any_fired = True
                st = do_actions(e, t, y, P, I, T, M, ev_state, ev_t)
                if st != ST_OK:
                    status = st
    return nlog, status, any_fired


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def next_breakpoint(t, jout, P, I, T, M, ev_state, ev_t):
    """The end of the interval starting at t: the earliest pending timed event, propulsion
    breakpoint, pitch-program point, RK4 output-grid instant, or max time. Returns (tb, the
    next output index)."""
    tb = P[P_MAX_TIME_S]
    for e in range(I[I_N_EVENTS]):
        if ev_state[e] == EV_PENDING and ev_t[e] < tb:
            tb = ev_t[e]
    tb = propulsion_breakpoint(t, tb, P, I, T, M)
    if int(M[M_DYN]) == DYN_PROGRAM:
        tb = min(tb, next_breakpoint1(T, I[I_PROGRAM_TAB], t + TIME_TOL))
    if I[I_METHOD] == METHOD_RK4:
        outstep = P[P_OUTPUT_STEP_S]
        while jout * outstep <= t + TIME_TOL:
            jout += 1
        tb = min(tb, jout * outstep)
    return tb, jout


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def begin_interval(t, tb, h, y, k1, aux, P, I, T, M, ev_state):
    """Mode flags for the interval (t, tb) (mid time, burning motors), f(t, y) into k1, and
    lift-off when the thrust now exceeds the axial weight."""
    tm = 0.5 * (t + min(tb, t + h))
    M[M_T_MID] = tm
    set_burning_flags(tm, I, M)
    evaluate(t, y, P, I, T, M, turning_split(I, M), k1, aux)
    if M[M_HELD] != 0.0 and aux[X_RAIL_ACC] > 0.0:     # thrust exceeds the axial weight now
        M[M_HELD] = 0.0
        for e in range(I[I_N_EVENTS]):
            if I[event_i(I, e) + IE_COND] == COND_LIFTOFF:
                ev_state[e] = EV_DONE


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def end_status(t, status, aux, P, I, M, ev_state, nsteps):
    """(whether the flight ends at t, its status): an error, a stop action, max time, zero
    mass, a vehicle at rest on the rail with nothing left to happen, the step budget."""
    if status != ST_OK or M[M_STOP] != 0.0 or t >= P[P_MAX_TIME_S] - TIME_TOL:
        return True, status
    if aux[X_MASS_KG] <= 0.0:
        return True, ST_MASS
    if int(M[M_DYN]) == DYN_RAMP:
        idle = aux[X_VA_MPS] <= V_REST_MPS
        for k in range(I[I_N_STAGES]):
            mb = stage_m(k)
            if M[mb + MS_BURN_END_T] > t + TIME_TOL or M[mb + MS_BURNING] != 0.0:
                idle = False
        for e in range(I[I_N_EVENTS]):
            if ev_state[e] == EV_PENDING:
                idle = False
        if idle:
            return True, ST_RAIL
    if nsteps >= I[I_MAX_STEPS]:
        return True, ST_MAXSTEPS
    return False, status


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def attempt(t, h, tb, y, k1, P, I, T, M, K, ynew, aux_end):
    """One accepted step from t, not past tb (landing on it if it would be crossed); adaptive
    steps shrink until the error is accepted. Returns (length, error, landing, RHS calls,
    status)."""
    rk4 = I[I_METHOD] == METHOD_RK4
    nrhs = 0
    while True:
        hs = h
        landing = False
        if t + hs >= tb - TIME_TOL:
            hs = tb - t
            landing = True
        err = step(t, y, hs, k1, P, I, T, M, K, ynew, aux_end)
        nrhs += 3 if rk4 else 6
        if rk4 or err <= 1.0:
            return hs, err, landing, nrhs, ST_OK
        h = hs * max(STEP_SHRINK_MIN, STEP_SAFETY * err ** -0.2)
        if h < STEP_UNDERFLOW * max(1.0, abs(t)):
            return hs, err, False, nrhs, ST_STEP


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def next_step_size(hs, err):
    """The adaptive step after an accepted step of length hs with error norm err."""
    if err == 0.0:
        return hs * STEP_GROWTH_MAX
    return hs * min(STEP_GROWTH_MAX, max(STEP_SHRINK_MIN, STEP_SAFETY * err ** -0.2))


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def dense_samples(told, hs, jout, y, ynew, k1, f_end, record, rows, nrows, row, P, I, T, M, K,
                  aux, S, W, descent):
    """Adaptive steps: the output-grid samples inside (told, told + hs], from the cubic Hermite
    interpolant of (y, f) at the step's ends. Summary-only runs skip them where the whole step is
    above the sensible atmosphere (SAMPLE_CEILING_M, or the window top if higher): q and Mach
    extremes are below it. Returns (nrows, -1 if the history is full; jout; RHS calls)."""
    outstep = P[P_OUTPUT_STEP_S]
    nrhs = 0
    while jout * outstep <= told + TIME_TOL:
        jout += 1
    alt_lo = min(math.hypot(y[R_X], y[R_Y]), math.hypot(ynew[R_X], ynew[R_Y])) - P[P_EARTH_A_M]
    if not record and alt_lo > max(SAMPLE_CEILING_M, P[P_WINDOW_ALT_MAX_M]):
        while jout * outstep < told + hs - TIME_TOL:
            jout += 1
    ys = K[K_STAGE]
    while jout * outstep < told + hs - TIME_TOL:
        to = jout * outstep
        sfrac = (to - told) / hs
        h00 = (1 + 2 * sfrac) * (1 - sfrac) ** 2
        h10 = sfrac * (1 - sfrac) ** 2
        h01 = sfrac * sfrac * (3 - 2 * sfrac)
        h11 = sfrac * sfrac * (sfrac - 1)
        for i in range(NSTATE):
            ys[i] = h00 * y[i] + h10 * hs * k1[i] + h01 * ynew[i] + h11 * hs * f_end[i]
        if record:
            evaluate(to, ys, P, I, T, M, False, K[6], aux)
            nrhs += 1
        else:                    # the summary needs the air data only
            sample_air(ys, P, I, T, aux)
        nrows = observe(to, ys, aux, P, I, T, M, S, W, descent, record, rows, nrows, row)
        if nrows < 0:
            break
        jout += 1
    return nrows, jout, nrhs


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def fire_located(t, hs, truncated, y, aux, P, I, M, S, ev_state, ev_t, gprev, gnew, hloc,
                 descent):
    """After a step of length hs ending at t: the state events located in it become pending
    (apogee, impact, lift-off and rail exit recorded in the summary); the others keep g at the
    new state. Returns (whether any fired, descending)."""
    fired = False
    for e in range(I[I_N_EVENTS]):
        kind = I[event_i(I, e) + IE_COND]
        if ev_state[e] != EV_ARMED or not is_state_event(kind):
            continue
        if hloc[e] == hloc[e] and hloc[e] <= hs + ROOT_TOL:
            if kind == COND_APOGEE and not (S[Y_APO_T] == S[Y_APO_T]):
                S[Y_APO_T] = t
                S[Y_APO_ALT] = aux[X_ALT_M]
                S[Y_APO_DR] = downrange_m(y[R_X], y[R_Y], t, P)
                descent = True
            if kind == COND_IMPACT and not (S[Y_IMP_T] == S[Y_IMP_T]):
                S[Y_IMP_T] = t
                S[Y_IMP_DR] = downrange_m(y[R_X], y[R_Y], t, P)
            if kind == COND_LIFTOFF:
                M[M_HELD] = 0.0
            if kind == COND_RAIL_EXIT and not (S[Y_RAIL_T] == S[Y_RAIL_T]):
                S[Y_RAIL_T] = t
                S[Y_RAIL_V] = aux[X_VA_MPS]
                if aux[X_VA_MPS] < RAIL_SPEED_MIN_MPS:
                    S[Y_WARN] = int(S[Y_WARN]) | WARN_RAIL
            ev_state[e] = EV_PENDING
            ev_t[e] = t + P[event_p(I, e) + PE_DELAY_S]
            fired = True
        elif gnew[e] == gnew[e] and not truncated:
            gprev[e] = gnew[e]          # computed at this very state in the detection
        else:
            gprev[e] = event_g(kind, P[event_p(I, e) + PE_VALUE], t, y, aux, P)
    return fired, descent


@njit(cache=True, error_model="numpy", _nrt=False)
def finish(t, status, y, aux, P, I, M, S, W, row, nsteps, nrhs):
    """The summary's end: the open window part, the final state, the cost, the failure."""
    if W[W_IN_RUN] != 0.0:
        close_window(S, W, W[W_PREV_T], W[W_PREV_ALT])
    fill_row(t, y, aux, P, I, M, row)
    S[Y_F_T] = t
    S[Y_F_ALT] = row[O_ALT]
    S[Y_F_DR] = row[O_DOWNRANGE]
    S[Y_F_VE] = row[O_VEL_EAST]
    S[Y_F_VU] = row[O_VEL_UP]
    S[Y_F_MASS] = row[O_MASS]
    S[Y_STEPS] = nsteps
    S[Y_RHS] = nrhs
    if status == ST_OK and int(M[M_DYN]) == DYN_RAMP and I[I_START] == START_RAIL:
        status = ST_RAIL
    if status != ST_OK:
        S[Y_FAIL_T] = t
        S[Y_FAIL_CODE] = status
        S[Y_FAIL_PHASE] = M[M_DYN]
    return status


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def finite_state(y):
    for i in range(NSTATE):
        if not math.isfinite(y[i]):
            return False
    return True


@njit(cache=True, error_model="numpy", _nrt=False)
def initial_g(t, y, aux, P, I, gprev):
    """Every event function at the start (crossings are sign changes from there)."""
    for e in range(I[I_N_EVENTS]):
        gprev[e] = event_g(I[event_i(I, e) + IE_COND], P[event_p(I, e) + PE_VALUE], t, y, aux, P)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def any_due(t, I, ev_state, ev_t):
    for e in range(I[I_N_EVENTS]):
        if ev_state[e] == EV_PENDING and ev_t[e] <= t + TIME_TOL:
            return True
    return False


@njit(cache=True, error_model="numpy", _nrt=False)
def history_capacity(P, I, record):
    """Initial number of rows of the time history (it grows if needed)."""
    if not record:
        return 16
    n = int(P[P_MAX_TIME_S] / P[P_OUTPUT_STEP_S]) + 8 * (I[I_N_EVENTS] + I[I_N_STAGES]) + 64
    return min(n, HISTORY_ROWS_MAX)


@njit(cache=True, error_model="numpy")
def work_arrays(P, I, capacity):
    """The flight's arrays: mode, summary, window tracker, states, stages, aux values, one row,
    the history, the event log and the event work arrays."""
    ns = I[I_N_STAGES]
    ne = I[I_N_EVENTS]
    M = np.zeros(M_NG + ns * MS_N)                # the mode (layout M_*)
    S = np.full(NY_G + ns * B_N, NAN)             # the summary (layout Y_*, B_*)
    S[Y_WARN] = 0.0
    W = np.zeros(NW)                              # the window tracker (layout W_*)
    states = np.zeros((5, NSTATE))                # state, step end, event trial, f(t), f(t + h)
    K = np.zeros((K_STAGE + 1, NSTATE))           # stages of a step
    auxes = np.zeros((2, NX))                     # aux values at t and at the step's end
    row = np.zeros(NCOL)
    rows = np.empty((capacity, NCOL))
    log_t = np.full(ne + 1, NAN)                  # the event log: instant and event index
    log_e = np.full(ne + 1, -1)
    ev_state = np.zeros(ne, dtype=np.int64)      # EV_ARMED, EV_PENDING, EV_DONE
    ev = np.full((4, ne), NAN)                    # pending time, g before, g after, crossing
    return M, S, W, states, K, auxes, row, rows, log_t, log_e, ev_state, ev


@njit(cache=True, error_model="numpy")
def fly(P, I, T, record):
    """Fly one mission. Returns (status, summary S, rows[:n] if record, event log (t, index))."""
    capacity = history_capacity(P, I, record)
    while True:
        M, S, W, states, K, auxes, row, rows, log_t, log_e, ev_state, ev = work_arrays(P, I, capacity)
        status, nrows, nlog = run(P, I, T, record, M, S, W, states, K, auxes, row, rows, log_t,
                                  log_e, ev_state, ev)
        if status != ST_HISTORY_FULL:
            return status, S, rows[:nrows], log_t[:nlog], log_e[:nlog]
        capacity *= 2


@njit(cache=True, error_model="numpy", _nrt=False)
def run(P, I, T, record, M, S, W, states, K, auxes, row, rows, log_t, log_e, ev_state, ev):
    """The flight loop on the given work arrays (no allocation). Returns (status, rows, events
    logged); ST_HISTORY_FULL when the history needs more rows."""
    y, ynew, yev, k1, f_end = states[0], states[1], states[2], states[3], states[4]
    aux, aux_end = auxes[0], auxes[1]
    ev_t, gprev, gnew, hloc = ev[0], ev[1], ev[2], ev[3]
    nrows = 0
    nlog = 0
    rk4 = I[I_METHOD] == METHOD_RK4
    nsteps = 0
    nrhs = 0
    status = ST_OK
    descent = start(P, I, T, M, y)
    arm_events(P, I, ev_state, ev_t)
    t = 0.0
    h = P[P_STEP_S]
    tb = P[P_MAX_TIME_S]
    jout = 0                                      # next output index: t_out = jout * outstep
    k1_valid = False
    fired_any = True
    first = True
    while True:
        # 1. the instant t: burnout states and a pre-event sample, then the due timed events
        nrows, nlog, st, fired = instant(t, first, fired_any, y, aux, P, I, T, M, S, W, descent,
                                         record, rows, nrows, row, ev_state, ev_t, log_t, log_e,
                                         nlog)
        if nrows < 0:
            return ST_HISTORY_FULL, 0, 0
        if st != ST_OK:
            status = st
        if fired:
            k1_valid = False
        fired_any = False
        # 2. a new interval: its end, the flags of the coming interval, f(t, y)
        if not k1_valid:
            tb, jout = next_breakpoint(t, jout, P, I, T, M, ev_state, ev_t)
            begin_interval(t, tb, h, y, k1, aux, P, I, T, M, ev_state)
            nrhs += 1
            k1_valid = True
            if first:
                initial_g(t, y, aux, P, I, gprev)
        # 3. samples: on the output grid (RK4 lands on it) and at every event instant
        on_grid = rk4 and abs(t - (jout - 1) * P[P_OUTPUT_STEP_S]) <= TIME_TOL
        if first or on_grid or nlog > 0 and log_t[nlog - 1] == t:
            nrows = observe(t, y, aux, P, I, T, M, S, W, descent, record, rows, nrows, row)
            if nrows < 0:
                return ST_HISTORY_FULL, 0, 0
        first = False
        # 4. the end
        stop, status = end_status(t, status, aux, P, I, M, ev_state, nsteps)
        if stop:
            break
        # 5. one step, not past the next breakpoint, truncated at the first state event
        hs, h, landing, truncated, n, status = take_step(t, h, tb, y, ynew, yev, k1, f_end, K, aux,
                                                         aux_end, P, I, T, M, ev_state, gprev,
                                                         gnew, hloc)
        nrhs += n
        if status != ST_OK:
            if status == ST_MASS:
                t = t + hs
            break
        told = t
        if not rk4:
            nrows, jout, n = dense_samples(told, hs, jout, y, ynew, k1, f_end, record, rows, nrows,
                                           row, P, I, T, M, K, aux, S, W, descent)
            if nrows < 0:
                return ST_HISTORY_FULL, 0, 0
            nrhs += n
        # accept, then fire the located state events
        t = tb if landing else told + hs
        copy_into(y, ynew)
        copy_into(k1, f_end)
        copy_into(aux, aux_end)
        nsteps += 1
        fired, descent = fire_located(t, hs, truncated, y, aux, P, I, M, S, ev_state, ev_t, gprev,
                                      gnew, hloc, descent)
        fired_any = fired or landing
        if fired_any:
            k1_valid = False             # flags or tables change at a breakpoint or an event
    status = finish(t, status, y, aux, P, I, M, S, W, row, nsteps, nrhs)
    if record and (nrows == 0 or rows[nrows - 1, O_TIME] != t):
        if nrows >= rows.shape[0]:
            return ST_HISTORY_FULL, 0, 0
        copy_into(rows[nrows], row)
        nrows += 1
    return status, nrows, nlog


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def copy_into(dst, src):
    for i in range(dst.shape[0]):
        dst[i] = src[i]


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def take_step(t, h, tb, y, ynew, yev, k1, f_end, K, aux, aux_end, P, I, T, M, ev_state, gprev,
              gnew, hloc):
    """One step from t (``attempt``), f at its end, the mass and finiteness checks, and the
    state events over it: the step is truncated at the earliest located crossing. Returns
    (length, next step size, landing on tb, truncated, RHS calls, status)."""
    rk4 = I[I_METHOD] == METHOD_RK4
    hs, err, landing, nrhs, status = attempt(t, h, tb, y, k1, P, I, T, M, K, ynew, aux_end)
    if status != ST_OK:
        return hs, h, landing, False, nrhs, status
    if rk4:
        evaluate(t + hs, ynew, P, I, T, M, turning_split(I, M), f_end, aux_end)
        nrhs += 1
    else:
        copy_into(f_end, K[6])
        h = next_step_size(hs, err)
    if aux_end[X_MASS_KG] <= 0.0:
        return hs, h, landing, False, nrhs, ST_MASS
    if not finite_state(ynew):
        return hs, h, landing, False, nrhs, ST_NONFINITE
    hmin, n = detect(t, y, hs, ynew, k1, P, I, T, M, K, yev, aux, aux_end, ev_state, gprev, gnew,
                     hloc)
    nrhs += n
    truncated = hmin < math.inf and hmin < hs - ROOT_TOL
    if truncated:
        step(t, y, hmin, k1, P, I, T, M, K, yev, aux)
        copy_into(ynew, yev)
        hs = hmin
        evaluate(t + hs, ynew, P, I, T, M, turning_split(I, M), f_end, aux_end)
        nrhs += 4 if rk4 else 7
        landing = False
    return hs, h, landing, truncated, nrhs, ST_OK


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def instant(t, first, fired_any, y, aux, P, I, T, M, S, W, descent, record, rows, nrows, row,
            ev_state, ev_t, log_t, log_e, nlog):
    """The instant t before its step: burnout states, a sample before the events if some are
    due, then (after a breakpoint or an event) the due timed events fire. Returns (nrows, -1 if
    the history is full; nlog; status; whether any fired)."""
    if not first:
        due = any_due(t, I, ev_state, ev_t)
        record_burnouts(t, y, aux, P, I, M, S, row)
        if due:
            nrows = observe(t, y, aux, P, I, T, M, S, W, descent, record, rows, nrows, row)
    status = ST_OK
    fired = False
    if fired_any:
        nlog, status, fired = fire_pending(t, y, P, I, T, M, ev_state, ev_t, log_t, log_e, nlog)
    return nrows, nlog, status, fired


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def observe(t, y, aux, P, I, T, M, S, W, descent, record, rows, nrows, row):
    """One sample at t: the row, the summary and (recording) the history. Returns the number of
    rows, -1 if the history is full (the flight is then flown again with more room)."""
    fill_row(t, y, aux, P, I, M, row)
    track(row, S, W, descent, I, P, T, M)
    if record:
        if nrows >= rows.shape[0]:
            return -1
        copy_into(rows[nrows], row)
        nrows += 1
    return nrows


@njit(cache=True, parallel=True, error_model="numpy")
def fly_batch(Pmat, I, T):
    """Many flights of one mission structure, one row of P each (Monte Carlo, sweeps, sizing)."""
    n = Pmat.shape[0]
    ns = I[I_N_STAGES]
    S_all = np.empty((n, NY_G + ns * B_N))
    status = np.empty(n, dtype=np.int64)
    for i in prange(n):
        st, S, rows, lt, le = fly(Pmat[i], I, T, False)
        S_all[i] = S
        status[i] = st
    return status, S_all
