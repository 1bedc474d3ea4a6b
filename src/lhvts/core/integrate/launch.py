"""The start of a flight: its initial mode and state (``start``), from the launch rail at the
site (``site_start``: position, attitude along the rail, the Earth's velocity) or from an
``[initial_state]``, and the speed a start can reach (``reachable_speed``). The flight loop
(``loop.run``) calls ``start`` once."""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.attitude import cross, elevation_axis, set_axis, sincos_deg, unit
from lhvts.core.earth import fall_speed, ground_altitude_m
from lhvts.core.environment import wind_vector
from lhvts.core.geodesy import geodetic_to_ecef
from lhvts.core.integrate.actions import program_start
from lhvts.core.phases import weathercock_align
from lhvts.core.rigidbody import rigid_initial
from lhvts.core.layout import (
    DYN_PROGRAM, DYN_RIGID, W_X, W_Y, W_Z, M_SPIN_RPS, MR_RELEASE_T, I_DYN0, I_FRAME, I_N_DEVICES,
    I_N_STAGES, I_N_XSTATE, I_START, I_XS_INIT_P, MR_DEPLOY_T, MS_AERO_CFG, MS_BURN_END_T,
    MS_IGNITION_T, M_BANK, M_BANK_T0, M_BOTTOM, M_DYN, M_FRAME, M_HELD, M_LAST_ANGLE, M_PITCH_RATE,
    M_RT_ALPHA_START, M_RT_ELEV_START, M_SITE_RHO, M_SITE_Z, M_TS_X, M_TS_Z, M_TT_X, M_TT_Y,
    M_TT_Z, M_TURNS, NSTATE, P_EARTH_A_M, P_EARTH_F, P_EARTH_GM, P_EARTH_OMEGA, P_START_ALT_M,
    P_START_AZ_DEG, P_START_ELEV_DEG, P_START_LAT_DEG, P_START_PITCH_DPS, P_START_VE_MPS,
    P_START_VN_MPS, P_START_VU_MPS, R_X, R_Y, R_Z, START_RAIL, V_X, V_Y, V_Z, device_m, stage_m,
)
from lhvts.core.layout import I_GRAVITY, M_SPEED_REACH, P_G0_MPS2    # the speed guard
from lhvts.core.layout import I_PROP_Y, PS_PROP_KG, stage_p      # the propellant states
from lhvts.core.layout import I_ABQ_Y, I_N_ABQ, MS_AB_IGN_LIMIT, MS_AB_STARTED, MS_AB_UNSTARTS
from lhvts.core.layout import MS_AB_NET_MIN, MS_AB_W_BEST, MS_AB_W_T0
from lhvts.core.propulsion import ideal_delta_v

RAD = math.pi / 180.0
NAN = math.nan


@jit.kernel
def start(P, I, T, M, y):
    """The initial mode and state (the launch site at (a + h0, 0): up = +x, east = +y). Returns
    whether the flight starts descending (an initial state going down)."""
    M[M_BOTTOM] = 0.0
    M[M_DYN] = I[I_DYN0]
    for k in range(I[I_N_XSTATE]):                # a routine's extra states' initial values
        y[NSTATE + k] = P[I[I_XS_INIT_P] + k]
    M[M_FRAME] = I[I_FRAME]
    M[M_PITCH_RATE] = P[P_START_PITCH_DPS] * RAD
    for k in range(I[I_N_STAGES]):
        y[I[I_PROP_Y] + k] = P[stage_p(k) + PS_PROP_KG]   # each stage's propellant, loaded
        M[stage_m(k) + MS_IGNITION_T] = NAN
        M[stage_m(k) + MS_BURN_END_T] = NAN
        M[stage_m(k) + MS_AERO_CFG] = 0.0         # each stage's own [stage.aero]
        M[stage_m(k) + MS_AB_STARTED] = 0.0       # an air-breathing motor: off, no unstart
        M[stage_m(k) + MS_AB_UNSTARTS] = 0.0
        M[stage_m(k) + MS_AB_IGN_LIMIT] = 0.0
        M[stage_m(k) + MS_AB_W_T0] = NAN              # no window part open, none closed
        M[stage_m(k) + MS_AB_W_BEST] = NAN
        M[stage_m(k) + MS_AB_NET_MIN] = NAN           # (the smallest net acceleration)
    for k in range(I[I_N_ABQ]):                   # its quadratures
        y[I[I_ABQ_Y] + k] = 0.0
    for d in range(I[I_N_DEVICES]):
        M[device_m(I, d) + MR_DEPLOY_T] = NAN     # no recovery device deployed
        M[device_m(I, d) + MR_RELEASE_T] = NAN    # nor released
    M[M_BANK] = 0.0
    M[M_BANK_T0] = NAN
    y[W_X] = y[W_Y] = y[W_Z] = 0.0                # no body rates until the rigid model starts
    M[M_SPIN_RPS] = NAN                           # no spin_rps: action yet
    site_start(P, I, T, M, y)
    M[M_SPEED_REACH] = reachable_speed(y, P, I, T)          # the speed guard's bound
    if I[I_START] == START_RAIL:
        M[M_HELD] = 1.0
        return False
    M[M_RT_ELEV_START] = 0.0
    M[M_RT_ALPHA_START] = 0.0
    if int(M[M_DYN]) == DYN_PROGRAM:
        program_start(0.0, y, P, I, T, M)
    weathercock_align(y, P, I, T, M)              # a turning start in the weathercock frame
    if int(M[M_DYN]) == DYN_RIGID:                # the initial body rates
        rigid_initial(y, P)
    return P[P_START_VU_MPS] < 0.0


