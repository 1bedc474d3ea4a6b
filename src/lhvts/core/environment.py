"""Stage 1 of the right-hand side: the environment at the vehicle (position, atmosphere, wind,
air-relative velocity, and the wind's rate of change along the flight for the air-relative
turning frames). Gravity is ``earth.gravity_radial``.

Velocities: ``v_I`` inertial (the state), ``u_E`` Earth-relative (v_I - omega x r), ``v_A``
air-relative (u_E - wind). The wind blows east (a table vs altitude): east = (-sin phi, cos phi)
at the polar angle phi of the position.
"""

from __future__ import annotations

import math

from numba import njit

from lhvts.core.atmosphere import atmosphere_state
from lhvts.core.earth import earth_relative_velocity
from lhvts.core.layout import (
    I_ATMOSPHERE, I_WIND_TAB, P_EARTH_A_M, P_EARTH_OMEGA, P_RHO0, P_SCALE_HEIGHT_M, R_X, R_Y, V_X,
    V_Y, X_ALT_M, X_MACH, X_PRESSURE_PA, X_Q_PA, X_RHO, X_SOUND_MPS, X_TEMP_K, X_VA_MPS, X_VA_X,
    X_VA_Y, X_VR_MPS,
)
from lhvts.core.tables import interp1, slope1


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def air_state(s, P, I, T):
    """The environment at state s: (r_m, unit radial up_x, up_y, altitude_m, temperature_K,
    pressure_Pa, density_kgpm3, sound_mps, u_E_x, u_E_y, v_A_x, v_A_y, |v_A|, Mach, q_Pa)."""
    r_x = s[R_X]
    r_y = s[R_Y]
    omega = P[P_EARTH_OMEGA]
    r_m = math.sqrt(r_x * r_x + r_y * r_y)
    up_x = r_x / r_m
    up_y = r_y / r_m
    alt_m = r_m - P[P_EARTH_A_M]
    temp_K, pres_Pa, rho, sound_mps = atmosphere_state(I[I_ATMOSPHERE], alt_m, P[P_RHO0],
                                                       P[P_SCALE_HEIGHT_M])
    # Earth-relative u_E = v_I - omega x r, and air-relative v_A = u_E - wind
    u_E_x, u_E_y = earth_relative_velocity(s, omega)
    v_A_x = u_E_x
    v_A_y = u_E_y
    if I[I_WIND_TAB] >= 0:
        wind_east_mps = interp1(T, I[I_WIND_TAB], alt_m)
        v_A_x -= -up_y * wind_east_mps
        v_A_y -= up_x * wind_east_mps
    v_A = math.sqrt(v_A_x * v_A_x + v_A_y * v_A_y)
    mach = v_A / sound_mps if sound_mps > 0.0 else 0.0
    q_Pa = 0.5 * rho * v_A * v_A
    return (r_m, up_x, up_y, alt_m, temp_K, pres_Pa, rho, sound_mps, u_E_x, u_E_y, v_A_x, v_A_y,
            v_A, mach, q_Pa)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def store_air(s, up_x, up_y, alt_m, temp_K, pres_Pa, rho, sound_mps, v_A_x, v_A_y, v_A, mach,
              q_Pa, aux):
    """The air data of one evaluation into aux (the part a summary sample needs)."""
    aux[X_ALT_M] = alt_m
    aux[X_MACH] = mach
    aux[X_Q_PA] = q_Pa
    aux[X_RHO] = rho
    aux[X_PRESSURE_PA] = pres_Pa
    aux[X_TEMP_K] = temp_K
    aux[X_SOUND_MPS] = sound_mps
    aux[X_VR_MPS] = s[V_X] * up_x + s[V_Y] * up_y
    aux[X_VA_MPS] = v_A
    aux[X_VA_X] = v_A_x
    aux[X_VA_Y] = v_A_y


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def wind_rate(s, up_x, up_y, r_m, alt_m, I, T):
    """d(wind)/dt along the trajectory (inertial components): the wind w(h) east changes with
    the altitude (w'(h) dh/dt) and turns with the east direction (de/dt = -dphi/dt up)."""
    if I[I_WIND_TAB] < 0:
        return 0.0, 0.0
    w = interp1(T, I[I_WIND_TAB], alt_m)
    dw_dh = slope1(T, I[I_WIND_TAB], alt_m)
    v_r = s[V_X] * up_x + s[V_Y] * up_y
    dphi = (s[R_X] * s[V_Y] - s[R_Y] * s[V_X]) / (r_m * r_m)
    rate = dw_dh * v_r
    return -up_y * rate - w * dphi * up_x, up_x * rate - w * dphi * up_y


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def wind_at(s, P, I, T):
    """The wind vector (inertial components) at state s's position."""
    if I[I_WIND_TAB] < 0:
        return 0.0, 0.0
    r_m = math.sqrt(s[R_X] * s[R_X] + s[R_Y] * s[R_Y])
    w = interp1(T, I[I_WIND_TAB], r_m - P[P_EARTH_A_M])
    return -s[R_Y] / r_m * w, s[R_X] / r_m * w
