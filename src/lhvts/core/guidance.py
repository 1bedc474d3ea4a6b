"""Built-in guidance: attitude commands (hold an angle of attack, follow an alpha schedule) turned
into the axis angle and its rate d(theta)/dt, under the vehicle's limits (docs/model.md,
"Guidance").

An attitude command fixes the axis angle theta_cmd(t, y) = psi_A + alpha_cmd, psi_A the direction
of the air-relative velocity v_A in the inertial frame, alpha_cmd (counter-clockwise, i.e. -dir
times the flight-direction alpha of the mission file) clipped to +-max_alpha_deg. Two modes
(``M_GUIDE_LIMITED``):

- following (0): the axis IS the command, algebraically: the right-hand side sees theta_cmd of
  its own (t, y) (``axis_angle``), so the translation is an ODE in (r, v) alone and the alpha of
  every output sample equals the command to rounding; the integrated theta is set back onto the
  command after every step (``project``). d(theta)/dt = d(psi_A)/dt + d(alpha_cmd)/dt, d(psi_A)/dt
  from the true accelerations (``phases.path_rate``, the trim frame's rate), for the
  pitch-rate column and the limit;
- turning at the limit (+-1): the command needs more than max_pitch_rate_dps (or the axis is
  away from it when the command starts): theta is integrated at d(theta)/dt = +-max until it
  reaches the command.

The switches are located on the integrator's step like a state event (the implied event
``guidance``, condition COND_GUIDANCE) on the switch function ``X_GUIDE_G`` of ``limiter``: the
step lands on the instant the limit is reached or the axis catches up, so the axis never turns
faster than the limit and never overshoots the command.

``limiter`` is the one place where a command becomes a rate under the limits; another attitude
command (a user routine giving theta_cmd and its rate) calls it the same way.
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.attitude import angle_about, axis, dot, path_rate, pitch_about, set_axis
from lhvts.core.environment import (
    AIR_ALT, AIR_MACH, AIR_SOUND, AIR_VA, AIR_VA_X, AIR_VA_Y, AIR_VA_Z, air_state,
    local_atmosphere,
)
from lhvts.core.fpa import axis_at as fpa_axis_at
from lhvts.core.fpa import gamma as fpa_gamma
from lhvts.core.fpa import gamma_rate as fpa_gamma_rate
from lhvts.core.fpa import solve as fpa_solve
from lhvts.core.layout import (
    DYN_RAMP, GUIDE_ALPHA, GUIDE_FLIGHT_PATH, GUIDE_NONE, GUIDE_ROUTINE,
    GUIDE_SCHEDULE_MACH, GUIDE_SCHEDULE_TIME, I_SCHEDULE_TAB, M_DYN, M_GUIDE,
    M_GUIDE_CAPTURE, M_GUIDE_LIMITED, M_GUIDE_RATE, M_GUIDE_T0, M_GUIDE_VALUE, M_T_MID,
    P_MAX_ALPHA_DEG, P_MAX_PITCH_RATE_DPS, R_X, R_Y, R_Z, V_X, V_Y, V_Z,
    X_GUIDE_CMD_RATE, X_GUIDE_FPA_G, X_GUIDE_G, X_GUIDE_SAT,
)
from lhvts.core.tables import interp1, slope1

RAD = math.pi / 180.0
V_MIN_MPS = 1e-6          # below this air speed the air-relative direction is undefined
CATCH_TOL_RAD = 1e-12     # an axis this close to the command at its start follows it at once
SOUND_EPS_S = 1e-5        # forward difference of the speed of sound along the climb rate (s)
G_IDLE = 1.0              # switch function without a command (never crosses 0)
FPA_DIFF_S = 1e-4         # flight_path_deg: forward difference of alpha* along the flow (s)


@jit.inline
def active(M):
    """A command is in force and the phase has a free axis (not on the rail)."""
    return M[M_GUIDE] != GUIDE_NONE and int(M[M_DYN]) != DYN_RAMP


@jit.inline
def following(M):
    """A command is in force and the axis follows it exactly."""
    return active(M) and M[M_GUIDE_LIMITED] == 0.0


@jit.kernel
def alpha_command(t, mach, P, I, T, M):
    """(alpha_cmd, its partial rate in time, its slope in Mach), flight-direction positive, in
    rad, rad/s, rad: the command of M_GUIDE clipped to +-max_alpha_deg (where clipped, the
    rates are 0)."""
    guide = int(M[M_GUIDE])
    a = 0.0
    a_t = 0.0
    a_m = 0.0
    if guide == GUIDE_ALPHA:
        a = M[M_GUIDE_VALUE] * RAD
    elif guide == GUIDE_SCHEDULE_TIME:
        tab = I[I_SCHEDULE_TAB]
        a = interp1(T, tab, t - M[M_GUIDE_T0]) * RAD
        a_t = slope1(T, tab, M[M_T_MID] - M[M_GUIDE_T0]) * RAD   # this interval's slope
    elif guide == GUIDE_SCHEDULE_MACH:
        tab = I[I_SCHEDULE_TAB]
        a = interp1(T, tab, mach) * RAD
        a_m = slope1(T, tab, mach) * RAD
    elif guide == GUIDE_ROUTINE:       # a during-routine's (``userfn.alpha_refresh``)
        a = M[M_GUIDE_VALUE] * RAD
        a_t = M[M_GUIDE_RATE] * RAD
    amax = P[P_MAX_ALPHA_DEG] * RAD
    if amax == amax and abs(a) > amax:
        a = amax if a > 0.0 else -amax
        a_t = 0.0
        a_m = 0.0
    return a, a_t, a_m


@jit.kernel
def command_alpha(t, s, mach, P, I, T, M):
    """alpha_cmd (rad, flight direction positive) of any command at (t, s): ``alpha_command``,
    or the flight-path hold's."""
    if int(M[M_GUIDE]) == GUIDE_FLIGHT_PATH:
        return hold_alpha(t, s, P, I, T, M)[0]
    return alpha_command(t, mach, P, I, T, M)[0]