@jit.kernel
def reachable_speed(y, P, I, T):
    """An upper bound of the inertial speed the flight can reach from its initial state y: its
    speed, plus the stages' ideal delta-v, plus the speed of a fall from the start to the ground
    (energy: sqrt(v^2 + 2 (U_start - U_ground)) <= v + the fall's speed, and thrust adds at most
    its delta-v to it)."""
    r = math.sqrt(y[R_X] * y[R_X] + y[R_Y] * y[R_Y] + y[R_Z] * y[R_Z])
    v = math.sqrt(y[V_X] * y[V_X] + y[V_Y] * y[V_Y] + y[V_Z] * y[V_Z])
    fall = fall_speed(r, P[P_START_ALT_M], I[I_GRAVITY], P[P_EARTH_GM], P[P_EARTH_A_M],
                      P[P_EARTH_F], P[P_G0_MPS2], ground_altitude_m(P, I))
    return v + ideal_delta_v(P, I, T) + fall


@jit.kernel
def site_start(P, I, T, M, y):
    """The initial position, velocity and attitude over the ellipsoid, and the site's constants
    in M (the rail's base, the launch azimuth's great circle). The inertial x axis passes through
    the site's meridian at t = 0: the site is at (rho, 0, z)."""
    a = P[P_EARTH_A_M]
    lat = P[P_START_LAT_DEG] * RAD
    sa, ca = sincos_deg(P[P_START_AZ_DEG])
    rho, _, z = geodetic_to_ecef(lat, 0.0, P[P_START_ALT_M], a, P[P_EARTH_F])
    M[M_SITE_RHO] = rho
    M[M_SITE_Z] = z
    sl = math.sin(lat)
    cl = math.cos(lat)
    u_x, u_y, u_z = cl, 0.0, sl                   # geodetic up, east, north at the site
    e_x, e_y, e_z = 0.0, 1.0, 0.0
    nn_x, nn_y, nn_z = -sl, 0.0, cl
    s_x, _, s_z = unit(rho, 0.0, z)
    M[M_TS_X] = s_x
    M[M_TS_Z] = s_z
    h_x = sa * e_x + ca * nn_x
    h_y = sa * e_y
    h_z = ca * nn_z
    k = h_x * s_x + h_z * s_z
    M[M_TT_X], M[M_TT_Y], M[M_TT_Z] = unit(h_x - k * s_x, h_y, h_z - k * s_z)
    M[M_TURNS] = 0.0
    M[M_LAST_ANGLE] = 0.0
    omega = P[P_EARTH_OMEGA]
    y[R_X] = rho
    y[R_Y] = 0.0
    y[R_Z] = z
    if I[I_START] == START_RAIL:
        y[V_X] = 0.0
        y[V_Y] = omega * rho
        y[V_Z] = 0.0
        b = elevation_axis(P[P_START_ELEV_DEG] * RAD, sa, ca, e_x, e_y, e_z, nn_x, nn_y, nn_z,
                           u_x, u_y, u_z)
        set_axis(y, b[0], b[1], b[2], b[3], b[4], b[5])
        return
    ve = P[P_START_VE_MPS]
    vn = P[P_START_VN_MPS]
    vu = P[P_START_VU_MPS]
    y[V_X] = ve * e_x + vn * nn_x + vu * u_x
    y[V_Y] = ve * e_y + omega * rho
    y[V_Z] = vn * nn_z + vu * u_z
    if P[P_START_ELEV_DEG] == P[P_START_ELEV_DEG]:
        b = elevation_axis(P[P_START_ELEV_DEG] * RAD, sa, ca, e_x, e_y, e_z, nn_x, nn_y, nn_z,
                           u_x, u_y, u_z)
        set_axis(y, b[0], b[1], b[2], b[3], b[4], b[5])
        return
    w_x, w_y, w_z = wind_vector(P[P_START_ALT_M], sl, cl, 0.0, 1.0, I, T)   # along v_A
    va_x = y[V_X] - w_x
    va_y = y[V_Y] - omega * rho - w_y
    va_z = y[V_Z] - w_z
    b = elevation_axis(0.5 * math.pi, sa, ca, e_x, e_y, e_z, nn_x, nn_y, nn_z, u_x, u_y, u_z)
    if va_x * va_x + va_y * va_y + va_z * va_z > 0.0:        # at rest: vertical
        b_x, b_y, b_z = unit(va_x, va_y, va_z)
        c_x, c_y, c_z = cross(b_x, b_y, b_z, u_x, u_y, u_z)
        if c_x * c_x + c_y * c_y + c_z * c_z > 1e-24:     # the right wing: b x up
            n_x, n_y, n_z = unit(c_x, c_y, c_z)
        else:                                             # vertical: the heading's
            n_x, n_y, n_z = b[3], b[4], b[5]
        set_axis(y, b_x, b_y, b_z, n_x, n_y, n_z)
        return
    set_axis(y, b[0], b[1], b[2], b[3], b[4], b[5])
