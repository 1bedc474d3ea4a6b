"""The steppers: one step of fixed-step RK4 (the paper's method) or of the adaptive
Dormand-Prince 5(4), both through the one right-hand side ``dynamics.evaluate``, plus the
paper's Eq. 10 that the RK4 turning manoeuvre applies between steps."""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.attitude import set_axis, unit
from lhvts.core.dynamics import evaluate, program_axis
from lhvts.core.environment import air_state, wind_at
from lhvts.core.guidance import project
from lhvts.core.layout import (
    B_X, B_Y, B_Z, DYN_PROGRAM, DYN_TURNING, FRAME_INERTIAL, FRAME_TRIM, GUIDE_NONE, GUIDE_ROUTINE,
    I_METHOD, I_N_XSTATE, I_RT_ELEV_ADDR, I_SCHEME, I_XS_ERR, METHOD_RK4, M_DYN, M_FRAME, M_GUIDE,
    NSTATE, P_ATOL, P_EARTH_OMEGA, P_RTOL, R_X, R_Y, SCHEME_PAPER, V_X, V_Y, V_Z,
)
from lhvts.core.layout import K_F2, K_F3, K_F4, K_F5, K_F6, K_F7, K_STAGE
from lhvts.core.propulsion import second_order_propellant
from lhvts.core.userfn import alpha_at

# Dormand & Prince (1980) RK5(4)7M coefficients (Hairer, Norsett, Wanner, Solving ODE I, Table 5.2)
A21 = 1 / 5
A31, A32 = 3 / 40, 9 / 40
A41, A42, A43 = 44 / 45, -56 / 15, 32 / 9
A51, A52, A53, A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
A61, A62, A63, A64, A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
B1, B3, B4, B5, B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
E1, E3, E4, E5, E6, E7 = (71 / 57600, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)
THETA_ATOL_FACTOR = 1e-6   # the axis angle's absolute tolerance is atol * this (rad)
ERR_DIVISOR = 5            # the error norm's mean-square divisor: the number of error terms of a
                           # flight in a plane (2 position, 2 velocity, the axis' angle); the
                           # out-of-plane terms add to the sum without raising it, so a flight
                           # whose out-of-plane errors vanish (equatorial) takes the planar steps
RK4_STEP_RHS = 3           # right-hand sides of one RK4 step past k1 = f(t, y), which is given
DOPRI_STEP_RHS = 6         # of one Dormand-Prince step: 5 stages past k1, then f(t + h, y_new)


@jit.inline
def step_rhs(I):
    """Right-hand-side calls of one step of the mission's method (f(t, y) given)."""
    return RK4_STEP_RHS if I[I_METHOD] == METHOD_RK4 else DOPRI_STEP_RHS


@jit.inline
def trial_rhs(I):
    """Right-hand-side calls of one step and f at its end: a locator's trial, a step re-taken
    shorter (the adaptive step's f(t + h, y_new) is its last stage, which the trial's own
    evaluation repeats with the aux values of the end)."""
    return step_rhs(I) + 1


@jit.inline
def axis_angle_x(y):
    """The angle of the axis from the inertial x axis (rad, 0..pi): the relative scale of the
    axis' error (the paper's |theta| in an equatorial flight)."""
    return math.atan2(math.sqrt(y[B_Y] * y[B_Y] + y[B_Z] * y[B_Z]), y[B_X])


@jit.kernel
def turning_split(I, M):
    """True when the paper's turning scheme applies: RK4 steps with only the axial
    acceleration, Eq. 10 after each step (not in the trim frame, not under an attitude
    command)."""
    return (int(M[M_DYN]) == DYN_TURNING and I[I_SCHEME] == SCHEME_PAPER
            and I[I_METHOD] == METHOD_RK4 and int(M[M_FRAME]) != FRAME_TRIM
            and M[M_GUIDE] == GUIDE_NONE)