@jit.kernel
def command_axis(t, s, air, P, I, T, M):
    """The commanded attitude (b, n) at (t, s): the axis alpha_cmd above v_A in the plane
    normal to the pitch axis n (``fpa.axis_at``)."""
    b_x, b_y, b_z, n_x, n_y, n_z = axis(s)
    a = command_alpha(t, s, air[AIR_MACH], P, I, T, M)
    return fpa_axis_at(a, air, n_x, n_y, n_z)


# --- the flight_path_deg: hold (alpha* from fpa.solve) ---------------------------------------
@jit.kernel
def hold_alpha(t, s, P, I, T, M):
    """flight_path_deg: (alpha_cmd in rad, flight direction positive; saturated 0/1): while
    capturing (M_GUIDE_CAPTURE +-1) the limit +-max_alpha_deg, then the alpha* of d(gamma)/dt = 0
    at (t, s) (``fpa.solve``)."""
    cap = M[M_GUIDE_CAPTURE]
    if cap != 0.0:
        return cap * P[P_MAX_ALPHA_DEG] * RAD, 0.0
    return fpa_solve(t, s, P, I, T, M)


@jit.kernel
def hold_rates(t, s, dy, P, I, T, M):
    """flight_path_deg: (alpha_cmd, d(alpha_cmd)/dt along the flow, capture switch function,
    saturated: the hold's alpha* at a limit, or a capture at the limit whose gamma does not
    turn toward the command). The rate of alpha* is a forward difference of the solve over
    FPA_DIFF_S along d(r, v)/dt = dy (s is moved there and back in place: no allocation in the
    kernel)."""
    a, sat = hold_alpha(t, s, P, I, T, M)
    cap = M[M_GUIDE_CAPTURE]
    if cap != 0.0:           # at the alpha limit, gamma not turning toward the command: saturated
        if M[M_GUIDE_LIMITED] == 0.0 and cap * fpa_gamma_rate(s, dy[V_X], dy[V_Y], dy[V_Z], P) <= 0.0:
            sat = 1.0
        return a, 0.0, cap * (M[M_GUIDE_VALUE] * RAD - fpa_gamma(s, P)), sat
    r_x, r_y, r_z, v_x, v_y, v_z = s[R_X], s[R_Y], s[R_Z], s[V_X], s[V_Y], s[V_Z]
    h = FPA_DIFF_S
    s[R_X] = r_x + h * dy[R_X]
    s[R_Y] = r_y + h * dy[R_Y]
    s[R_Z] = r_z + h * dy[R_Z]
    s[V_X] = v_x + h * dy[V_X]
    s[V_Y] = v_y + h * dy[V_Y]
    s[V_Z] = v_z + h * dy[V_Z]
    a2, _ = fpa_solve(t + h, s, P, I, T, M)
    s[R_X], s[R_Y], s[R_Z], s[V_X], s[V_Y], s[V_Z] = r_x, r_y, r_z, v_x, v_y, v_z
    return a, (a2 - a) / h, G_IDLE, sat
