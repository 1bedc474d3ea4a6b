"""The observer: output samples (one row of the time history, layout ``O_*``), the burnout
states and the plausibility warnings checked at every step. The summary's located figures are in
``extrema``; nothing in the summary is read from the output samples."""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.aerodynamics import aero_tables, flow_angles
from lhvts.core.atmosphere import top_altitude_m
from lhvts.core.attitude import axis, cross, sincos_deg
from lhvts.core.earth import G0_MPS2, earth_relative_velocity
from lhvts.core.environment import local_frame
from lhvts.core.position import lat_lon, range_of
from lhvts.core.fpa import gamma as fpa_gamma
from lhvts.core.heating import (
    has_nose, nose_wall_temperature_K, total_enthalpy, unit_reynolds,
)
from lhvts.core.layout import (
    B_ALT, B_DR, B_MACH, B_MASS, B_T, B_V, DYN_PROGRAM, DYN_RIGID, O_ALPHA_TOTAL, O_IT, O_MARGIN,
    O_SIDESLIP,
    O_ROLL_RATE, O_XCG, O_YAW_RATE, W_X, W_Y, W_Z, X_IT_KGM2, X_MARGIN_CAL, X_XCG_M, GUIDE_FLIGHT_PATH, HEAT_LOAD, I_ATMOSPHERE,
    I_N_DEVICES, I_N_STAGES, I_N_XSTATE, I_RT_ELEV_ADDR, MR_DEPLOY_T, MS_BURN_END_T, M_BOTTOM, M_DYN, M_GUIDE,
    M_GUIDE_CAPTURE, M_GUIDE_LIMITED, M_GUIDE_VALUE, NCOL, NSTATE, O_ALPHA, O_ALT, O_AXIS_AZ,
    O_BANK, O_CROSSRANGE, O_DOWNRANGE, O_DRAG, O_ELEV, O_FPA_A, O_FPA_I, O_H0, O_HEADING,
    O_HEAT_FLUX, O_HEAT_LOAD, O_LAT, O_LIFT, O_LOAD_AXIAL, O_LOAD_NORMAL, O_LON, O_MACH, O_MASS,
    O_PHASE, O_PITCH_RATE, O_PRESSURE, O_Q, O_Q_ALPHA, O_RE_UNIT, O_RHO, O_SOUND, O_SPEED_A,
    O_SPEED_I, O_STAGE, O_TEMP, O_THETA, O_THRUST, O_TIME, O_VEL_EAST, O_VEL_NORTH, O_VEL_UP, O_VX,
    O_VY, O_VZ, O_WALL_T, O_WIND_EAST, O_WIND_NORTH, O_X, O_Y, O_Z, PS_CL_ALPHA, P_EARTH_OMEGA,
    P_MAX_ALPHA_DEG,
    P_MAX_PITCH_RATE_DPS, P_START_AZ_DEG, RY_ALT, RY_Q, RY_T, RY_V, R_X, R_Y, R_Z, TAB_ALPHA,
    TAB_MACH, TAB_MACH_ALPHA, V_X, V_Y, V_Z, WARN_ALPHA, WARN_ALPHA_90, WARN_ATM_TOP,
    WARN_CL_SLOPE, WARN_ELEV_RATE, WARN_GUIDANCE_ALPHA, WARN_GUIDANCE_FPA, WARN_GUIDANCE_FPA_OFF,
    WARN_MACH, WARN_MACH_LOW, X_ALPHA, X_ALT_M, X_BANK, X_DRAG_N, X_F_AXIAL, X_F_NORMAL,
    X_GUIDE_SAT, X_HEAT_FLUX, X_LIFT_N, X_MACH, X_MASS_KG, X_PITCH_RATE, X_PRESSURE_PA, X_Q_PA,
    X_RHO, X_SOUND_MPS, X_TEMP_K, X_THRUST_N, X_USER_ELEV_RATE, X_VA_MPS, X_VA_X, X_VA_Y, X_VA_Z,
    X_VR_MPS, Y_DEPLOY_T, Y_WARN, burnout_y, device_m, device_y, stage_m, stage_p,
)
from lhvts.core.layout import (    # the air-breathing motors' columns
    I_N_ABQ, O_AB_AIR_FLOW, O_AB_FUEL_FLOW, O_AB_PHI, O_AB_STATE, O_NET_ACC, X_AB_AIR_FLOW,
    X_AB_FUEL_FLOW, X_AB_PHI, X_AB_STATE, X_NET_ACC,
)