@jit.kernel
def eq10(y_old, y_new, P, I, T, M):
    """Paper Eq. 10: turn the tangential (axial) velocity with the step's turn of the axis, in
    the frame whose normal components the turning model freezes (air-relative or inertial): the
    axial part u . b_old becomes u . b_old along b_new, the normal part stays."""
    air = int(M[M_FRAME]) != FRAME_INERTIAL     # air and weathercock: air-relative
    omega = P[P_EARTH_OMEGA] if air else 0.0
    o_x, o_y, o_z = unit(y_old[B_X], y_old[B_Y], y_old[B_Z])
    b_x, b_y, b_z = unit(y_new[B_X], y_new[B_Y], y_new[B_Z])
    wind_x, wind_y, wind_z = wind_at(y_new, P, I, T) if air else (0.0, 0.0, 0.0)
    w_x = -omega * y_new[R_Y] + wind_x  # omega x r, plus the wind: v_A = v_I - w
    w_y = omega * y_new[R_X] + wind_y
    w_z = wind_z
    u_x = y_new[V_X] - w_x
    u_y = y_new[V_Y] - w_y
    u_z = y_new[V_Z] - w_z
    u_axial = u_x * o_x + u_y * o_y + u_z * o_z
    y_new[V_X] = u_x - u_axial * o_x + u_axial * b_x + w_x
    y_new[V_Y] = u_y - u_axial * o_y + u_axial * b_y + w_y
    y_new[V_Z] = u_z - u_axial * o_z + u_axial * b_z + w_z


@jit.inline
def combine_slots(dst, y, scale, k1, K, c1, c2, c3, c4, c5, lo, hi):
    """dst = y + scale (c1 k1 + c2 K[K_F2] + c3 K[K_F3] + c4 K[K_F4] + c5 K[K_F5]) over the
    slots lo..hi-1, a zero coefficient's term left out (the coefficients are the methods'
    constants, so the compiler drops those terms), the sum taken left to right."""
    for i in range(lo, hi):
        acc = 0.0
        if c1 != 0.0:
            acc += c1 * k1[i]
        if c2 != 0.0:
            acc += c2 * K[K_F2, i]
        if c3 != 0.0:
            acc += c3 * K[K_F3, i]
        if c4 != 0.0:
            acc += c4 * K[K_F4, i]
        if c5 != 0.0:
            acc += c5 * K[K_F5, i]
        dst[i] = y[i] + scale * acc


@jit.inline
def combine(dst, y, scale, k1, K, c1, c2, c3, c4, c5, n):
    """``combine_slots`` over the first n slots of the state: the built-in ones in a loop of a
    length the compiler knows, then the extra and propellant states."""
    combine_slots(dst, y, scale, k1, K, c1, c2, c3, c4, c5, 0, NSTATE)
    combine_slots(dst, y, scale, k1, K, c1, c2, c3, c4, c5, NSTATE, n)


@jit.kernel
def rk4_step(t, y, h, k1, P, I, T, M, K, ynew, aux, split):
    """Classical RK4 from (t, y) with k1 = f(t, y) given; fills ynew."""
    n = y.shape[0]
    S = K_STAGE
    combine(K[S], y, h, k1, K, 0.5, 0.0, 0.0, 0.0, 0.0, n)
    evaluate(t + 0.5 * h, K[S], P, I, T, M, split, K[K_F2], aux)
    combine(K[S], y, h, k1, K, 0.0, 0.5, 0.0, 0.0, 0.0, n)
    evaluate(t + 0.5 * h, K[S], P, I, T, M, split, K[K_F3], aux)
    combine(K[S], y, h, k1, K, 0.0, 0.0, 1.0, 0.0, 0.0, n)
    evaluate(t + h, K[S], P, I, T, M, split, K[K_F4], aux)
    combine(ynew, y, h / 6.0, k1, K, 1.0, 2.0, 2.0, 1.0, 0.0, n)
    if split:
        eq10(y, ynew, P, I, T, M)