# --- end flight_path_deg: ------------------------------------------------------------------


@jit.kernel
def mach_rate(air, du_x, du_y, du_z, vr, P, I, T):
    """dMach/dt along the flow: d|v_A|/dt / a - Mach (da/dh) (dh/dt) / a, da/dh by a forward
    difference along the climb rate vr."""
    sound = air[AIR_SOUND]
    v_A = air[AIR_VA]
    if sound <= 0.0 or v_A <= V_MIN_MPS:
        return 0.0
    s2 = local_atmosphere(air[AIR_ALT] + vr * SOUND_EPS_S, P, I, T)[3]
    da_dt = (s2 - sound) / SOUND_EPS_S
    return (dot(air[AIR_VA_X], air[AIR_VA_Y], air[AIR_VA_Z], du_x, du_y, du_z) / (v_A * sound)
            - (v_A / sound) * da_dt / sound)


@jit.kernel
def limiter(delta, cmd_rate, P, M):
    """The pitch-rate limit on an attitude command: (rate about n, switch function g).

    ``delta`` the angle from the integrated axis to the commanded one about the pitch axis n and
    ``cmd_rate`` the command's rate about n along the flow (rad, rad/s, nose up positive).
    Following (M[M_GUIDE_LIMITED] = 0): the rate is the command's, g = max - |cmd_rate| (its
    downward zero: the limit is reached). Turning at the limit (M[M_GUIDE_LIMITED] = +-1): the
    rate is +-max, g = +-delta (its downward zero: the axis caught up). Without a limit
    (max_pitch_rate_dps NaN) the rate is the command's and g never crosses 0."""
    lim = P[P_MAX_PITCH_RATE_DPS] * RAD
    side = M[M_GUIDE_LIMITED]
    if side == 0.0:
        if not (lim == lim):
            return cmd_rate, G_IDLE
        return cmd_rate, lim - abs(cmd_rate)
    return side * lim, side * delta


@jit.kernel
def rates(t, s, air, vr, du_x, du_y, du_z, P, I, T, M, dy, aux):
    """The attitude's rates under the command in force (``limiter``: the body pitching about n),
    the command's own rate and the switch function into aux. ``du`` is d(v_A)/dt (from the true
    accelerations)."""
    if air[AIR_VA] <= V_MIN_MPS:                 # no air-relative direction: the axis holds
        pitch_about(s, 0.0, dy, aux)
        aux[X_GUIDE_CMD_RATE] = 0.0
        aux[X_GUIDE_G] = G_IDLE
        aux[X_GUIDE_FPA_G] = G_IDLE
        aux[X_GUIDE_SAT] = 0.0
        return
    cap_g = G_IDLE
    sat = 0.0
    if int(M[M_GUIDE]) == GUIDE_FLIGHT_PATH:                 # the flight-path hold (fpa)
        a, d_alpha, cap_g, sat = hold_rates(t, s, dy, P, I, T, M)
    else:
        a, a_t, a_m = alpha_command(t, air[AIR_MACH], P, I, T, M)
        d_alpha = a_t
        if a_m != 0.0:
            d_alpha += a_m * mach_rate(air, du_x, du_y, du_z, vr, P, I, T)
    b_x, b_y, b_z, n_x, n_y, n_z = axis(s)
    w_x, w_y, w_z = path_rate(air[AIR_VA_X], air[AIR_VA_Y], air[AIR_VA_Z], du_x, du_y, du_z)
    cmd_rate = dot(w_x, w_y, w_z, n_x, n_y, n_z) + d_alpha
    c_x, c_y, c_z, _, _, _ = fpa_axis_at(a, air, n_x, n_y, n_z)
    delta = angle_about(b_x, b_y, b_z, c_x, c_y, c_z, n_x, n_y, n_z)
    rate, g = limiter(delta, cmd_rate, P, M)
    pitch_about(s, rate, dy, aux)
    aux[X_GUIDE_CMD_RATE] = cmd_rate
    aux[X_GUIDE_G] = min(g, cap_g)        # flight_path_deg: the capture's end is a switch too
    aux[X_GUIDE_FPA_G] = cap_g
    aux[X_GUIDE_SAT] = sat


