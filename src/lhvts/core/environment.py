"""Stage 1 of the right-hand side: the environment at the vehicle (position over the ellipsoid,
atmosphere, wind, air-relative velocity, and the wind's rate of change along the flight for the
air-relative turning frames). Gravity is ``earth.gravity_vector``.

Frames (docs/frames.md): inertial Earth-centred, z along the rotation axis, x through the launch
meridian at t = 0. The local frame at the vehicle is geodetic: up the ellipsoid's normal through
it, east and north. Velocities: ``v_I`` inertial (the state), ``u_E`` Earth-relative
(v_I - omega x r), ``v_A`` air-relative (u_E - wind). The wind blows east and north (tables vs
altitude).

``air_state`` returns a tuple; the ``AIR_*`` constants name its entries.
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.atmosphere import atmosphere_state
from lhvts.core.earth import earth_relative_velocity
from lhvts.core.geodesy import geodetic_frame_n
from lhvts.core.layout import (
    I_ATM_DT_TAB, I_ATM_LNR_TAB, I_ATMOSPHERE, I_WIND_N_TAB, I_WIND_TAB, P_DENSITY_SCALE,
    P_EARTH_A_M, P_EARTH_F, P_TEMPERATURE_OFFSET_K,
    P_EARTH_OMEGA, P_RHO0, P_SCALE_HEIGHT_M, R_X, R_Y, R_Z, V_X, V_Y, V_Z, X_ALT_M, X_MACH,
    X_PRESSURE_PA, X_Q_PA, X_RHO, X_SOUND_MPS, X_TEMP_K, X_VA_MPS, X_VA_X, X_VA_Y, X_VA_Z, X_VR_MPS,
)
from lhvts.core.tables import interp1, slope1

# entries of the air_state tuple
AIR_R, AIR_UP_X, AIR_UP_Y, AIR_UP_Z, AIR_ALT, AIR_TEMP, AIR_PRES, AIR_RHO, AIR_SOUND = range(9)
AIR_UE_X, AIR_UE_Y, AIR_UE_Z, AIR_VA_X, AIR_VA_Y, AIR_VA_Z, AIR_VA, AIR_MACH, AIR_Q = range(9, 18)


@jit.inline
def local_frame(s, P):
    """(|r|, geodetic altitude, sin lat, cos lat, sin lon, cos lon) of state s, the longitude
    the inertial one (from x); one Bowring iteration (``geodesy.geodetic_frame_n``: the altitude
    to nanometres, the up direction to 1e-9 rad)."""
    r_x = s[R_X]
    r_y = s[R_Y]
    r_z = s[R_Z]
    r_m = math.sqrt(r_x * r_x + r_y * r_y + r_z * r_z)
    h, sp, cp, so, co = geodetic_frame_n(r_x, r_y, r_z, P[P_EARTH_A_M], P[P_EARTH_F], 1)
    return r_m, h, sp, cp, so, co


@jit.inline
def wind_vector(alt_m, sp, cp, so, co, I, T):
    """The wind (inertial components) at altitude alt_m where the local frame has the sines
    and cosines (sp, cp) of the latitude and (so, co) of the longitude."""
    w_e = interp1(T, I[I_WIND_TAB], alt_m) if I[I_WIND_TAB] >= 0 else 0.0
    w_n = interp1(T, I[I_WIND_N_TAB], alt_m) if I[I_WIND_N_TAB] >= 0 else 0.0
    return (-so * w_e - sp * co * w_n, co * w_e - sp * so * w_n, cp * w_n)


@jit.inline
def has_wind(I):
    return I[I_WIND_TAB] >= 0 or I[I_WIND_N_TAB] >= 0


@jit.inline
def local_atmosphere(alt_m, P, I, T):
    """(temperature_K, pressure_Pa, density_kgpm3, sound_mps) at alt_m: the standard model,
    corrected by a sounding's or NRLMSISE-00's tables where the mission has them
    (``core.soundatm``: T + dT, p r, rho r T / (T + dT), a sqrt((T + dT) / T)), then dispersed
    (``environment.density_scale``, ``temperature_offset_K``)."""
    t, p, rho, a = atmosphere_state(I[I_ATMOSPHERE], alt_m, P[P_RHO0], P[P_SCALE_HEIGHT_M])
    if t <= 0.0:
        return t, p, rho, a
    if I[I_ATM_DT_TAB] >= 0:
        t2 = t + interp1(T, I[I_ATM_DT_TAB], alt_m)
        r = math.exp(interp1(T, I[I_ATM_LNR_TAB], alt_m))
        p, rho, a, t = p * r, rho * r * t / t2, a * math.sqrt(t2 / t), t2
    # the dispersion: density x scale at the temperature, temperature + offset at the pressure
    t3 = t + P[P_TEMPERATURE_OFFSET_K]
    scale = P[P_DENSITY_SCALE]
    return t3, p * scale, rho * (scale * (t / t3)), a * math.sqrt(t3 / t)   # exact at 1, 0


@jit.inline
def air_state(s, P, I, T):
    """The environment at state s: the tuple (|r|, geodetic up (3), altitude_m, temperature_K,
    pressure_Pa, density_kgpm3, sound_mps, u_E (3), v_A (3), |v_A|, Mach, q_Pa) (``AIR_*``)."""
    r_m, alt_m, sp, cp, so, co = local_frame(s, P)
    up_x = cp * co
    up_y = cp * so
    up_z = sp
    temp_K, pres_Pa, rho, sound_mps = local_atmosphere(alt_m, P, I, T)
    u_E_x, u_E_y, u_E_z = earth_relative_velocity(s, P[P_EARTH_OMEGA])
    v_A_x = u_E_x
    v_A_y = u_E_y
    v_A_z = u_E_z
    if has_wind(I):
        w_x, w_y, w_z = wind_vector(alt_m, sp, cp, so, co, I, T)
        v_A_x -= w_x
        v_A_y -= w_y
        v_A_z -= w_z
    v_A = math.sqrt(v_A_x * v_A_x + v_A_y * v_A_y + v_A_z * v_A_z)
    mach = v_A / sound_mps if sound_mps > 0.0 else 0.0
    q_Pa = 0.5 * rho * v_A * v_A
    return (r_m, up_x, up_y, up_z, alt_m, temp_K, pres_Pa, rho, sound_mps, u_E_x, u_E_y, u_E_z,
            v_A_x, v_A_y, v_A_z, v_A, mach, q_Pa)


@jit.inline
def store_air(s, air, aux):
    """The air data of one evaluation into aux (the part a summary sample needs)."""
    aux[X_ALT_M] = air[AIR_ALT]
    aux[X_MACH] = air[AIR_MACH]
    aux[X_Q_PA] = air[AIR_Q]
    aux[X_RHO] = air[AIR_RHO]
    aux[X_PRESSURE_PA] = air[AIR_PRES]
    aux[X_TEMP_K] = air[AIR_TEMP]
    aux[X_SOUND_MPS] = air[AIR_SOUND]
    aux[X_VR_MPS] = s[V_X] * air[AIR_UP_X] + s[V_Y] * air[AIR_UP_Y] + s[V_Z] * air[AIR_UP_Z]
    aux[X_VA_MPS] = air[AIR_VA]
    aux[X_VA_X] = air[AIR_VA_X]
    aux[X_VA_Y] = air[AIR_VA_Y]
    aux[X_VA_Z] = air[AIR_VA_Z]


@jit.inline
def wind_rate(s, P, I, T):
    """d(wind)/dt along the trajectory (inertial components): the east and north winds change
    with the altitude (w'(h) dh/dt, dh/dt = u_E . up) and the east and north directions turn
    with the vehicle's longitude (inertial) and geodetic latitude rates."""
    if not has_wind(I):
        return 0.0, 0.0, 0.0
    r_m, alt_m, sp, cp, so, co = local_frame(s, P)
    u_x, u_y, u_z = earth_relative_velocity(s, P[P_EARTH_OMEGA])
    e_x, e_y = -so, co
    n_x, n_y, n_z = -sp * co, -sp * so, cp
    up_x, up_y, up_z = cp * co, cp * so, sp
    w_e = w_n = de = dn = 0.0
    if I[I_WIND_TAB] >= 0:
        w_e = interp1(T, I[I_WIND_TAB], alt_m)
        de = slope1(T, I[I_WIND_TAB], alt_m)
    if I[I_WIND_N_TAB] >= 0:
        w_n = interp1(T, I[I_WIND_N_TAB], alt_m)
        dn = slope1(T, I[I_WIND_N_TAB], alt_m)
    h_dot = u_x * up_x + u_y * up_y + u_z * up_z
    rho2 = s[R_X] * s[R_X] + s[R_Y] * s[R_Y]
    lon_dot = (s[R_X] * s[V_Y] - s[R_Y] * s[V_X]) / rho2 if rho2 > 0.0 else 0.0
    a = P[P_EARTH_A_M]
    e2 = P[P_EARTH_F] * (2.0 - P[P_EARTH_F])
    w = 1.0 - e2 * sp * sp
    m_rad = a * (1.0 - e2) / (w * math.sqrt(w))          # meridian radius of curvature
    lat_dot = (u_x * n_x + u_y * n_y + u_z * n_z) / (m_rad + alt_m)
    # de/dt = -lon' (cos lon, sin lon, 0) = -lon' (up - sin lat n... ) in components below
    dex = -lon_dot * co
    dey = -lon_dot * so
    # dn/dt = -lat' up - lon' sin lat east
    dnx = -lat_dot * up_x - lon_dot * sp * e_x
    dny = -lat_dot * up_y - lon_dot * sp * e_y
    dnz = -lat_dot * up_z
    ra = de * h_dot
    rn = dn * h_dot
    return (ra * e_x + rn * n_x + w_e * dex + w_n * dnx,
            ra * e_y + rn * n_y + w_e * dey + w_n * dny,
            rn * n_z + w_n * dnz)


@jit.inline
def wind_at(s, P, I, T):
    """The wind vector (inertial components) at state s's position."""
    if not has_wind(I):
        return 0.0, 0.0, 0.0
    r_m, alt_m, sp, cp, so, co = local_frame(s, P)
    return wind_vector(alt_m, sp, cp, so, co, I, T)
