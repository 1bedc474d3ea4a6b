"""User functions called from the flight kernel (docs/routines.md): a during-routine
is a C function compiled by numba (``numba.cfunc``) in the process that flies; its address is
written into I (``I_RT_*_ADDR``) by ``lhvts.routines.bind`` and called through it here. With
no routine the address is 0 and the call is skipped: the kernel, its ahead-of-time build and
its numba cache are the same for every mission, and a flight without routines computes what it
computed before.

The C signature of every routine: ``void f(double t, double *y, double *aux, double *p,
double *out)``: the state (layout NSTATE, then the extra states of a "states" routine,
``I_N_XSTATE`` of them), the aux values of this right-hand-side call (NX;
those computed so far), the routine's numeric parameters (in P) and its outputs (in aux).
"""

from __future__ import annotations

import math

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from lhvts.core import jit
from lhvts.core.attitude import cross, set_elevation, unit
from lhvts.core.environment import air_state, store_air
from lhvts.core.layout import (
    I_RT_ALPHA_ADDR, I_RT_ALPHA_P, I_RT_ELEV_ADDR, I_RT_ELEV_P,
    I_N_XSTATE, I_RT_FORCE_ADDR, I_RT_FORCE_FRAME, I_RT_FORCE_P, I_RT_RATE_ADDR, I_RT_RATE_P, I_RT_STATES_ADDR,
    I_RT_STATES_P, M_GUIDE_RATE, M_GUIDE_VALUE, M_RT_BAD, M_RT_BAD_T, M_RT_ELEV_START, M_T_MID,
    NSTATE, P_MAX_PITCH_RATE_DPS, RT_ALPHA, RT_ELEVATION, RT_STATES, X_TIME_S, X_T_MID,
    X_USER_ALPHA, X_USER_ALPHA_RATE,
    X_USER_ELEV, X_USER_ELEV_RATE, X_USER_F_A, X_USER_F_N, X_USER_RATE,
)

RAD = math.pi / 180.0


@intrinsic
def call_routine_into(typingctx, addr, t, y, aux, P, p_off, dy, out_off):
    """Call the C function at ``addr`` with (t, y, aux, P + p_off, dy + out_off)."""
    sig = types.void(types.int64, types.float64, y, aux, P, types.int64, dy, types.int64)

    def codegen(context, builder, signature, args):
        a, tt, ya, xa, pa, po, da, oo = args
        dbl = ir.DoubleType()
        fnty = ir.FunctionType(ir.VoidType(), [dbl] + [dbl.as_pointer()] * 4)
        fp = builder.inttoptr(a, fnty.as_pointer())
        y_ptr = context.make_array(signature.args[2])(context, builder, ya).data
        x_ptr = context.make_array(signature.args[3])(context, builder, xa).data
        p_ptr = context.make_array(signature.args[4])(context, builder, pa).data
        d_ptr = context.make_array(signature.args[6])(context, builder, da).data
        builder.call(fp, [tt, y_ptr, x_ptr, builder.gep(p_ptr, [po]), builder.gep(d_ptr, [oo])])
        return context.get_dummy_value()

    return sig, codegen


@jit.inline
def call_routine(addr, t, y, aux, P, p_off, out_off):
    """Call the C function at ``addr`` with (t, y, aux, P + p_off, aux + out_off): its outputs
    land in aux slots."""
    call_routine_into(addr, t, y, aux, P, p_off, aux, out_off)


@jit.inline
def check_outputs(hook, t, a, b, M):
    """A during-routine's outputs a, b: the first non-finite one marks its hook (RT_*) and the
    time in M, so that the flight names the routine instead of the failure it causes (a vehicle
    that never leaves the rail, a step size underflow)."""
    if not (math.isfinite(a) and math.isfinite(b)) and M[M_RT_BAD] == 0.0:
        M[M_RT_BAD] = hook
        M[M_RT_BAD_T] = t


@jit.inline
def extra_force(t, s, P, I, aux, mass, b_x, b_y, b_z, n_x, n_y, n_z, v_A_x, v_A_y, v_A_z, v_A,
                v_min):
    """The during-routine's extra force as a specific force (m/s^2, inertial axes): the
    routine returns (axial, normal) in N, in body axes (along the axis b and the body's top
    n x b) or air-relative axes (along v_A and the flow's top side n x v_A; body axes while
    |v_A| <= v_min)."""
    call_routine(I[I_RT_FORCE_ADDR], t, s, aux, P, I[I_RT_FORCE_P], X_USER_F_A)
    f_a = aux[X_USER_F_A]
    f_n = aux[X_USER_F_N]
    e_x, e_y, e_z = b_x, b_y, b_z
    if I[I_RT_FORCE_FRAME] == 1 and v_A > v_min:
        e_x = v_A_x / v_A
        e_y = v_A_y / v_A
        e_z = v_A_z / v_A
    c_x, c_y, c_z = cross(n_x, n_y, n_z, e_x, e_y, e_z)
    w_x, w_y, w_z = unit(c_x, c_y, c_z)
    return ((f_a * e_x + f_n * w_x) / mass, (f_a * e_y + f_n * w_y) / mass,
            (f_a * e_z + f_n * w_z) / mass)