from lhvts.core.tables import first_x1, first_x2, last_x1, last_x2

RAD = math.pi / 180.0
NAN = math.nan
CL_SLOPE_MAX_DEG = 15.0  # a linear lift slope beyond this angle of attack is a warning
FPA_OFF_TOL_RAD = 0.01 * RAD   # a flight_path_deg: hold this far from its command warns
TIME_TOL = 1e-9          # two instants closer than this are the same instant (s)
MACH_Q_MIN_PA = 100.0    # Mach extremes count in the sensible atmosphere only (q >= 100 Pa)
V_MIN_MPS = 1e-9         # below this speed a direction (alpha, flight-path angle) is undefined
ALPHA_LIMIT_TOL_RAD = 1e-9   # alpha beyond max_alpha_deg by more than this is a warning


@jit.inline
def asin_clamped_deg(x):
    return math.asin(max(-1.0, min(1.0, x))) / RAD


@jit.inline
def alpha_deg(y, aux, P):
    """The angle of attack (deg) the forces saw at this evaluation, nose above v_A positive
    (``aerodynamics.flow_angles``; formed here from the state's axis where the forces did not
    need it); NaN at rest in the air."""
    if aux[X_VA_MPS] > V_MIN_MPS:
        a = aux[X_ALPHA]
        if not (a == a):
            b_x, b_y, b_z, n_x, n_y, n_z = axis(y)
            a = flow_angles(aux[X_VA_X], aux[X_VA_Y], aux[X_VA_Z], aux[X_VA_MPS], b_x, b_y, b_z,
                            n_x, n_y, n_z, 0.0)[0]
        return a / RAD
    return NAN


@jit.inline
def azimuth_deg(e, n):
    """The azimuth (deg, from north clockwise, in [0, 360)) of a horizontal vector (east e,
    north n); NaN for the zero vector."""
    if e == 0.0 and n == 0.0:
        return NAN
    a = math.atan2(e, n) / RAD
    return a + 360.0 if a < 0.0 else a


@jit.inline
def elevation_deg(b_x, b_y, b_z, up_x, up_y, up_z, e_x, e_y, n_x, n_y, n_z, P):
    """The axis elevation above the local horizon (deg), measured over the top from the launch
    azimuth: in [-90, 90] while the axis' horizontal part points along the launch azimuth (a
    positive component), beyond 90 deg when it points back against it (the paper's pitch angle
    theta in the plane of the launch azimuth)."""
    u = b_x * up_x + b_y * up_y + b_z * up_z
    h_x = b_x - u * up_x
    h_y = b_y - u * up_y
    h_z = b_z - u * up_z
    hh = math.sqrt(h_x * h_x + h_y * h_y + h_z * h_z)
    sa, ca = sincos_deg(P[P_START_AZ_DEG])
    along = (h_x * e_x + h_y * e_y) * sa + (h_x * n_x + h_y * n_y + h_z * n_z) * ca
    return math.atan2(u, hh if along >= 0.0 else -hh) / RAD


