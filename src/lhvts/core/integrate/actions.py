"""Action dispatch: what an event does when it fires (ignite, jettison, switch the dynamic
model, set the pitch rate or the axis elevation, set the turning frame, stop, start an attitude
command: alpha_deg:, alpha_schedule, flight_path_deg:; see ``guidance``; deploy or release a
recovery device, switch a stage's aerodynamic configuration). A new action is an ACT_ code in the
registry and a branch in ``do_actions``."""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core import guidance
from lhvts.core.integrate.events import arm_after
from lhvts.core.layout import (
    ACT_AERO_CONFIG, ACT_ALPHA_DEG, ACT_ALPHA_ROUTINE, ACT_ALPHA_SCHEDULE, ACT_BANK_DEG,
    ACT_BANK_SCHEDULE, ACT_DEPLOY, ACT_DYNAMICS, ACT_RELEASE, ACT_AFTER_RAIL,
    ACT_ELEVATION_DEG, ACT_FLIGHT_PATH_DEG, MR_RELEASE_T, M_GUIDE_T0, M_GUIDE_VALUE,
    ACT_IGNITE, ACT_JETTISON, ACT_PITCH_RATE_DPS, ACT_STOP, ACT_TURNING_FRAME, DYN_PROGRAM, DYN_RIGID,
    ACT_SPIN_RPS,
    GUIDE_ALPHA, GUIDE_FLIGHT_PATH, GUIDE_NONE, GUIDE_ROUTINE, IA_ARG, IA_KIND, IA_STAGE, IE_FIRST_ACTION,
    IE_N_ACTIONS, IR_ENABLED, IR_STAGE, IS_HAS_MOTOR, I_N_STAGES, I_PROP_Y, I_RT_ELEV_ADDR,
    I_SCHEDULE_AXIS,
    MR_DEPLOY_T, MS_AERO_CFG, MS_BURN_END_T, MS_IGNITION_T, M_BANK, M_BANK_T0, M_BOTTOM, M_DYN,
    M_FRAME, M_GUIDE, M_HELD, M_PITCH_RATE, M_RT_ALPHA_START, M_RT_ELEV_START, M_STOP, PA_VALUE,
    P_MAX_PITCH_RATE_DPS, ST_EMPTY, ST_OK, action_i, action_p, device_i, device_m,
    event_i, stage_i, stage_m,
)
from lhvts.core.layout import (    # the exhaustion of a motor's propellant (``exhaust``)
    ACT_EXHAUST, COND_BURNOUT, EV_PENDING, IE_COND, IE_STAGE, I_N_EVENTS, PE_DELAY_S, event_p,
)
from lhvts.core.attitude import set_axis, set_elevation
from lhvts.core.dynamics import program_axis
from lhvts.core.environment import air_state
from lhvts.core.phases import weathercock_align
from lhvts.core.rigidbody import rigid_start, spin
from lhvts.core.propulsion import burn_end, initial_propellant
from lhvts.core.airbreathing import ignite_engine, is_airbreathing
from lhvts.core.layout import ACT_SHUTDOWN

RAD = math.pi / 180.0


@jit.kernel
def program_start(t, y, P, I, T, M):
    """The program model starts at t: the axis at the pitch program's attitude, or (an
    elevation routine bound) at the routine's, set by the flight loop once f(t, y) is known
    (M_RT_ELEV_START, ``userfn.elevation_start``)."""
    if I[I_RT_ELEV_ADDR] != 0:
        M[M_RT_ELEV_START] = 1.0
    else:
        b = program_axis(t, y, air_state(y, P, I, T), P, I, T)
        set_axis(y, b[0], b[1], b[2], b[3], b[4], b[5])


@jit.kernel
def ignite(st, t, y, P, I, T, M, ev_state, ev_t):
    """Ignite stage st's motor (if attached, with a motor, not yet ignited): its propellant state
    at its value at ignition (``initial_propellant``); its ignition and burnout events become
    pending."""
    mb = stage_m(st)
    if (st >= int(M[M_BOTTOM]) and I[stage_i(st) + IS_HAS_MOTOR] != 0
            and not (M[mb + MS_IGNITION_T] == M[mb + MS_IGNITION_T])):
        M[mb + MS_IGNITION_T] = t
        y[I[I_PROP_Y] + st] = initial_propellant(st, P, I, T)
        M[mb + MS_BURN_END_T] = t + burn_end(st, P, I, T)
        if is_airbreathing(st, I):
            ignite_engine(st, M)
        arm_after(st, t, M[mb + MS_BURN_END_T], P, I, ev_state, ev_t)


@jit.kernel
def exhaust(st, t, P, I, M, ev_state, ev_t):
    """Stage st's propellant is exhausted at t (a located state event), or it is shut down
    (shutdown:): its burn ends now if it had not ended; its pending burnout events fire at t
    plus their delay."""
    mb = stage_m(st)
    if not (M[mb + MS_BURN_END_T] > t):
        return
    M[mb + MS_BURN_END_T] = t
    for e in range(I[I_N_EVENTS]):
        ie = event_i(I, e)
        if (ev_state[e] == EV_PENDING and I[ie + IE_COND] == COND_BURNOUT
                and I[ie + IE_STAGE] == st):
            ev_t[e] = t + P[event_p(I, e) + PE_DELAY_S]