@jit.inline
def pitch_rate(t, s, P, I, aux):
    """The during-routine's pitch-rate command (deg/s, nose up positive) in rad/s about the
    pitch axis n."""
    call_routine(I[I_RT_RATE_ADDR], t, s, aux, P, I[I_RT_RATE_P], X_USER_RATE)
    return aux[X_USER_RATE] * RAD


# ---- the attitude command as an angle: the axis elevation (hook "elevation", program model)

@jit.inline
def elevation_command(t, s, P, I, M, aux):
    """Call the elevation routine at (t, s): it writes the axis elevation above the local
    horizon (deg) and its time rate (deg/s) into aux[X_USER_ELEV], aux[X_USER_ELEV_RATE]; it
    sees aux[X_T_MID], the mid time of the integrator's interval (a piecewise-linear command's
    slope is that interval's, as the built-in pitch program's is)."""
    aux[X_T_MID] = M[M_T_MID]
    call_routine(I[I_RT_ELEV_ADDR], t, s, aux, P, I[I_RT_ELEV_P], X_USER_ELEV)
    check_outputs(RT_ELEVATION, t, aux[X_USER_ELEV], aux[X_USER_ELEV_RATE], M)


@jit.inline
def elevation_rate(t, s, P, I, M, aux):
    """The program model flying the routine's elevation: the elevation rate (rad/s) clipped to
    +-max_pitch_rate_dps when that limit is given (the axis then lags the command:
    WARN_ELEV_RATE); ``dynamics.phase_rates`` adds the local vertical's turn."""
    elevation_command(t, s, P, I, M, aux)
    rate = aux[X_USER_ELEV_RATE]
    lim = P[P_MAX_PITCH_RATE_DPS]
    if lim == lim:
        rate = max(-lim, min(lim, rate))
    return rate * RAD


@jit.kernel
def elevation_start(t, y, aux, P, I, M):
    """The program model started with an elevation routine bound (M_RT_ELEV_START, set by the
    action or the initial state): the axis set onto the routine's elevation at t (aux: the
    values of the last evaluation at t, before the actions)."""
    M[M_RT_ELEV_START] = 0.0
    elevation_command(t, y, P, I, M, aux)
    set_elevation(y, aux[X_USER_ELEV], P)


# ---- the attitude command as an angle: alpha (hook "alpha", held by core/guidance.py)

@jit.inline
def alpha_refresh(t, s, P, I, M, aux):
    """Call the alpha routine at (t, s): it writes the commanded angle of attack (deg, flight
    direction positive) and its time rate (deg/s) into aux[X_USER_ALPHA], aux[X_USER_ALPHA_RATE];
    guidance reads them as M[M_GUIDE_VALUE], M[M_GUIDE_RATE] (GUIDE_ROUTINE in
    ``guidance.alpha_command``)."""
    call_routine(I[I_RT_ALPHA_ADDR], t, s, aux, P, I[I_RT_ALPHA_P], X_USER_ALPHA)
    check_outputs(RT_ALPHA, t, aux[X_USER_ALPHA], aux[X_USER_ALPHA_RATE], M)
    M[M_GUIDE_VALUE] = aux[X_USER_ALPHA]
    M[M_GUIDE_RATE] = aux[X_USER_ALPHA_RATE]


@jit.kernel
def alpha_at(t, y, P, I, T, M, aux):
    """The alpha routine's command at (t, y) outside a right-hand-side call (before the axis is
    set onto the command: after a step, at an output sample, at a switch): the air state of
    (t, y) is stored into aux first, as the right-hand side does before calling it."""
    store_air(y, air_state(y, P, I, T), aux)
    aux[X_TIME_S] = t
    alpha_refresh(t, y, P, I, M, aux)
# ---------------------------------------------------------------------------------------------
# extra states (hook "states"), their derivatives into dy[NSTATE:]

@jit.inline
def extra_state_rates(t, s, P, I, M, aux, dy):
    """The states routine's derivatives of the extra states, into dy[NSTATE:] (it sees the
    whole state and every aux value of this right-hand-side call). Unbound (address 0: the
    arrays of ``compile_mission`` flown without ``routines.bind``) they stay constant."""
    if I[I_RT_STATES_ADDR] != 0:
        call_routine_into(I[I_RT_STATES_ADDR], t, s, aux, P, I[I_RT_STATES_P], dy, NSTATE)
        for k in range(NSTATE, NSTATE + I[I_N_XSTATE]):
            check_outputs(RT_STATES, t, dy[k], 0.0, M)
    else:
        for k in range(NSTATE, NSTATE + I[I_N_XSTATE]):
            dy[k] = 0.0