@jit.kernel
def dopri_step(t, y, h, k1, P, I, T, M, K, ynew, aux):
    """Dormand-Prince 5(4) from (t, y) with k1 given; fills ynew and K[K_F7] = f(t + h,
    ynew) (FSAL); returns the scaled RMS error norm (accept when <= 1): over the position,
    the velocity, the axis' angle and, under error control, a routine's extra states."""
    n = y.shape[0]
    S = K_STAGE                        # the stage state's row
    combine(K[S], y, h * A21, k1, K, 1.0, 0.0, 0.0, 0.0, 0.0, n)   # y + (h A21) k1
    second_order_propellant(h * A21, K[S], I, M)     # the only stage not exact for the flow
    evaluate(t + h / 5, K[S], P, I, T, M, False, K[K_F2], aux)
    combine(K[S], y, h, k1, K, A31, A32, 0.0, 0.0, 0.0, n)
    evaluate(t + 3 * h / 10, K[S], P, I, T, M, False, K[K_F3], aux)
    combine(K[S], y, h, k1, K, A41, A42, A43, 0.0, 0.0, n)
    evaluate(t + 4 * h / 5, K[S], P, I, T, M, False, K[K_F4], aux)
    combine(K[S], y, h, k1, K, A51, A52, A53, A54, 0.0, n)
    evaluate(t + 8 * h / 9, K[S], P, I, T, M, False, K[K_F5], aux)
    combine(K[S], y, h, k1, K, A61, A62, A63, A64, A65, n)
    evaluate(t + h, K[S], P, I, T, M, False, K[K_F6], aux)
    for i in range(NSTATE):            # B2 = 0; K[K_F6]'s term, past combine's rows, added here
        ynew[i] = y[i] + h * (B1 * k1[i] + B3 * K[K_F3, i] + B4 * K[K_F4, i] + B5 * K[K_F5, i]
                              + B6 * K[K_F6, i])
    for i in range(NSTATE, n):
        ynew[i] = y[i] + h * (B1 * k1[i] + B3 * K[K_F3, i] + B4 * K[K_F4, i] + B5 * K[K_F5, i]
                              + B6 * K[K_F6, i])
    evaluate(t + h, ynew, P, I, T, M, False, K[K_F7], aux)
    return error_norm(h, y, ynew, k1, K, P, I)


@jit.inline
def error_norm(h, y, ynew, k1, K, P, I):
    """The Dormand-Prince step's scaled RMS error norm (``dopri_step``)."""
    rtol = P[P_RTOL]
    atol = P[P_ATOL]
    acc = 0.0
    for i in range(B_X):               # position and velocity (the quadratures never steer)
        e = h * (E1 * k1[i] + E3 * K[K_F3, i] + E4 * K[K_F4, i] + E5 * K[K_F5, i] + E6 * K[K_F6, i]
                 + E7 * K[K_F7, i])
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        acc += (e / sc) ** 2
    eb = 0.0                           # the axis' error as one angle (rad): |delta b|
    for i in range(B_X, B_Z + 1):
        e = h * (E1 * k1[i] + E3 * K[K_F3, i] + E4 * K[K_F4, i] + E5 * K[K_F5, i] + E6 * K[K_F6, i]
                 + E7 * K[K_F7, i])
        eb += e * e
    sc = atol * THETA_ATOL_FACTOR + rtol * max(axis_angle_x(y), axis_angle_x(ynew))
    acc += eb / (sc * sc)
    nx = I[I_N_XSTATE]
    if I[I_XS_ERR] == 0 or nx == 0:
        return math.sqrt(acc / ERR_DIVISOR)
    for i in range(NSTATE, NSTATE + nx):   # a routine's extra states under error control (the
        e = h * (E1 * k1[i] + E3 * K[K_F3, i] + E4 * K[K_F4, i] + E5 * K[K_F5, i] + E6 * K[K_F6, i]
                 + E7 * K[K_F7, i])        # propellant states after them never steer)
        acc += (e / (atol + rtol * max(abs(y[i]), abs(ynew[i])))) ** 2
    return math.sqrt(acc / (ERR_DIVISOR + nx))


@jit.kernel
def step(t, y, h, k1, P, I, T, M, K, ynew, aux):
    """One step of the mission's method; returns the error norm (adaptive) or 0 (RK4). K is the
    (K_N, n) stage work array (rows K_*), n = NSTATE + I_N_XSTATE + I_N_STAGES the flight's state
    length."""
    if I[I_METHOD] == METHOD_RK4:
        rk4_step(t, y, h, k1, P, I, T, M, K, ynew, aux, turning_split(I, M))
        err = 0.0
    else:
        err = dopri_step(t, y, h, k1, P, I, T, M, K, ynew, aux)
    project_attitude(t + h, ynew, P, I, T, M, aux)
    return err


@jit.kernel
def project_attitude(t, y, P, I, T, M, aux):
    """An attitude that is a command, not an integral, set onto it at (t, y): the command an
    axis follows (guidance), or the pitch program's (the program model)."""
    if M[M_GUIDE] != GUIDE_NONE:     # an axis following its command is the command
        if M[M_GUIDE] == GUIDE_ROUTINE:          # an alpha routine's command, at (t, y)
            alpha_at(t, y, P, I, T, M, aux)
        project(t, y, P, I, T, M)
    elif int(M[M_DYN]) == DYN_PROGRAM and I[I_RT_ELEV_ADDR] == 0:
        b = program_axis(t, y, air_state(y, P, I, T), P, I, T)
        set_axis(y, b[0], b[1], b[2], b[3], b[4], b[5])
