"""Stage 4 of the right-hand side: the dynamic models (phases) of the paper in 3-D, each turning
the gravitational acceleration plus the specific force (a, inertial) into d(v_I)/dt and the
attitude's rates d(b)/dt, d(n)/dt (``attitude.turn``: the body's angular velocity w). The phase
in force is ``M[M_DYN]`` (DYN_*), switched by ``dynamics:`` actions.

- ramp (paper Eqs. 1, 2, 4-7): the Earth-relative velocity stays along the rail, which is fixed
  to the Earth (w = omega z); no backward sliding while thrust < axial weight, no motion while
  held on the launcher.
- turning (Eqs. 1-3, 10): the axis turns in the plane of the velocity and the axis with the
  normal acceleration, w = b x a_perp / u_axial, so both normal components of the velocity in
  body axes stay constant; the velocity is air-relative (FRAME_AIR: Earth-relative minus the
  wind), inertial (FRAME_INERTIAL), or the axis follows v_A at constant alpha (FRAME_TRIM, w the
  rate of v_A's direction). The weathercock frame (FRAME_WEATHERCOCK, the default) is the air
  frame started at alpha 0 (``weathercock_align`` turns the axis onto v_A when the phase
  starts): with no normal components to keep, the air frame's w = b x a_perp / u_axial is the
  trim frame's rate of v_A's direction, so the axis stays along v_A (an instantly
  weathercocking point mass, the bound of a stable rocket's wind response). With the paper's scheme (``split``) only the axial acceleration
  enters dv/dt and the integrator turns the axial velocity with the step's turn of the axis
  afterwards (Eq. 10, ``steppers.eq10``); the continuous form is its limit.
- free (Eqs. 8, 9): full point-mass dynamics, the axis pitching at a constant rate q about the
  pitch axis n (w = q n: n stays fixed in inertial space).
- program: as free, the axis at the table's elevation (and azimuth) in the local frame
  (``dynamics.program_axis``; the state's attitude is set onto it after every step).
- guided: any of turning, free, program under an attitude command (alpha_deg:,
  alpha_schedule): point-mass translation, the axis by ``guidance`` under the vehicle's limits.

A new phase is a function here with the same arguments, a DYN_ code in the registry, and a
branch in ``dynamics.phase_rates``.
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core import guidance
from lhvts.core.attitude import (
    axis, cross, dot, path_rate, pitch_about, rotate, set_axis, turn, unit,
)
from lhvts.core.environment import wind_at
from lhvts.core.layout import (
    B_X, B_Y, B_Z, DYN_TURNING, FRAME_INERTIAL, FRAME_TRIM, FRAME_WEATHERCOCK, GUIDE_NONE,
    M_DYN, M_FRAME, M_GUIDE, M_HELD, M_PITCH_RATE,
    N_X, N_Y, N_Z, P_EARTH_OMEGA, R_X, R_Y, V_X, V_Y, V_Z, X_FREE_CLIMB, X_PITCH_RATE, X_RAIL_ACC,
)

V_AXIAL_MIN_MPS = 1e-3   # turning: below this axial speed the axis does not turn
ALIGN_SIN_MIN = 1e-12    # weathercock: below this sine of the total alpha the axis is on v_A


@jit.inline
def translate(a_x, a_y, a_z, dy):
    """d(v_I)/dt = a: point-mass translation."""
    dy[V_X] = a_x
    dy[V_Y] = a_y
    dy[V_Z] = a_z


@jit.inline
def ramp(s, a_x, a_y, a_z, u_x, u_y, u_z, up_x, up_y, up_z, b_x, b_y, b_z, P, M, dy, aux):
    """On the rail: u_E = sdot b stays on the rail (which turns with the Earth at omega z), so
    du/dt = sddot b + sdot omega x b and dv/dt = du/dt + omega x v_I."""
    omega = P[P_EARTH_OMEGA]
    cor_x = -omega * s[V_Y]                        # omega x v_I
    cor_y = omega * s[V_X]
    sdot = u_x * b_x + u_y * b_y + u_z * b_z
    sdd = (a_x - cor_x) * b_x + (a_y - cor_y) * b_y + a_z * b_z
    aux[X_RAIL_ACC] = sdd
    aux[X_FREE_CLIMB] = (a_x - cor_x) * up_x + (a_y - cor_y) * up_y + a_z * up_z
    if M[M_HELD] != 0.0 or (sdot <= 0.0 and sdd < 0.0):   # resting: no backward slide
        sdd = 0.0
    dy[V_X] = sdd * b_x - sdot * omega * b_y + cor_x
    dy[V_Y] = sdd * b_y + sdot * omega * b_x + cor_y
    dy[V_Z] = sdd * b_z
    turn(s, 0.0, 0.0, omega, dy)
    aux[X_PITCH_RATE] = omega * s[N_Z]     # the rail turns with the Earth: its part about n


@jit.inline
def air_rate(s, a_x, a_y, a_z, dW_x, dW_y, dW_z, P):
    """d(v_A)/dt of a point mass with inertial acceleration a: a - omega x v_I - d(wind)/dt."""
    omega = P[P_EARTH_OMEGA]
    return a_x - (-omega * s[V_Y] + dW_x), a_y - (omega * s[V_X] + dW_y), a_z - dW_z


@jit.inline
def guided(t, s, a_x, a_y, a_z, air, vr, dW_x, dW_y, dW_z, P, I, T, M, dy, aux):
    """Any phase with an axis under an attitude command (``guidance``): point-mass translation
    (as free flight), the axis by the command under the limits."""
    translate(a_x, a_y, a_z, dy)
    du_x, du_y, du_z = air_rate(s, a_x, a_y, a_z, dW_x, dW_y, dW_z, P)
    guidance.rates(t, s, air, vr, du_x, du_y, du_z, P, I, T, M, dy, aux)


@jit.inline
def turning(s, a_x, a_y, a_z, v_A_x, v_A_y, v_A_z, dW_x, dW_y, dW_z, b_x, b_y, b_z, split, P,
            M, dy, aux):
    """The turning manoeuvre in the frame M[M_FRAME]: the air-relative velocity v_A (FRAME_AIR,
    FRAME_TRIM; its rate d(v_A)/dt = d(v_I)/dt - omega x v_I - d(wind)/dt) or the inertial one."""
    omega = P[P_EARTH_OMEGA]
    frame = int(M[M_FRAME])
    if frame == FRAME_INERTIAL:                    # inertial components frozen
        cor_x = cor_y = cor_z = 0.0
        t_x = s[V_X]
        t_y = s[V_Y]
        t_z = s[V_Z]
    else:                                          # air-relative components
        cor_x = -omega * s[V_Y] + dW_x
        cor_y = omega * s[V_X] + dW_y
        cor_z = dW_z
        t_x = v_A_x
        t_y = v_A_y
        t_z = v_A_z
    du_x = a_x - cor_x                             # d(v_A)/dt of a free point mass
    du_y = a_y - cor_y
    du_z = a_z - cor_z
    if frame == FRAME_TRIM:                        # trim: axis turns with u, alpha constant
        w_x, w_y, w_z = path_rate(t_x, t_y, t_z, du_x, du_y, du_z)
        turn(s, w_x, w_y, w_z, dy)
        aux[X_PITCH_RATE] = dot(w_x, w_y, w_z, s[N_X], s[N_Y], s[N_Z])
        translate(a_x, a_y, a_z, dy)
        return
    v_axial = t_x * b_x + t_y * b_y + t_z * b_z    # tangential (axial) component
    a_axial = du_x * b_x + du_y * b_y + du_z * b_z  # paper Eq. 1
    if abs(v_axial) > V_AXIAL_MIN_MPS:             # Eq. 3: w = b x a_perp / u_axial
        k = 1.0 / v_axial
        w_x, w_y, w_z = cross(b_x, b_y, b_z, du_x * k, du_y * k, du_z * k)
    else:
        w_x = w_y = w_z = 0.0
    turn(s, w_x, w_y, w_z, dy)
    aux[X_PITCH_RATE] = dot(w_x, w_y, w_z, s[N_X], s[N_Y], s[N_Z])
    if split:                                      # paper Eq. 4 with the normal part frozen (Eq. 2)
        dy[V_X] = a_axial * b_x + cor_x
        dy[V_Y] = a_axial * b_y + cor_y
        dy[V_Z] = a_axial * b_z + cor_z
    else:                                          # continuous limit of Eq. 10
        translate(a_x, a_y, a_z, dy)


@jit.inline
def free(s, a_x, a_y, a_z, M, dy, aux):
    """Free flight at the pitch rate M[M_PITCH_RATE]."""
    translate(a_x, a_y, a_z, dy)
    pitch_about(s, M[M_PITCH_RATE], dy, aux)


@jit.kernel
def true_rates(s, dy, P, I, T, M, out):
    """The full derivative from a derivative of the paper's split turning scheme, which drops
    the normal acceleration from d(v)/dt (Eq. 10 turns the velocity instead): that
    acceleration is d(b)/dt times the axial velocity (Eq. 3)."""
    for i in range(dy.shape[0]):
        out[i] = dy[i]
    if int(M[M_FRAME]) == FRAME_INERTIAL:
        t_x = s[V_X]
        t_y = s[V_Y]
        t_z = s[V_Z]
    else:
        omega = P[P_EARTH_OMEGA]
        w_x, w_y, w_z = wind_at(s, P, I, T)
        t_x = s[V_X] + omega * s[R_Y] - w_x
        t_y = s[V_Y] - omega * s[R_X] - w_y
        t_z = s[V_Z] - w_z
    v_axial = t_x * s[B_X] + t_y * s[B_Y] + t_z * s[B_Z]
    out[V_X] += dy[B_X] * v_axial
    out[V_Y] += dy[B_Y] * v_axial
    out[V_Z] += dy[B_Z] * v_axial


@jit.kernel
def weathercock_align(y, P, I, T, M):
    """A turning phase in the weathercock frame (not under an attitude command, not held)
    starts with the axis along the air-relative velocity v_A: (b, n) turned about b x v_A by
    the total angle of attack (n keeps its place relative to the plane of b and v_A). An axis
    already on v_A (still air at rail exit: within ALIGN_SIN_MIN) is left exactly as it is."""
    if (int(M[M_DYN]) != DYN_TURNING or int(M[M_FRAME]) != FRAME_WEATHERCOCK
            or M[M_GUIDE] != GUIDE_NONE or M[M_HELD] != 0.0):
        return
    omega = P[P_EARTH_OMEGA]
    w_x, w_y, w_z = wind_at(y, P, I, T)
    u_x, u_y, u_z = unit(y[V_X] + omega * y[R_Y] - w_x, y[V_Y] - omega * y[R_X] - w_y,
                         y[V_Z] - w_z)
    if u_x == 0.0 and u_y == 0.0 and u_z == 0.0:      # at rest in the air: nothing to follow
        return
    b_x, b_y, b_z, n_x, n_y, n_z = axis(y)
    k_x, k_y, k_z = cross(b_x, b_y, b_z, u_x, u_y, u_z)
    s = math.sqrt(k_x * k_x + k_y * k_y + k_z * k_z)
    c = dot(b_x, b_y, b_z, u_x, u_y, u_z)
    if s <= ALIGN_SIN_MIN:
        if c > 0.0:
            return
        k_x, k_y, k_z = n_x, n_y, n_z               # flying tail first: half a turn about n
    else:
        k_x, k_y, k_z = k_x / s, k_y / s, k_z / s
    ang = math.atan2(s, c)
    b_x, b_y, b_z = rotate(b_x, b_y, b_z, k_x, k_y, k_z, ang)
    n_x, n_y, n_z = rotate(n_x, n_y, n_z, k_x, k_y, k_z, ang)
    set_axis(y, b_x, b_y, b_z, n_x, n_y, n_z)