@jit.kernel
def fill_row(t, y, aux, P, I, M, row):
    """One output sample (layout O_*) from the state and the aux values of f(t, y)."""
    omega = P[P_EARTH_OMEGA]
    _, _, sp, cp, so, co = local_frame(y, P)
    up_x, up_y, up_z = cp * co, cp * so, sp
    e_x, e_y = -so, co
    n_x, n_y, n_z = -sp * co, -sp * so, cp
    u_x, u_y, u_z = earth_relative_velocity(y, omega)
    u_east = u_x * e_x + u_y * e_y
    u_north = u_x * n_x + u_y * n_y + u_z * n_z
    u_up = u_x * up_x + u_y * up_y + u_z * up_z
    v_x, v_y, v_z = y[V_X], y[V_Y], y[V_Z]
    speed_I = math.sqrt(v_x * v_x + v_y * v_y + v_z * v_z)
    v_A = aux[X_VA_MPS]
    b_x, b_y, b_z, _, _, _ = axis(y)
    row[O_TIME] = t
    row[O_PHASE] = M[M_DYN]
    row[O_STAGE] = M[M_BOTTOM]
    row[O_X] = y[R_X]
    row[O_Y] = y[R_Y]
    row[O_Z] = y[R_Z]
    row[O_VX] = v_x
    row[O_VY] = v_y
    row[O_VZ] = v_z
    row[O_ALT] = aux[X_ALT_M]
    row[O_DOWNRANGE], row[O_CROSSRANGE] = range_of(y, t, P, I, M)
    lat, lon = lat_lon(y, t, P)
    row[O_LAT] = lat / RAD
    row[O_LON] = lon / RAD
    row[O_SPEED_I] = speed_I
    row[O_SPEED_A] = v_A
    row[O_VEL_EAST] = u_east
    row[O_VEL_NORTH] = u_north
    row[O_VEL_UP] = u_up
    row[O_HEADING] = azimuth_deg(u_east, u_north)
    row[O_FPA_I] = asin_clamped_deg(aux[X_VR_MPS] / speed_I) if speed_I > 0 else NAN
    u_E = math.sqrt(u_x * u_x + u_y * u_y + u_z * u_z)
    row[O_FPA_A] = asin_clamped_deg(u_up / u_E) if u_E > V_MIN_MPS else NAN
    row[O_ELEV] = elevation_deg(b_x, b_y, b_z, up_x, up_y, up_z, e_x, e_y, n_x, n_y, n_z, P)
    row[O_AXIS_AZ] = azimuth_deg(b_x * e_x + b_y * e_y, b_x * n_x + b_y * n_y + b_z * n_z)
    flow_columns(y, aux, P, row)
    row[O_BANK] = aux[X_BANK] / RAD
    row[O_MACH] = aux[X_MACH] if aux[X_SOUND_MPS] > 0 else NAN
    row[O_Q] = aux[X_Q_PA]
    row[O_MASS] = aux[X_MASS_KG]
    row[O_THRUST] = aux[X_THRUST_N]
    row[O_DRAG] = aux[X_DRAG_N]
    row[O_LIFT] = aux[X_LIFT_N]
    row[O_LOAD_AXIAL] = aux[X_F_AXIAL] / G0_MPS2
    row[O_LOAD_NORMAL] = aux[X_F_NORMAL] / G0_MPS2
    row[O_RHO] = aux[X_RHO]
    row[O_PRESSURE] = aux[X_PRESSURE_PA]
    row[O_TEMP] = aux[X_TEMP_K]
    row[O_SOUND] = aux[X_SOUND_MPS] if aux[X_SOUND_MPS] > 0 else NAN
    row[O_THETA] = math.atan2(b_y, b_x)
    # heating and flow quantities (heat flux and load, wall temperature: with a nose radius)
    if has_nose(P, I):
        row[O_HEAT_FLUX] = aux[X_HEAT_FLUX]
        row[O_HEAT_LOAD] = y[HEAT_LOAD]
    else:
        row[O_HEAT_FLUX] = NAN
        row[O_HEAT_LOAD] = NAN
    row[O_WALL_T] = nose_wall_temperature_K(row[O_HEAT_FLUX], P, I)
    row[O_H0] = total_enthalpy(aux[X_TEMP_K], v_A)
    row[O_RE_UNIT] = unit_reynolds(aux[X_RHO], v_A, aux[X_TEMP_K])
    row[O_Q_ALPHA] = aux[X_Q_PA] * alpha_deg(y, aux, P)
    row[O_PITCH_RATE] = aux[X_PITCH_RATE] / RAD
    # the wind at the vehicle: the Earth-relative velocity minus the air-relative one
    w_x, w_y, w_z = u_x - aux[X_VA_X], u_y - aux[X_VA_Y], u_z - aux[X_VA_Z]
    row[O_WIND_EAST] = w_x * e_x + w_y * e_y
    row[O_WIND_NORTH] = w_x * n_x + w_y * n_y + w_z * n_z
    rigid_columns(y, aux, M, row)
    airbreathing_columns(aux, I, row)
    for k in range(NSTATE, NSTATE + I[I_N_XSTATE]):   # a routine's extra states, after the
        row[NCOL + k - NSTATE] = y[k]                 # columns (the propellant states: no column)