@jit.kernel
def do_actions(e, t, y, P, I, T, M, ev_state, ev_t):
    """The actions of event e, in file order, at time t. Returns a status (ST_EMPTY when the
    last stage is jettisoned)."""
    status = ST_OK
    align = False                # a turning phase (re)starts: the weathercock axis goes to v_A
    ib = event_i(I, e)
    first = I[ib + IE_FIRST_ACTION]
    for a in range(first, first + I[ib + IE_N_ACTIONS]):
        ai = action_i(I, a)
        kind = I[ai + IA_KIND]
        st = I[ai + IA_STAGE]
        val = P[action_p(I, a) + PA_VALUE]
        if kind == ACT_IGNITE:
            ignite(st, t, y, P, I, T, M, ev_state, ev_t)
        elif kind == ACT_EXHAUST or kind == ACT_SHUTDOWN:   # the burn ends now
            exhaust(st, t, P, I, M, ev_state, ev_t)
        elif kind == ACT_JETTISON:
            if st >= int(M[M_BOTTOM]):
                M[M_BOTTOM] = st + 1.0
                if st + 1 >= I[I_N_STAGES]:
                    status = ST_EMPTY
        elif kind == ACT_DYNAMICS:
            if M[M_HELD] != 0.0:         # a vehicle held on its launcher is not released
                continue
            guidance.stop(M)
            before = M[M_DYN]
            M[M_DYN] = I[ai + IA_ARG]
            align = True
            if I[ai + IA_ARG] == DYN_RIGID:
                rigid_start(y, before, P, M)
            if I[ai + IA_ARG] == DYN_PROGRAM:
                program_start(t, y, P, I, T, M)
        elif kind == ACT_PITCH_RATE_DPS:
            align = align or M[M_GUIDE] != GUIDE_NONE   # a command ends
            guidance.stop(M)
            lim = P[P_MAX_PITCH_RATE_DPS]
            if lim == lim:               # the vehicle's limit bounds a commanded rate too
                val = max(-lim, min(lim, val))
            M[M_PITCH_RATE] = val * RAD
        elif kind == ACT_ELEVATION_DEG:
            guidance.stop(M)
            set_elevation(y, val, P)
        elif kind == ACT_ALPHA_DEG:
            guidance.start(GUIDE_ALPHA, val, t, y, P, I, T, M)
        elif kind == ACT_ALPHA_SCHEDULE:
            guidance.start(I[I_SCHEDULE_AXIS], 0.0, t, y, P, I, T, M)
        elif kind == ACT_ALPHA_ROUTINE:          # an alpha routine: started by the loop once
            guidance.start(GUIDE_ROUTINE, 0.0, t, y, P, I, T, M)   # its value at t is known
            M[M_RT_ALPHA_START] = 1.0
        elif kind == ACT_FLIGHT_PATH_DEG:        # the flight-path hold (guidance.hold_alpha)
            guidance.start(GUIDE_FLIGHT_PATH, val, t, y, P, I, T, M)
        elif kind == ACT_STOP:
            M[M_STOP] = 1.0
        elif kind == ACT_TURNING_FRAME:
            M[M_FRAME] = I[ai + IA_ARG]
            align = True
        elif kind == ACT_DEPLOY:                 # a recovery device opens
            deploy(I[ai + IA_ARG], t, I, M)
        elif kind == ACT_RELEASE:                # the device is cut away: no drag from t on
            mb = device_m(I, I[ai + IA_ARG])
            if not (M[mb + MR_RELEASE_T] == M[mb + MR_RELEASE_T]):
                M[mb + MR_RELEASE_T] = t
        elif kind == ACT_AFTER_RAIL:
            if M[M_HELD] == 0.0:
                after_rail(I[ai + IA_ARG], t, y, P, I, T, M)
                align = True
        elif kind == ACT_AERO_CONFIG:
            M[stage_m(st) + MS_AERO_CFG] = I[ai + IA_ARG]
        elif kind == ACT_BANK_DEG:               # the lift turned about v_A
            M[M_BANK] = val * RAD
            M[M_BANK_T0] = math.nan
        elif kind == ACT_BANK_SCHEDULE:          # the bank schedule, from now
            M[M_BANK_T0] = t
        elif kind == ACT_SPIN_RPS:               # the rigid body's roll rate (spin motors)
            spin(y, val, M)
    if align:
        weathercock_align(y, P, I, T, M)
    return status


@jit.kernel
def after_rail(model, t, y, P, I, T, M):
    """The implied switch at rail exit to ``dynamics.after_rail`` (turning or rigid). An
    attitude command given at this same instant (an explicit rail_exit event's alpha_deg:,
    flight_path_deg: ...) wins: it is started again under the new model (on the rail it only
    recorded its value); a command given earlier, on the rail, is replaced (the flight's event
    log notes it)."""
    keep = M[M_GUIDE] != GUIDE_NONE and M[M_GUIDE_T0] == t
    guide = int(M[M_GUIDE])
    value = M[M_GUIDE_VALUE]
    guidance.stop(M)
    before = M[M_DYN]
    M[M_DYN] = model
    if model == DYN_RIGID:
        rigid_start(y, before, P, M)
    if keep:
        guidance.start(guide, value, t, y, P, I, T, M)


@jit.kernel
def deploy(d, t, I, M):
    """Deploy recovery device d at t: only an enabled device, not deployed yet nor released, of
    an attached stage (a disabled device, or one jettisoned with its stage, does nothing)."""
    ib = device_i(I, d)
    mb = device_m(I, d)
    if (I[ib + IR_ENABLED] != 0 and I[ib + IR_STAGE] >= int(M[M_BOTTOM])
            and not (M[mb + MR_RELEASE_T] == M[mb + MR_RELEASE_T])
            and not (M[mb + MR_DEPLOY_T] == M[mb + MR_DEPLOY_T])):
        M[mb + MR_DEPLOY_T] = t