@jit.kernel
def project(t, y, P, I, T, M):
    """While following: the integrated attitude set onto the command at (t, y)."""
    if not following(M):
        return
    air = air_state(y, P, I, T)
    if air[AIR_VA] <= V_MIN_MPS:
        return
    b_x, b_y, b_z, n_x, n_y, n_z = command_axis(t, y, air, P, I, T, M)
    set_axis(y, b_x, b_y, b_z, n_x, n_y, n_z)


@jit.kernel
def start(guide, value, t, y, P, I, T, M):
    """An attitude command starts at t (an action): without a pitch-rate limit the axis goes to
    it at once (as elevation_deg: does); with one, it follows at once if it is on the command,
    else it turns toward it at the limit."""
    M[M_GUIDE] = guide
    M[M_GUIDE_VALUE] = value
    M[M_GUIDE_T0] = t
    M[M_GUIDE_LIMITED] = 0.0
    M[M_GUIDE_CAPTURE] = 0.0
    if guide == GUIDE_FLIGHT_PATH:     # away from the commanded gamma: capture it at the limit
        dg = value * RAD - fpa_gamma(y, P)
        if abs(dg) > CATCH_TOL_RAD:
            M[M_GUIDE_CAPTURE] = 1.0 if dg > 0.0 else -1.0
    if int(M[M_DYN]) == DYN_RAMP:
        return
    retarget(t, y, P, I, T, M)


@jit.kernel
def retarget(t, y, P, I, T, M):
    """The axis toward a command that starts (or jumps: the capture's end) at t: at once
    without a pitch-rate limit or when on it, else turning at the limit toward it."""
    air = air_state(y, P, I, T)
    if air[AIR_VA] <= V_MIN_MPS:
        return
    b_x, b_y, b_z, n_x, n_y, n_z = axis(y)
    c_x, c_y, c_z, m_x, m_y, m_z = command_axis(t, y, air, P, I, T, M)
    d = angle_about(b_x, b_y, b_z, c_x, c_y, c_z, n_x, n_y, n_z)
    lim = P[P_MAX_PITCH_RATE_DPS]
    if lim == lim and abs(d) > CATCH_TOL_RAD:
        M[M_GUIDE_LIMITED] = 1.0 if d > 0.0 else -1.0
    else:
        M[M_GUIDE_LIMITED] = 0.0
        set_axis(y, c_x, c_y, c_z, m_x, m_y, m_z)
@jit.kernel
def switch(t, y, aux, P, I, T, M):
    """The located switch at t: following -> turning at the limit (toward the command's rate),
    or turning -> following (the axis set exactly onto the command); flight_path_deg: the
    capture's end (gamma reached the command: the hold starts, the axis toward alpha*)."""
    if M[M_GUIDE_CAPTURE] != 0.0 and aux[X_GUIDE_FPA_G] <= aux[X_GUIDE_G]:
        M[M_GUIDE_CAPTURE] = 0.0
        retarget(t, y, P, I, T, M)
        return
    if M[M_GUIDE_LIMITED] == 0.0:
        M[M_GUIDE_LIMITED] = 1.0 if aux[X_GUIDE_CMD_RATE] > 0.0 else -1.0
    else:
        M[M_GUIDE_LIMITED] = 0.0
        project(t, y, P, I, T, M)


@jit.kernel
def stop(M):
    """Another attitude action or a dynamics: action replaces the command."""
    M[M_GUIDE] = GUIDE_NONE
    M[M_GUIDE_LIMITED] = 0.0
    M[M_GUIDE_CAPTURE] = 0.0