@jit.inline
def airbreathing_columns(aux, I, row):
    """The air-breathing motors' columns (fuel and captured air flow, phi and state of the
    lowest ignited one, the net acceleration along v_A); NaN without such a motor."""
    ab = I[I_N_ABQ] > 0
    row[O_AB_FUEL_FLOW] = aux[X_AB_FUEL_FLOW] if ab else NAN
    row[O_AB_AIR_FLOW] = aux[X_AB_AIR_FLOW] if ab else NAN
    row[O_AB_PHI] = aux[X_AB_PHI] if ab else NAN
    row[O_AB_STATE] = aux[X_AB_STATE] if ab else NAN
    row[O_NET_ACC] = aux[X_NET_ACC] if ab else NAN


@jit.inline
def flow_columns(y, aux, P, row):
    """The flow angles in body axes (x along b, y along the right wing n, z along the bottom
    b x n), the unit air-relative velocity e = (u, v, w): alpha_total, the angle from v_A to b
    that the forces saw (``alpha_deg``, unsigned); sideslip = asin(v), out of the pitch plane
    (normal to n); alpha = atan2(w, u) in it, signed as the forces' alpha (nose above the flow
    positive), formed as atan2(sqrt(sin^2 alpha_total - v^2), cos alpha_total) so that
    cos(alpha_total) = cos(alpha) cos(sideslip) and, with v = 0, alpha is the forces' signed
    angle itself. NaN at rest in the air."""
    a = alpha_deg(y, aux, P) * RAD
    if not (a == a):
        row[O_ALPHA] = row[O_SIDESLIP] = row[O_ALPHA_TOTAL] = NAN
        return
    v_A = aux[X_VA_MPS]
    _, _, _, n_x, n_y, n_z = axis(y)
    v = (aux[X_VA_X] * n_x + aux[X_VA_Y] * n_y + aux[X_VA_Z] * n_z) / v_A
    s = math.sin(a)
    w2 = max(s * s - v * v, 0.0)
    plane = math.atan2(math.sqrt(w2), math.cos(a))
    row[O_ALPHA] = (plane if a >= 0.0 else -plane) / RAD
    row[O_SIDESLIP] = asin_clamped_deg(v)
    row[O_ALPHA_TOTAL] = abs(a) / RAD


@jit.inline
def rigid_columns(y, aux, M, row):
    """The rigid model's columns (mass properties, static margin, body rates about the axis
    and the bottom b x n; NaN in the point-mass models)."""
    if int(M[M_DYN]) != DYN_RIGID:
        row[O_XCG] = row[O_IT] = row[O_MARGIN] = row[O_ROLL_RATE] = row[O_YAW_RATE] = NAN
        return
    b_x, b_y, b_z, n_x, n_y, n_z = axis(y)
    d_x, d_y, d_z = cross(b_x, b_y, b_z, n_x, n_y, n_z)
    row[O_XCG] = aux[X_XCG_M]
    row[O_IT] = aux[X_IT_KGM2]
    row[O_MARGIN] = aux[X_MARGIN_CAL]
    row[O_ROLL_RATE] = (y[W_X] * b_x + y[W_Y] * b_y + y[W_Z] * b_z) / RAD
    row[O_YAW_RATE] = (y[W_X] * d_x + y[W_Y] * d_y + y[W_Z] * d_z) / RAD


@jit.inline
def alpha_matters(pb, P, tabs):
    """The configuration's forces depend on alpha (an alpha table or a lift slope); ``tabs``:
    its tables (``aerodynamics.aero_tables``)."""
    return (P[pb + PS_CL_ALPHA] != 0.0 or tabs[1] >= TAB_ALPHA or tabs[3] >= TAB_ALPHA
            or tabs[5] >= TAB_ALPHA)


@jit.kernel
def plausibility(y, aux, P, I, T, M, S):
    """Physical plausibility warnings at a step's end (bits in S[Y_WARN]): above the atmosphere
    model's top; where q >= 100 Pa: Mach beyond or below a CD/CL table, alpha beyond a table's
    alpha range, alpha beyond 90 deg, a linear lift slope used beyond 15 deg, alpha beyond
    max_alpha_deg while an attitude command turns at its pitch-rate limit; an elevation routine
    commanding more than the pitch-rate limit."""
    w = int(S[Y_WARN])
    if aux[X_ALT_M] > top_altitude_m(I[I_ATMOSPHERE]):
        w |= WARN_ATM_TOP
    if aux[X_GUIDE_SAT] > 0.5:                   # flight_path_deg: the hold flew at the limit
        w |= WARN_GUIDANCE_FPA
    if (int(M[M_GUIDE]) == GUIDE_FLIGHT_PATH and M[M_GUIDE_CAPTURE] == 0.0
            and M[M_GUIDE_LIMITED] == 0.0
            and abs(fpa_gamma(y, P) - M[M_GUIDE_VALUE] * RAD) > FPA_OFF_TOL_RAD):
        w |= WARN_GUIDANCE_FPA_OFF                # holding, but not the commanded angle
    if aux[X_Q_PA] >= MACH_Q_MIN_PA:
        bottom = int(M[M_BOTTOM])
        tabs = aero_tables(bottom, I, M)           # the configuration in force
        mach = aux[X_MACH]
        a = NAN
        if (M[M_GUIDE_LIMITED] != 0.0 and P[P_MAX_ALPHA_DEG] == P[P_MAX_ALPHA_DEG]
                and aux[X_VA_MPS] > V_MIN_MPS):      # an attitude command lagging at its limit
            lag = abs(alpha_deg(y, aux, P)) * RAD
            if lag > P[P_MAX_ALPHA_DEG] * RAD + ALPHA_LIMIT_TOL_RAD:
                w |= WARN_GUIDANCE_ALPHA
        if aux[X_VA_MPS] > V_MIN_MPS and alpha_matters(stage_p(bottom), P, tabs):
            a = abs(aux[X_ALPHA]) / RAD
            if a > 90.0:
                w |= WARN_ALPHA_90
            if a > CL_SLOPE_MAX_DEG and P[stage_p(bottom) + PS_CL_ALPHA] != 0.0:
                w |= WARN_CL_SLOPE
        for j in range(3):
            off = tabs[2 * j]
            kind = tabs[2 * j + 1]
            if kind == TAB_MACH or kind == TAB_MACH_ALPHA:
                lo = first_x2(T, off, 0) if kind == TAB_MACH_ALPHA else first_x1(T, off)
                hi = last_x2(T, off, 0) if kind == TAB_MACH_ALPHA else last_x1(T, off)
                if mach > hi:
                    w |= WARN_MACH
                if mach < lo:
                    w |= WARN_MACH_LOW
            if kind == TAB_ALPHA:
                if a == a and a > last_x1(T, off):
                    w |= WARN_ALPHA
            if kind == TAB_MACH_ALPHA:
                if a == a and a > last_x2(T, off, 1):
                    w |= WARN_ALPHA
    if (I[I_RT_ELEV_ADDR] != 0 and int(M[M_DYN]) == DYN_PROGRAM      # an elevation
            and abs(aux[X_USER_ELEV_RATE]) > P[P_MAX_PITCH_RATE_DPS]):  # routine beyond the limit
        w |= WARN_ELEV_RATE
    S[Y_WARN] = w


@jit.kernel
def record_burnouts(t, y, aux, P, I, M, S, row):
    """Burnout states (time, altitude, air speed, Mach, downrange, mass) of the motors whose
    burn ended by t and are not recorded yet."""
    for k in range(I[I_N_STAGES]):
        bb = burnout_y(k)
        if M[stage_m(k) + MS_BURN_END_T] <= t + TIME_TOL and not (S[bb + B_T] == S[bb + B_T]):
            fill_row(t, y, aux, P, I, M, row)
            S[bb + B_T] = t
            S[bb + B_ALT] = row[O_ALT]
            S[bb + B_V] = row[O_SPEED_A]
            S[bb + B_MACH] = row[O_MACH]
            S[bb + B_DR] = row[O_DOWNRANGE]
            S[bb + B_MASS] = row[O_MASS]


@jit.kernel
def record_deployments(t, y, aux, P, I, M, S, row):
    """Deployment states (time, altitude, air speed, dynamic pressure) of the recovery devices
    deployed by t and not recorded yet, and the first deployment."""
    for d in range(I[I_N_DEVICES]):
        t_d = M[device_m(I, d) + MR_DEPLOY_T]
        yb = device_y(I, d)
        if t_d == t_d and not (S[yb + RY_T] == S[yb + RY_T]):
            fill_row(t, y, aux, P, I, M, row)
            S[yb + RY_T] = t_d
            S[yb + RY_ALT] = row[O_ALT]
            S[yb + RY_V] = row[O_SPEED_A]
            S[yb + RY_Q] = row[O_Q]
            if not (S[Y_DEPLOY_T] <= t_d):
                S[Y_DEPLOY_T] = t_d
